//! Cross-validation: train on some takes, classify the others, for every fold in turn.
//!
//! A single held-out split flatters (a lucky draw, and settings chosen on it). Here every take
//! is held out exactly once: [`Scheme::Folds`] is k-fold by take, stratified per (action,
//! style) cell; [`Scheme::Sources`] leaves out each of the config's data folders in turn (a
//! model never sees that source); [`Scheme::Performers`] leaves out each performer the labels
//! name (HDM05's actors). Each fold trains the config's HMMs afresh (the nearest-neighbour
//! references and the forest too when a method needs them; no background, no restyle), then
//! classifies its held-out takes. The report gives each fold's accuracy, their mean and
//! spread, and the pooled table of every held-out take.

use serde::Serialize;

use super::{Report, evaluate, tally};
use crate::dataset::labels::LabelSchemes;
use crate::dataset::selection::{Holdout, Selected};
use crate::recognizer::Method;
use crate::skeleton::canonical::CanonicalMaps;
use crate::train::{TrainConfig, TrainError};

/// How takes are held out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Scheme {
    /// k folds by take, stratified per (action, style) cell.
    Folds(usize),
    /// One fold per data folder of the config.
    Sources,
    /// One fold per performer.
    Performers,
}

/// One fold's outcome.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Fold {
    /// What was held out (`fold 2 of 5`, a folder, a performer).
    pub held_out: String,
    /// Takes trained on.
    pub trained: usize,
    /// One report per method, on the held-out takes.
    pub reports: Vec<Report>,
}

/// One method's figures over the folds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// The classifier.
    pub method: Method,
    /// Mean of the folds' action accuracies.
    pub action_mean: f64,
    /// Their standard deviation (over folds, n − 1).
    pub action_sd: f64,
    /// Mean of the folds' style accuracies.
    pub style_mean: f64,
    /// Their standard deviation.
    pub style_sd: f64,
    /// Every held-out take of every fold in one table.
    pub pooled: Report,
}

/// A cross-validation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CrossValidation {
    /// How takes were held out.
    pub scheme: Scheme,
    /// Every fold.
    pub folds: Vec<Fold>,
    /// Per method.
    pub summaries: Vec<Summary>,
}

/// Mean and standard deviation (n − 1) of `values`.
pub(crate) fn mean_sd(values: &[f64]) -> (f64, f64) {
    let n = values.len().max(1) as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    (mean, var.sqrt())
}

/// The folds of `scheme` over the config's clips, each with its label.
pub(crate) fn holdouts(
    scheme: Scheme,
    config: &TrainConfig,
    clips: &[Selected],
) -> Result<Vec<(String, Holdout)>, TrainError> {
    Ok(match scheme {
        Scheme::Folds(k) => (0..k)
            .map(|index| {
                (
                    format!("fold {} of {k}", index + 1),
                    Holdout::Fold { folds: k, index },
                )
            })
            .collect(),
        Scheme::Sources => config
            .data
            .folders
            .iter()
            .enumerate()
            .filter(|(i, _)| clips.iter().any(|c| c.source == *i))
            .map(|(i, f)| (f.display().to_string(), Holdout::Source(i)))
            .collect(),
        Scheme::Performers => {
            let mut who: Vec<String> = clips.iter().filter_map(|c| c.performer.clone()).collect();
            who.sort();
            who.dedup();
            if who.is_empty() {
                return Err(TrainError::Empty(
                    "performers in the labels (no scheme names one)".into(),
                ));
            }
            who.into_iter()
                .map(|p| (format!("performer {p}"), Holdout::Performer(p)))
                .collect()
        }
    })
}

