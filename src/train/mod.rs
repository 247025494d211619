//! Training a [`Recognizer`] from labelled clips (METHOD.md §2): select, split, preprocess,
//! fit the encoder, then one HMM per action class and per (action, style), in parallel.
//!
//! Each HMM starts from a uniform segmentation: every training sequence is cut into `states`
//! equal parts and part `k` initialises state `k` (its mean and variance, or its symbol
//! histogram plus the pseudo-count); transitions start at 0.9 for staying (ergodic: the rest
//! spread evenly; left-right: the rest to the next state). Then Baum-Welch.
//!
//! With `model.action_joints` the action models are trained on those joints' columns only
//! and then widened to every column (`train/action_columns.rs`); the style and background models
//! always see every column.

mod action_columns;
pub mod config;
mod error;
mod initial;
mod jitter;
pub mod others;

use action_columns::ActionColumns;
pub use error::TrainError;
use initial::initial_hmm;

use std::collections::BTreeMap;

use rayon::prelude::*;

use config::EmissionConfig;
pub use config::TrainConfig;

use crate::clip::Clip;
use crate::dataset::labels::LabelSchemes;
use crate::dataset::selection::{Selected, select, split};
use crate::model::hmm::Hmm;
use crate::model::hmm::train::BaumWelch;
use crate::recognizer::params::Encoder;
use crate::recognizer::{ClassModel, ModelInfo, Recognizer, per_frame_score};
use crate::skeleton::canonical::CanonicalMaps;
use crate::transforms::features::{FeatureExtractor, Unit};
use crate::transforms::quantize::{Codebook, FixedBins};

/// A model's training outcome, for the summary table.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelSummary {
    /// `walk` or `walk/tired`.
    pub name: String,
    /// Training sequences.
    pub sequences: usize,
    /// Training frames.
    pub frames: usize,
    /// Baum-Welch iterations run.
    pub iterations: usize,
    /// Final training log-likelihood per frame.
    pub log_likelihood_per_frame: f64,
}

/// One fitted model: its action, its style (None for the action model), the HMM, a summary.
type Fitted = (String, Option<String>, Hmm, ModelSummary);

fn fit_model(
    config: &config::ModelConfig,
    sequences: &[Vec<f64>],
    dim: usize,
    symbols: usize,
) -> (Hmm, usize, f64) {
    let mut hmm = initial_hmm(config, sequences, dim, symbols);
    let (pseudo, floor) = match config.emission {
        EmissionConfig::Gaussian { variance_floor } => (0.0, variance_floor),
        EmissionConfig::Codebook { pseudo_count, .. }
        | EmissionConfig::Bins { pseudo_count, .. } => (pseudo_count, 1e-3),
    };
    let bw = BaumWelch {
        iterations: config.iterations,
        tolerance: config.tolerance,
        transition_pseudo_count: 0.0,
        emission_pseudo_count: pseudo,
        variance_floor: floor,
    };
    let refs: Vec<&[f64]> = sequences.iter().map(|s| s.as_slice()).collect();
    let report = bw.fit(&mut hmm, &refs);
    let frames: usize = sequences.iter().map(|s| s.len() / dim.max(1)).sum();
    let ll: f64 = refs.iter().map(|s| hmm.log_likelihood(s)).sum();
    (hmm, report.log_likelihoods.len(), ll / frames.max(1) as f64)
}

