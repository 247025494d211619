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
//! always see every column. The background learns every clip, or with `model.background_of =
//! "distractors"` the distractors alone. With `[styles]` a style part is trained after the rest,
//! on its own features, from the training clips in its styles (`style_part`).

//!
//! `train` is the orchestration: the clips (`data`) → the encoder (`encoder`) → each part
//! fitted in its own module: the HMMs and the background (`hmms`), the nearest-neighbour
//! references ([`knn`]), the forest ([`forest`]), the style differences and transfer networks
//! ([`restyle`]) → the model file, with what it says of its training (`info`).

mod action_columns;
pub mod augment;
#[cfg(test)]
mod checks;
pub mod config;
mod data;
mod encoder;
mod error;
pub mod forest;
mod hmms;
mod info;
mod initial;
mod jitter;
pub mod knn;
pub mod restyle;
pub mod style_part;

use action_columns::ActionColumns;
pub use config::TrainConfig;
pub use data::{ConfigClips, config_clips};
pub use error::TrainError;
pub use hmms::ModelSummary;

use crate::dataset::labels::LabelSchemes;
use crate::dataset::selection::Selected;
use crate::recognizer::Recognizer;
use crate::recognizer::params::Encoder;
use crate::skeleton::canonical::CanonicalMaps;

/// Trains the recogniser. `progress` is called after each model with (done, total).
pub fn train(
    config: &TrainConfig,
    maps: &CanonicalMaps,
    schemes: &LabelSchemes,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<(Recognizer, Vec<ModelSummary>), TrainError> {
    let set = data::load(config, maps, schemes)?;
    let (pre, columns) = (&config.preprocess, set.columns);
    let first = data::FirstClip::read(&set, pre, maps)?;
    let names = first.names();
    let z = encoder::Standardisation::of(&set.rows, columns);
    let (encoder, symbols) = encoder::fit(&config.model, &set.rows, columns, &z, first.angular())?;
    let dim = encoder.dim(columns);
    let jitter_variance = jitter_variances(config, &encoder, &first);
    let encode = |r: &[f64]| {
        let mut out = Vec::with_capacity(r.len() / columns * dim);
        for row in r.chunks_exact(columns) {
            encoder.encode(row, &mut out);
        }
        out
    };
    let sequences: Vec<hmms::Sequence> = set
        .rows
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
    let fit = hmms::Fit::new(&config.model, dim, symbols, jitter_variance.as_deref())?;
    let (mut actions, mut styles, mut summaries) =
        fit.classes(&jobs, &sequences, narrow.as_ref(), progress)?;
    fit.familiarity(&sequences, &mut actions, &mut styles);
    let background = if set.distractor_rows.is_empty() {
        None
    } else {
        let actions = match config.model.background_of {
            config::BackgroundOf::All => sequences.as_slice(),
            config::BackgroundOf::Distractors => &[],
        };
        let data: Vec<Vec<f64>> = actions
            .iter()
            .map(|(_, _, seq)| seq.clone())
            .chain(set.distractor_rows.iter().map(|(_, r, _)| encode(r)))
            .collect();
        let (model, summary) = fit.background(&data)?;
        summaries.push(summary);
        Some(model)
    };
    let others = Others::fit(config, &set, &z, &names, maps, &|done, total| {
        progress(jobs.len() + done, jobs.len() + total)
    })?;
    let part = style_part::train(config, &set.train, maps, schemes, progress)?;
    let parts = info::Parts {
        narrow_seen: narrow.as_ref().map(ActionColumns::seen),
        jitter: jitter_variance.is_some(),
        knn_seconds: others.seconds[0],
        forest_seconds: others.seconds[1],
        restyle_seconds: others.seconds[2],
        restyle_deltas: others.restyle.deltas.len(),
    };
    let mut recognizer = Recognizer {
        info: info::model_info(config, &set, &sequences, dim, &parts),
        preprocess: pre.clone(),
        columns: names,
        encoder,
        actions,
        styles,
        background,
        knn: others.knn,
        forest: others.forest,
        restyle: others.restyle.deltas,
        restyle_forest: others.restyle.forest,
        style_part: None,
        penalty_scale: config.model.penalty_scale,
    };
    if let Some((mut part, part_summaries)) = part {
        summaries.extend(part_summaries);
        // Re-stylisation works on the clip's rotations, not on features: it is the model's.
        if recognizer.restyle.is_empty() {
            recognizer.restyle = std::mem::take(&mut part.restyle);
            recognizer.restyle_forest = part.restyle_forest.take();
        }
        recognizer.style_part = Some(Box::new(part));
    }
    Ok((recognizer, summaries))
}

/// The parts beside the HMMs, each fitted when the config asks for it, with the seconds each
/// took (kNN, forest, restyle).
struct Others {
    knn: Option<crate::model::knn::Knn>,
    forest: Option<crate::model::forest::Forest>,
    restyle: restyle::Restyle,
    seconds: [f64; 3],
}

impl Others {
    fn fit(
        config: &TrainConfig,
        set: &data::TrainingSet,
        z: &encoder::Standardisation,
        names: &[String],
        maps: &CanonicalMaps,
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Result<Others, TrainError> {
        let started = std::time::Instant::now();
        let knn = config
            .knn
            .as_ref()
            .map(|k| knn::fit(k, set.own_rows(), names, &z.std))
            .transpose()?;
        let knn_seconds = started.elapsed().as_secs_f64();
        let started = std::time::Instant::now();
        let forest = config.forest.as_ref().map(|f| {
            let standardised: Vec<(String, String, Vec<f64>)> = set
                .rows
                .iter()
                .map(|(s, r, _)| (s.action.clone(), s.style.clone(), z.apply(r)))
                .collect();
            let standardisation = (z.mean.clone(), z.std.clone());
            forest::fit(f, &standardised, set.columns, standardisation, progress)
        });
        let forest = forest.transpose()?;
        let forest_seconds = started.elapsed().as_secs_f64();
        let started = std::time::Instant::now();
        let restyle = match &config.restyle {
            Some(r) => {
                let clips: Vec<&Selected> = set.train.iter().collect();
                let settings = config.forest.clone().unwrap_or_default();
                restyle::fit(r, &settings, &clips, maps, &|_, _| {})?
            }
            None => restyle::Restyle::default(),
        };
        let seconds = [knn_seconds, forest_seconds, started.elapsed().as_secs_f64()];
        Ok(Others {
            knn,
            forest,
            restyle,
            seconds,
        })
    }
}

/// `model.jitter`: the variance that frame-to-frame jitter gives each column, in standardised
/// units, added to every state (Gaussian models only). Position features are in leg lengths:
/// the first training clip's, as its first frame gives it.
fn jitter_variances(
    config: &TrainConfig,
    encoder: &Encoder,
    first: &data::FirstClip,
) -> Option<Vec<f64>> {
    let (Encoder::Standardize { std, .. }, Some(j)) = (encoder, config.model.jitter) else {
        return None;
    };
    let mut probe = first.extractor.clone();
    let mut row = vec![0.0; first.extractor.columns().len()];
    if let Some(frame) = first.clip.motion.frames().next() {
        probe.process(frame, &mut row);
    }
    let leg_cm = probe.leg_length() * first.map.length_unit_cm;
    Some(jitter::column_variances(
        first.extractor.columns(),
        std,
        j,
        config.preprocess.fps,
        leg_cm,
    ))
}
