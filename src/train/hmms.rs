//! The HMMs (METHOD.md §2): one per action class and per (action, style), fitted in parallel
//! by Baum-Welch from a uniform segmentation ([`super::initial`]); the background model over
//! every clip and the distractors; and each model's familiarity scores (its own training
//! clips, scored by it).

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;

use super::action_columns::ActionColumns;
use super::config::{EmissionConfig, ModelConfig};
use super::error::{TrainError, checked};
use super::initial::initial_hmm;
use super::jitter;
use crate::model::hmm::Hmm;
use crate::model::hmm::train::BaumWelch;
use crate::recognizer::{ClassModel, per_frame_score};

/// A model's training outcome, for the summary table.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelSummary {
    /// `walk` or `walk/tired` (`part:walk/tired` for a style part's).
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

/// An encoded training clip: its action, its style and its observations.
pub(super) type Sequence = (String, String, Vec<f64>);

/// What the HMMs are fitted with.
pub(super) struct Fit<'a> {
    pub model: &'a ModelConfig,
    /// Observation width and symbol count (0 for Gaussian models).
    pub dim: usize,
    pub symbols: usize,
    /// The variance `model.jitter` adds to every state, when set.
    pub jitter: Option<&'a [f64]>,
}

/// The action models and each action's style models, with the training summaries.
pub(super) type ClassModels = (
    Vec<ClassModel>,
    BTreeMap<String, Vec<ClassModel>>,
    Vec<ModelSummary>,
);

impl<'a> Fit<'a> {
    /// The fit of `model`'s HMMs, its settings checked.
    pub(super) fn new(
        model: &'a ModelConfig,
        dim: usize,
        symbols: usize,
        jitter: Option<&'a [f64]>,
    ) -> Result<Fit<'a>, TrainError> {
        checked("model", model.problems())?;
        Ok(Fit {
            model,
            dim,
            symbols,
            jitter,
        })
    }

    /// One HMM from `sequences` of width `dim`: (the model, iterations, log-likelihood a frame).
    fn one(&self, sequences: &[Vec<f64>], dim: usize) -> Result<(Hmm, usize, f64), TrainError> {
        let config = self.model;
        let mut hmm = initial_hmm(config, sequences, dim, self.symbols);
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
        let report = bw.fit(&mut hmm, &refs)?;
        let frames: usize = sequences.iter().map(|s| s.len() / dim.max(1)).sum();
        let ll: f64 = refs.iter().map(|s| hmm.log_likelihood(s)).sum();
        Ok((hmm, report.log_likelihoods.len(), ll / frames.max(1) as f64))
    }

    fn add_jitter(&self, mut hmm: Hmm) -> Result<Hmm, TrainError> {
        if let Some(extra) = self.jitter {
            hmm.add_variance(extra)?;
        }
        Ok(hmm)
    }

    /// Every model of `jobs` ((action, None) or (action, Some(style))) that has clips, in
    /// parallel; an action without clips is an error, a style without them has no model.
    /// `narrow`: the action models' columns (`model.action_joints`).
    pub(super) fn classes(
        &self,
        jobs: &[(String, Option<String>)],
        sequences: &[Sequence],
        narrow: Option<&ActionColumns>,
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Result<ClassModels, TrainError> {
        let done = AtomicUsize::new(0);
        let fitted: Vec<Option<Result<(Hmm, ModelSummary), TrainError>>> = jobs
            .par_iter()
            .map(|(action, style)| {
                let result = self.class(action, style.as_deref(), sequences, narrow);
                progress(done.fetch_add(1, Ordering::SeqCst) + 1, jobs.len());
                result
            })
            .collect();
        let mut actions = Vec::new();
        let mut styles: BTreeMap<String, Vec<ClassModel>> = BTreeMap::new();
        let mut summaries = Vec::new();
        for ((action, style), item) in jobs.iter().zip(fitted) {
            let Some((hmm, summary)) = item.transpose()? else {
                if style.is_none() {
                    return Err(TrainError::Empty(action.clone()));
                }
                continue; // a style with no clips for this action: no model
            };
            summaries.push(summary);
            match style {
                None => actions.push(ClassModel::new(action.clone(), hmm)),
                Some(s) => styles
                    .entry(action.clone())
                    .or_default()
                    .push(ClassModel::new(s.clone(), hmm)),
            }
        }
        Ok((actions, styles, summaries))
    }

    /// The model of `action` (or of its `style`), if it has clips.
    fn class(
        &self,
        action: &str,
        style: Option<&str>,
        sequences: &[Sequence],
        narrow: Option<&ActionColumns>,
    ) -> Option<Result<(Hmm, ModelSummary), TrainError>> {
        let subset = narrow.filter(|_| style.is_none());
        let data: Vec<Vec<f64>> = sequences
            .iter()
            .filter(|(a, s, _)| a == action && style.is_none_or(|st| st == s))
            .map(|(_, _, seq)| subset.map_or_else(|| seq.clone(), |n| n.narrow(seq)))
            .collect();
        let model_dim = subset.map_or(self.dim, ActionColumns::seen);
        let name = style.map_or(action.to_string(), |s| format!("{action}/{s}"));
        let _span = tracing::debug_span!("train", model = %name).entered();
        (!data.is_empty()).then(|| {
            let (hmm, iterations, ll) = self.one(&data, model_dim)?;
            let hmm = match subset {
                Some(n) => n.widen(&hmm),
                None => Ok(hmm),
            }
            .and_then(|h| self.add_jitter(h))?;
            let summary = ModelSummary {
                name,
                sequences: data.len(),
                frames: data.iter().map(|s| s.len() / model_dim.max(1)).sum(),
                iterations,
                log_likelihood_per_frame: ll,
            };
            Ok((hmm, summary))
        })
    }

    /// The background model over `data` (every training clip and the distractors), with the
    /// outlier state `model.outlier` asks for.
    pub(super) fn background(
        &self,
        data: &[Vec<f64>],
    ) -> Result<(ClassModel, ModelSummary), TrainError> {
        let _span = tracing::debug_span!("train", model = "background").entered();
        let (mut hmm, iterations, ll) = self.one(data, self.dim)?;
        if let Some(outlier) = self.model.outlier {
            hmm = hmm.with_outlier_from(data, self.dim, outlier.spread, outlier.enter)?;
        }
        let hmm = self.add_jitter(hmm)?;
        let summary = ModelSummary {
            name: "background".into(),
            sequences: data.len(),
            frames: data.iter().map(|s| s.len() / self.dim.max(1)).sum(),
            iterations,
            log_likelihood_per_frame: ll,
        };
        Ok((ClassModel::new("background", hmm), summary))
    }

    /// Each class's training clips scored by its final model: what a familiar clip scores.
    /// With `model.jitter`, the clips as a capture with that jitter would give them (the
    /// models are widened for it, and a live clip carries it), so that jitter alone does not
    /// make a clip look unfamiliar.
    pub(super) fn familiarity(
        &self,
        sequences: &[Sequence],
        actions: &mut [ClassModel],
        styles: &mut BTreeMap<String, Vec<ClassModel>>,
    ) {
        let dim = self.dim;
        let per_frame = |hmm: &Hmm, seq: &[f64]| per_frame_score(hmm, seq, seq.len() / dim.max(1));
        let scored: Vec<(Option<f64>, Option<f64>)> = sequences
            .par_iter()
            .enumerate()
            .map(|(i, (a, st, seq))| {
                let noisy = self
                    .jitter
                    .map(|v| jitter::with_noise(seq, v, self.model.seed ^ i as u64));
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
    }
}