/// Trains the recogniser. `progress` is called after each model with (done, total).
pub fn train(
    config: &TrainConfig,
    maps: &CanonicalMaps,
    schemes: &LabelSchemes,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<(Recognizer, Vec<ModelSummary>), TrainError> {
    let action_map = config.action_map();
    let clips = select(
        &config.data.folders,
        &action_map,
        Some(&config.classes.styles),
        schemes,
    )?;
    let (train, hold) = split(clips, config.data.holdout, config.data.seed);
    let distractor_map: BTreeMap<String, String> = config
        .classes
        .distractors
        .iter()
        .map(|d| (d.clone(), "background".to_string()))
        .collect();
    let distractors = select(&config.data.folders, &distractor_map, None, schemes)?;
    let (distractor_train, distractor_hold) =
        split(distractors, config.data.holdout, config.data.seed);
    let pre = &config.preprocess;
    let features = |list: &[Selected]| {
        list.par_iter()
            .map(|s| {
                let fail = |message: String| TrainError::Clip {
                    path: s.path.display().to_string(),
                    message,
                };
                let clip = Clip::read(&s.path).map_err(|e| fail(e.to_string()))?;
                let (rows, columns) = pre
                    .feature_rows(&clip, maps)
                    .map_err(|e| fail(e.to_string()))?;
                Ok((s.clone(), rows, columns))
            })
            .collect::<Result<Vec<(Selected, Vec<f64>, Vec<String>)>, TrainError>>()
    };
    let rows = features(&train)?;
    let distractor_rows = features(&distractor_train)?;
    let Some(first_columns) = rows.first().map(|r| r.2.clone()) else {
        return Err(TrainError::Empty("any class".into()));
    };
    // Every clip must give the first one's columns: skeletons whose rotation channels come in
    // another order give other quantities under the same names, which must not be mixed.
    for (s, _, names) in rows.iter().chain(&distractor_rows) {
        crate::recognizer::check_columns(&first_columns, names).map_err(|e| TrainError::Clip {
            path: s.path.display().to_string(),
            message: format!("{e} (the model's columns are the first training clip's)"),
        })?;
    }
    let columns = first_columns.len();
    // Column names and units, from an extractor on the first training clip's skeleton.
    let first = Clip::read(&rows[0].0.path).map_err(|e| TrainError::Clip {
        path: rows[0].0.path.display().to_string(),
        message: e.to_string(),
    })?;
    let map = maps
        .resolve(&first.skeleton)
        .map_err(|e| TrainError::Clip {
            path: rows[0].0.path.display().to_string(),
            message: e.to_string(),
        })?;
    let extractor =
        FeatureExtractor::new(&pre.features, &first.skeleton, &map, pre.fps).map_err(|e| {
            TrainError::Clip {
                path: rows[0].0.path.display().to_string(),
                message: e.to_string(),
            }
        })?;
    let names: Vec<String> = extractor.columns().iter().map(|c| c.name.clone()).collect();
    let angular: Vec<bool> = extractor
        .columns()
        .iter()
        .map(|c| c.unit == Unit::DegPerSec)
        .collect();

    // The encoder, fitted on every training row.
    let count = rows
        .iter()
        .map(|r| r.1.len() / columns)
        .sum::<usize>()
        .max(1) as f64;
    let mut mean = vec![0.0; columns];
    for (_, r, _) in &rows {
        for row in r.chunks_exact(columns) {
            mean.iter_mut().zip(row).for_each(|(m, x)| *m += x / count);
        }
    }
    let mut var = vec![0.0; columns];
    for (_, r, _) in &rows {
        for row in r.chunks_exact(columns) {
            var.iter_mut()
                .zip(row)
                .zip(&mean)
                .for_each(|((v, x), m)| *v += (x - m).powi(2) / count);
        }
    }
    let std: Vec<f64> = var
        .iter()
        .map(|v| if *v > 1e-12 { v.sqrt() } else { 1.0 })
        .collect();
    // The standardisation, kept for the nearest-neighbour and forest classifiers.
    let (mean_all, std_all) = (mean.clone(), std.clone());
    let (encoder, symbols) = match config.model.emission {
        EmissionConfig::Gaussian { .. } => (Encoder::Standardize { mean, std }, 0),
        EmissionConfig::Codebook { symbols, .. } => {
            // k-means on standardised rows (every 4th row keeps it quick on large sets).
            let mut sample = Vec::new();
            for (_, r, _) in &rows {
                for row in r.chunks_exact(columns).step_by(4) {
                    sample.extend(
                        row.iter()
                            .zip(&mean)
                            .zip(&std)
                            .map(|((x, m), s)| (x - m) / s),
                    );
                }
            }
            let codebook = Codebook::fit(&sample, columns, symbols, 25, config.model.seed)
                .ok_or_else(|| TrainError::Empty("the codebook".into()))?;
            (
                Encoder::Codebook {
                    mean,
                    std,
                    codebook,
                },
                symbols,
            )
        }
        EmissionConfig::Bins { step, max_bin, .. } => (
            Encoder::Bins {
                bins: FixedBins {
                    angular_step: step,
                    linear_step: step,
                    max_bin,
                },
                angular,
            },
            (2 * max_bin + 1) as usize,
        ),
    };
    let dim = encoder.dim(columns);
    // model.jitter: the variance that frame-to-frame jitter gives each column, in standardised
    // units, added to every state. Position features are in leg lengths: the first training
    // clip's, as its first frame gives it.
    let jitter_variance: Option<Vec<f64>> = match (&encoder, config.model.jitter) {
        (Encoder::Standardize { std, .. }, Some(j)) => {
            let mut probe = extractor.clone();
            let mut row = vec![0.0; columns];
            if let Some(frame) = first.motion.frames().next() {
                probe.process(frame, &mut row);
            }
            let leg_cm = probe.leg_length() * map.length_unit_cm;
            Some(jitter::column_variances(
                extractor.columns(),
                std,
                j,
                pre.fps,
                leg_cm,
            ))
        }
        _ => None,
    };
    let add_jitter = |mut hmm: Hmm| -> Result<Hmm, TrainError> {
        if let Some(extra) = &jitter_variance {
            hmm.add_variance(extra)?;
        }
        Ok(hmm)
    };
    let encode = |r: &[f64]| {
        let mut out = Vec::with_capacity(r.len() / columns * dim);
        for row in r.chunks_exact(columns) {
            encoder.encode(row, &mut out);
        }
        out
    };
    let sequences: Vec<(String, String, Vec<f64>)> = rows
        .iter()
        .map(|(s, r, _)| (s.action.clone(), s.style.clone(), encode(r)))
        .collect();

    // Every model to fit: (action, None) or (action, Some(style)).
    let mut jobs: Vec<(String, Option<String>)> = Vec::new();
    for action in config.classes.actions.keys() {
        jobs.push((action.clone(), None));
        for style in &config.classes.styles {
            jobs.push((action.clone(), Some(style.clone())));
        }
    }
    // The action models' columns (model.action_joints), and what they emit in the others.
    let all: Vec<&[f64]> = sequences.iter().map(|(_, _, s)| s.as_slice()).collect();
    let narrow = ActionColumns::new(&config.model, &names, &all, symbols)?;
    let done = std::sync::atomic::AtomicUsize::new(0);
    let fitted: Vec<Option<Result<Fitted, TrainError>>> = jobs
        .par_iter()
        .map(|(action, style)| {
            let subset = narrow.as_ref().filter(|_| style.is_none());
            let data: Vec<Vec<f64>> = sequences
                .iter()
                .filter(|(a, s, _)| a == action && style.as_ref().is_none_or(|st| st == s))
                .map(|(_, _, seq)| subset.map_or_else(|| seq.clone(), |n| n.narrow(seq)))
                .collect();
            let model_dim = subset.map_or(dim, ActionColumns::seen);
            let name = style
                .as_ref()
                .map_or(action.clone(), |s| format!("{action}/{s}"));
            let _span = tracing::debug_span!("train", model = %name).entered();
            let result = (!data.is_empty()).then(|| {
                let (hmm, iterations, ll) = fit_model(&config.model, &data, model_dim, symbols);
                let hmm = match subset {
                    Some(n) => n.widen(&hmm),
                    None => Ok(hmm),
                }
                .and_then(add_jitter);
                let frames = data.iter().map(|s| s.len() / model_dim.max(1)).sum();
                let summary = ModelSummary {
                    name,
                    sequences: data.len(),
                    frames,
                    iterations,
                    log_likelihood_per_frame: ll,
                };
                hmm.map(|hmm| (action.clone(), style.clone(), hmm, summary))
            });
            progress(
                done.fetch_add(1, std::sync::atomic::Ordering::SeqCst) + 1,
                jobs.len(),
            );
            result
        })
        .collect();

    let mut actions = Vec::new();
    let mut styles: BTreeMap<String, Vec<ClassModel>> = BTreeMap::new();
    let mut summaries = Vec::new();
    for (job, item) in jobs.iter().zip(fitted) {
        let Some((action, style, hmm, summary)) = item.transpose()? else {
            if job.1.is_none() {
                return Err(TrainError::Empty(job.0.clone()));
            }
            continue; // a style with no clips for this action: no model
        };
        summaries.push(summary);
        match style {
            None => actions.push(ClassModel::new(action, hmm)),
            Some(s) => styles
                .entry(action)
                .or_default()
                .push(ClassModel::new(s, hmm)),
        }
    }
    // Each class's training clips scored by its final model: what a familiar clip scores. With
    // model.jitter, the clips as a capture with that jitter would give them (the models are
    // widened for it, and a live clip carries it), so that jitter alone does not make a clip
    // look unfamiliar.
    let per_frame = |hmm: &Hmm, seq: &[f64]| per_frame_score(hmm, seq, seq.len() / dim.max(1));
    let scored: Vec<(Option<f64>, Option<f64>)> = sequences
        .par_iter()
        .enumerate()
        .map(|(i, (a, st, seq))| {
            let noisy = jitter_variance
                .as_ref()
                .map(|v| jitter::with_noise(seq, v, config.model.seed ^ i as u64));
            let seq = noisy.as_deref().unwrap_or(seq);
            let action = actions.iter().find(|m| &m.name == a);
            let style = styles
                .get(a)
                .and_then(|ms| ms.iter().find(|m| &m.name == st));
            (
                action.map(|m| per_frame(&m.hmm, seq)),
                style.map(|m| per_frame(&m.hmm, seq)),
            )
        })
        .collect();
    for ((a, st, _), (action_score, style_score)) in sequences.iter().zip(&scored) {
        if let (Some(m), Some(v)) = (actions.iter_mut().find(|m| &m.name == a), action_score) {
            m.familiar.push(*v);
        }
        let style = styles
            .get_mut(a)
            .and_then(|ms| ms.iter_mut().find(|m| &m.name == st));
        if let (Some(m), Some(v)) = (style, style_score) {
            m.familiar.push(*v);
        }
    }
    for m in actions.iter_mut().chain(styles.values_mut().flatten()) {
        m.familiar.retain(|v| v.is_finite());
        m.familiar.sort_by(f64::total_cmp);
    }
    let background = if distractor_rows.is_empty() {
        None
    } else {
        let data: Vec<Vec<f64>> = sequences
            .iter()
            .map(|(_, _, seq)| seq.clone())
            .chain(distractor_rows.iter().map(|(_, r, _)| encode(r)))
            .collect();
        let _span = tracing::debug_span!("train", model = "background").entered();
        let (mut hmm, iterations, ll) = fit_model(&config.model, &data, dim, symbols);
        if let Some(outlier) = config.model.outlier {
            hmm = hmm.with_outlier_from(&data, dim, outlier.spread, outlier.enter)?;
        }
        let hmm = add_jitter(hmm)?;
        summaries.push(ModelSummary {
            name: "background".into(),
            sequences: data.len(),
            frames: data.iter().map(|s| s.len() / dim.max(1)).sum(),
            iterations,
            log_likelihood_per_frame: ll,
        });
        Some(ClassModel::new("background", hmm))
    };
    let started = std::time::Instant::now();
    let knn = config
        .knn
        .as_ref()
        .map(|k| others::build_knn(k, &rows, &names, &std_all));
    let knn_seconds = started.elapsed().as_secs_f64();
    let started = std::time::Instant::now();
    let forest = config.forest.as_ref().map(|f| {
        let standardised: Vec<(String, String, Vec<f64>)> = rows
            .iter()
            .map(|(s, r, _)| {
                let z = r
                    .chunks_exact(columns)
                    .flat_map(|row| {
                        row.iter()
                            .zip(&mean_all)
                            .zip(&std_all)
                            .map(|((x, m), s)| (x - m) / s)
                    })
                    .collect();
                (s.action.clone(), s.style.clone(), z)
            })
            .collect();
        others::build_forest(
            f,
            &standardised,
            columns,
            (mean_all.clone(), std_all.clone()),
            &|done, total| progress(jobs.len() + done, jobs.len() + total),
        )
    });
    let forest_seconds = started.elapsed().as_secs_f64();
    let started = std::time::Instant::now();
    let restyle = match &config.restyle {
        Some(r) => {
            let clips: Vec<&Selected> = rows.iter().map(|r| &r.0).collect();
            let settings = config.forest.clone().unwrap_or_default();
            others::build_restyle(r, &settings, &clips, maps, &|_, _| {}).map_err(|message| {
                TrainError::Clip {
                    path: "restyle".into(),
                    message,
                }
            })?
        }
        None => others::Restyle::default(),
    };
    let restyle_seconds = started.elapsed().as_secs_f64();
    let file_names = |list: &[Selected]| {
        let mut v: Vec<String> = list
            .iter()
            .filter_map(|s| s.path.file_name())
            .map(|n| n.to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    let m = &config.model;
    let settings = [
        ("states", m.states.to_string()),
        ("iterations", m.iterations.to_string()),
        (
            "tolerance",
            m.tolerance.map_or("none".into(), |t| t.to_string()),
        ),
        ("topology", format!("{:?}", m.topology)),
        ("emission", format!("{:?}", m.emission)),
        (
            "background outlier state",
            m.outlier.map_or("none".into(), |o| {
                format!("spread {} × the data's std, enter {}", o.spread, o.enter)
            }),
        ),
        (
            "action joints",
            match (&m.action_joints, &narrow) {
                (Some(j), Some(n)) => format!("{j:?} ({} of {columns} columns)", n.seen()),
                _ => "every column".into(),
            },
        ),
        (
            "jitter",
            match (m.jitter, &jitter_variance) {
                (Some(j), Some(_)) => format!(
                    "{j} deg or cm a frame at {} fps, added to every Gaussian state's variance",
                    pre.fps
                ),
                _ => "none".into(),
            },
        ),
        ("holdout", config.data.holdout.to_string()),
        (
            "knn",
            config.knn.as_ref().map_or("none".into(), |k| {
                format!("{k:?}; references built in {knn_seconds:.1} s")
            }),
        ),
        (
            "forest",
            config.forest.as_ref().map_or("none".into(), |f| {
                format!("{f:?}; trained in {forest_seconds:.1} s")
            }),
        ),
        ("seed", config.data.seed.to_string()),
        (
            "restyle",
            config.restyle.as_ref().map_or("none".into(), |r| {
                format!(
                    "{} style differences{}, built in {restyle_seconds:.1} s",
                    restyle.deltas.len(),
                    if r.forest {
                        " and the transfer networks"
                    } else {
                        ""
                    }
                )
            }),
        ),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect();
    let info = ModelInfo {
        name: config.name.clone(),
        description: config.description.clone(),
        trained_at: humantime::format_rfc3339_seconds(std::time::SystemTime::now()).to_string(),
        action_map,
        training_files: file_names(&train),
        validation_files: file_names(&hold),
        sample_frames: config
            .classes
            .actions
            .keys()
            .filter_map(|action| {
                let lengths: Vec<usize> = sequences
                    .iter()
                    .filter(|(a, _, _)| a == action)
                    .map(|(_, _, s)| s.len() / dim.max(1))
                    .collect();
                let (min, max) = (lengths.iter().min()?, lengths.iter().max()?);
                Some((
                    action.clone(),
                    [*min, lengths.iter().sum::<usize>() / lengths.len(), *max],
                ))
            })
            .collect(),
        distractors: config.classes.distractors.clone(),
        validation_distractors: file_names(&distractor_hold),
        settings,
    };
    let recognizer = Recognizer {
        info,
        preprocess: pre.clone(),
        columns: names,
        encoder,
        actions,
        styles,
        background,
        knn,
        forest,
        restyle: restyle.deltas,
        restyle_forest: restyle.forest,
    };
    Ok((recognizer, summaries))
}
