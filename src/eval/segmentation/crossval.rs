//! Cross-validated segmentation (`motif eval segment --train CONFIG`): for every fold of a
//! [`Scheme`] (k folds by take, each source, each performer), train the config's HMMs and
//! background afresh on the rest, then run [`evaluate`](super::evaluate) on the fold's held-out
//! action clips, padded with its held-out distractors or meaningless frames. Distractors are held
//! out by the same scheme as the actions, so the background never saw a fold's padding.
//!
//! The summary gives the mean and spread over folds of the detection rate and of the start and
//! end errors, the false segments per five minutes of distractor-only stream over all folds,
//! and every fold's trials pooled into one Table 7.3.

use serde::Serialize;

use super::{SegmentationReport, evaluate};
use crate::dataset::labels::LabelSchemes;
use crate::eval::crossval::{Scheme, holdouts, mean_sd};
use crate::segment::SegmenterConfig;
use crate::skeleton::canonical::CanonicalMaps;
use crate::train::{ConfigClips, TrainConfig, TrainError, config_clips};

/// One fold's segmentation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SegmentFold {
    /// What was held out.
    pub held_out: String,
    /// Action clips trained on.
    pub trained: usize,
    /// The held-out clips' segmentation.
    pub report: SegmentationReport,
}

/// Figures over the folds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SegmentSummary {
    /// Mean and sd over folds of the share of clips detected with the right action.
    pub detected: (f64, f64),
    /// Mean and sd over folds of the mean start error, frames at the model rate.
    pub start_error: (f64, f64),
    /// The same for the end error.
    pub end_error: (f64, f64),
    /// False segments per five minutes of distractor-only stream, all folds together.
    pub false_per_5_min: f64,
}

/// A cross-validated segmentation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SegmentCrossValidation {
    /// How clips were held out.
    pub scheme: Scheme,
    /// Every fold.
    pub folds: Vec<SegmentFold>,
    /// The means.
    pub summary: SegmentSummary,
    /// Every fold's trials (and distractor streams) in one report.
    pub pooled: SegmentationReport,
}

/// A report's (detected share, mean start error, mean end error) over its detected trials.
fn figures(report: &SegmentationReport) -> (f64, f64, f64) {
    let hits: Vec<_> = report.trials.iter().filter(|t| t.detected).collect();
    let mean = |f: &dyn Fn(&super::Trial) -> Option<f64>| {
        let v: Vec<f64> = hits.iter().filter_map(|t| f(t)).collect();
        v.iter().sum::<f64>() / v.len().max(1) as f64
    };
    (
        hits.len() as f64 / report.trials.len().max(1) as f64,
        mean(&|t| t.start_error),
        mean(&|t| t.end_error),
    )
}

/// Cross-validates the segmentation of `config`; `progress` hears each fold's label.
pub fn cross_validate(
    config: &TrainConfig,
    maps: &CanonicalMaps,
    schemes: &LabelSchemes,
    scheme: Scheme,
    segmenter: SegmenterConfig,
    seed: u64,
    progress: &(dyn Fn(&str) + Sync),
) -> Result<SegmentCrossValidation, TrainError> {
    let mut base = config.clone();
    // Online segmentation needs the HMMs and the background only.
    (base.knn, base.forest, base.restyle) = (None, None, None);
    if let Some(part) = base.styles.as_mut().and_then(|s| s.part.as_deref_mut()) {
        (part.knn, part.forest, part.restyle) = (None, None, None);
    }
    if base.classes.distractors.is_empty() {
        return Err(TrainError::Empty(
            "distractors in the config (segmentation needs a background model)".into(),
        ));
    }
    let ConfigClips {
        actions,
        distractors,
        ..
    } = config_clips(&base, schemes)?;
    let mut folds = Vec::new();
    for (label, holdout) in holdouts(scheme, &base, &actions)? {
        let (train, held) = holdout.split(actions.clone(), base.data.seed);
        if held.is_empty() || train.is_empty() {
            continue;
        }
        progress(&label);
        let (_, held_distractors) = holdout.split(distractors.clone(), base.data.seed);
        let mut fold_config = base.clone();
        fold_config.data.fold = Some(holdout);
        let (recognizer, _) = crate::train::train(&fold_config, maps, schemes, &|_, _| {})?;
        let report = evaluate(
            &recognizer,
            &held,
            &held_distractors,
            maps,
            segmenter,
            seed,
            None,
        );
        folds.push(SegmentFold {
            held_out: label,
            trained: train.len(),
            report,
        });
    }
    if folds.is_empty() {
        return Err(TrainError::NoFolds);
    }
    let each: Vec<(f64, f64, f64)> = folds.iter().map(|f| figures(&f.report)).collect();
    let column =
        |k: usize| -> Vec<f64> { each.iter().map(|f| [f.0, f.1, f.2][k]).collect::<Vec<_>>() };
    let pooled = SegmentationReport {
        trials: folds.iter().flat_map(|f| f.report.trials.clone()).collect(),
        distractor_minutes: folds.iter().map(|f| f.report.distractor_minutes).sum(),
        false_segments: folds.iter().map(|f| f.report.false_segments).sum(),
        false_onsets: folds.iter().map(|f| f.report.false_onsets).sum(),
        fps: config.preprocess.fps,
        examples: Vec::new(),
    };
    let summary = SegmentSummary {
        detected: mean_sd(&column(0)),
        start_error: mean_sd(&column(1)),
        end_error: mean_sd(&column(2)),
        false_per_5_min: 5.0 * pooled.false_segments as f64
            / pooled.distractor_minutes.max(f64::MIN_POSITIVE),
    };
    Ok(SegmentCrossValidation {
        scheme,
        folds,
        summary,
        pooled,
    })
}

impl SegmentCrossValidation {
    /// Each fold's line, the means ± spread, and the pooled Table 7.3.
    pub fn to_text(&self) -> String {
        use std::fmt::Write as _;
        let mut s = String::new();
        for fold in &self.folds {
            let (detected, start, end) = figures(&fold.report);
            let _ = writeln!(
                s,
                "{:<40} trained on {:>4}, held out {:>4}: detected {:.2}%, start error {start:.2}, \
                 end error {end:.2} frames, {} false segments in {:.1} min",
                fold.held_out,
                fold.trained,
                fold.report.trials.len(),
                100.0 * detected,
                fold.report.false_segments,
                fold.report.distractor_minutes
            );
        }
        let m = &self.summary;
        let _ = writeln!(
            s,
            "\n== over {} folds (mean ± sd): detected {:.2}% ± {:.2}, start error {:.2} ± {:.2}, \
             end error {:.2} ± {:.2} frames at {} fps; {:.2} false segments per 5 min; pooled:",
            self.folds.len(),
            100.0 * m.detected.0,
            100.0 * m.detected.1,
            m.start_error.0,
            m.start_error.1,
            m.end_error.0,
            m.end_error.1,
            self.pooled.fps,
            m.false_per_5_min
        );
        s.push_str(&self.pooled.to_text());
        s
    }
}