/// Cross-validates `config` with `methods`; `progress` hears each fold's label as it starts.
pub fn cross_validate(
    config: &TrainConfig,
    maps: &CanonicalMaps,
    schemes: &LabelSchemes,
    scheme: Scheme,
    methods: &[Method],
    progress: &(dyn Fn(&str) + Sync),
) -> Result<CrossValidation, TrainError> {
    let mut base = config.clone();
    // Classification needs neither the background nor the style differences.
    base.classes.distractors.clear();
    let (knn, forest) = (
        methods.iter().any(|m| m.metric().is_some()),
        methods.contains(&Method::Forest),
    );
    let trim = |c: &mut TrainConfig| {
        c.restyle = None;
        if !knn {
            c.knn = None;
        }
        if !forest {
            c.forest = None;
        }
    };
    trim(&mut base);
    // A style part the same: it holds the classifiers of its features.
    if let Some(part) = base.styles.as_mut().and_then(|s| s.part.as_deref_mut()) {
        trim(part);
    }
    let clips = crate::train::config_clips(&base, schemes)?.actions;
    let mut folds = Vec::new();
    for (label, holdout) in holdouts(scheme, &base, &clips)? {
        progress(&label);
        let (train, held) = holdout.split(clips.clone(), base.data.seed);
        if held.is_empty() || train.is_empty() {
            continue;
        }
        let mut fold_config = base.clone();
        fold_config.data.fold = Some(holdout);
        let (recognizer, _) = crate::train::train(&fold_config, maps, schemes, &|_, _| {})?;
        let reports = methods
            .iter()
            .map(|&m| evaluate(&recognizer, &held, maps, m))
            .collect();
        folds.push(Fold {
            held_out: label,
            trained: train.len(),
            reports,
        });
    }
    if folds.is_empty() {
        return Err(TrainError::NoFolds);
    }
    let summaries = methods
        .iter()
        .enumerate()
        .map(|(i, &method)| {
            fn of(f: &Fold, i: usize) -> &Report {
                &f.reports[i]
            }
            let of = |f| of(f, i);
            let (action_mean, action_sd) = mean_sd(
                &folds
                    .iter()
                    .map(|f| of(f).action_accuracy)
                    .collect::<Vec<_>>(),
            );
            let (style_mean, style_sd) = mean_sd(
                &folds
                    .iter()
                    .map(|f| of(f).style_accuracy)
                    .collect::<Vec<_>>(),
            );
            let verdicts = folds.iter().flat_map(|f| of(f).verdicts.clone()).collect();
            let failures = folds.iter().flat_map(|f| of(f).failures.clone()).collect();
            let seconds = folds.iter().map(|f| of(f).seconds_per_clip).sum::<f64>()
                / folds.len().max(1) as f64;
            Summary {
                method,
                action_mean,
                action_sd,
                style_mean,
                style_sd,
                pooled: tally(method, seconds, verdicts, failures),
            }
        })
        .collect();
    Ok(CrossValidation {
        scheme,
        folds,
        summaries,
    })
}

impl CrossValidation {
    /// The per-fold lines, the mean ± spread per method, and each method's pooled table. The
    /// style figures are left out when no clip has a style label (actions-only data).
    pub fn to_text(&self) -> String {
        use std::fmt::Write as _;
        let mut s = String::new();
        let pct = |x: f64| 100.0 * x;
        let styled = self.summaries.iter().any(|m| {
            m.pooled
                .rows
                .iter()
                .any(|r| r.style != crate::dataset::selection::NO_STYLE)
        });
        for fold in &self.folds {
            let held = fold.reports.first().map_or(0, |r| r.clips);
            let _ = write!(
                s,
                "{:<40} trained on {:>4}, held out {held:>4}:",
                fold.held_out, fold.trained
            );
            for r in &fold.reports {
                let _ = write!(
                    s,
                    "  {} action {:.2}%",
                    r.method.name(),
                    pct(r.action_accuracy)
                );
                if styled {
                    let _ = write!(s, " style {:.2}%", pct(r.style_accuracy));
                }
            }
            s.push('\n');
        }
        for m in &self.summaries {
            let (name, n) = (m.method.name(), self.folds.len());
            let _ = write!(
                s,
                "\n== {name} over {n} folds: action {:.2}% ± {:.2}",
                pct(m.action_mean),
                pct(m.action_sd)
            );
            if styled {
                let _ = write!(
                    s,
                    ", style {:.2}% ± {:.2}",
                    pct(m.style_mean),
                    pct(m.style_sd)
                );
            }
            let _ = writeln!(s, " (mean ± sd); pooled:");
            s.push_str(&m.pooled.to_text());
        }
        s
    }
}
