//! Re-stylisation evaluation (METHOD.md §5, thesis Tables 7.7–7.8): every held-out take of a
//! source style is turned into the target style with the model's Γ, and the output is judged
//! three ways:
//!
//! - **PCC** (eq. 6.12): the output against each training take of the target style and of the
//!   source style: the Pearson correlation per rotation channel of the changed joints, averaged,
//!   gives ρ(tr) (mean over target takes) and ρ(in) (mean over source takes); the
//!   transformation succeeds when ρ(tr) > ρ(in). The thesis warped the output to each take's
//!   length; these takes hold several gait cycles (unlike the thesis's), so both are first
//!   reduced to their mean gait cycle (64 phase bins), which aligns step with step.
//! - **Classifier**: the model's own HMMs label the output: the style should be the target,
//!   and the action unchanged (two checks the thesis did not have).
//! - **Foot skate**: the mean horizontal speed of each foot while it is in contact (within 3 cm
//!   of its lowest height in the take), before and after, in cm/s.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use rayon::prelude::*;
use serde::Serialize;

use crate::clip::Clip;
use crate::dataset::selection::Selected;
use crate::recognizer::Recognizer;
use crate::restyle::additive::{Space, StyleDelta};
use crate::skeleton::canonical::CanonicalMaps;

mod measures;
pub use measures::CycleCurves;
use measures::{cycle_curves, pcc, skate};

/// One transformed take.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RestyleTrial {
    /// The take.
    pub file: String,
    /// Action.
    pub action: String,
    /// Source style.
    pub from: String,
    /// Target style.
    pub to: String,
    /// Mean PCC against the target style's training takes.
    pub rho_target: f64,
    /// Mean PCC against the source style's training takes.
    pub rho_source: f64,
    /// The classifier's style for the output.
    pub classified_style: Option<String>,
    /// The classifier's action for the output.
    pub classified_action: String,
    /// Foot skate before, cm/s.
    pub skate_before: f64,
    /// Foot skate after, cm/s.
    pub skate_after: f64,
    /// The mean gait cycle of a few leg channels before and after, with the target style's
    /// (for plots; the first take of each of the first [`CURVE_PAIRS`] transformations).
    #[serde(skip)]
    pub curves: Option<CycleCurves>,
}

/// Transformations whose first take's cycle curves are kept.
pub const CURVE_PAIRS: usize = 4;

/// The whole evaluation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RestyleReport {
    /// Every trial.
    pub trials: Vec<RestyleTrial>,
    /// How the takes were restyled.
    pub how: How,
    /// The weight.
    pub weight: f64,
}

/// How the held-out takes are restyled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum How {
    /// The additive model, Γ added in this space.
    Additive(Space),
    /// The additive model with each cycle retimed to the target's cadence.
    Retimed(Space),
    /// The ANN transfer networks.
    Forest,
}

/// Runs every Γ of the model on the held-out takes of its source style; `training` gives the
/// model's training takes (for the PCC references, at most `references` per style).
pub fn evaluate(
    recognizer: &Recognizer,
    held_out: &[Selected],
    training: &[Selected],
    maps: &CanonicalMaps,
    how: How,
    weight: f64,
    references: usize,
) -> Result<RestyleReport, String> {
    let forest =
        match how {
            How::Forest => Some(recognizer.restyle_forest.as_ref().ok_or(
                "the model has no transfer networks (train it with [restyle] forest = true)",
            )?),
            _ => None,
        };
    let read = |s: &Selected| s.read().ok();
    let mut reference: BTreeMap<(String, String), Vec<Clip>> = BTreeMap::new();
    for s in training {
        let list = reference
            .entry((s.action.clone(), s.style.clone()))
            .or_default();
        if list.len() < references
            && let Some(c) = read(s)
        {
            list.push(c);
        }
    }
    let jobs: Vec<(&StyleDelta, &Selected)> = recognizer
        .restyle
        .iter()
        .flat_map(|d| {
            held_out
                .iter()
                .filter(move |s| s.action == d.action && s.style == d.from)
                .map(move |s| (d, s))
        })
        .collect();
    // The first job of each of the first CURVE_PAIRS transformations keeps its curves.
    let mut pairs = Vec::new();
    let with_curves: Vec<bool> = jobs
        .iter()
        .map(|(d, _)| {
            let pair = (&d.action, &d.from, &d.to);
            let first = pairs.len() < CURVE_PAIRS && !pairs.contains(&pair);
            if first {
                pairs.push(pair);
            }
            first
        })
        .collect();
    let run = Run {
        recognizer,
        maps,
        how,
        forest,
        weight,
        reference: &reference,
    };
    let trials = jobs
        .par_iter()
        .zip(&with_curves)
        .filter_map(|((d, s), &keep_curves)| run.trial(d, s, keep_curves))
        .collect();
    Ok(RestyleReport {
        trials,
        how,
        weight,
    })
}

/// What every trial of an evaluation shares.
struct Run<'a> {
    recognizer: &'a Recognizer,
    maps: &'a CanonicalMaps,
    how: How,
    forest: Option<&'a crate::restyle::forest::PoseForest>,
    weight: f64,
    /// Training clips per (action, style), the references of the correlations.
    reference: &'a BTreeMap<(String, String), Vec<Clip>>,
}

impl Run<'_> {
    /// Restyles held-out clip `s` by `d`, then measures it: its correlation with the target
    /// and the source style's references, how it is classified, foot skate, and (with
    /// `keep_curves`) one gait cycle's curves.
    fn trial(&self, d: &StyleDelta, s: &Selected, keep_curves: bool) -> Option<RestyleTrial> {
        let (recognizer, maps, reference) = (self.recognizer, self.maps, self.reference);
        let (how, forest, weight) = (self.how, self.forest, self.weight);
        let clip = s.read().ok()?;
        let map = maps.resolve_with(&clip.skeleton, Some(&clip.motion)).ok()?;
        let motion = match (how, forest) {
            (How::Additive(space), _) => d.apply(&clip.skeleton, &map, &clip.motion, weight, space),
            (How::Retimed(space), _) => {
                d.apply_retimed(&clip.skeleton, &map, &clip.motion, weight, space)
            }
            (How::Forest, Some(f)) => {
                f.transfer(&clip.skeleton, &clip.motion, &d.action, &d.to, weight)
            }
            (How::Forest, None) => return None,
        }
        .ok()?;
        let joints: Vec<usize> = d
            .joints
            .iter()
            .filter_map(|j| clip.skeleton.find(&j.name))
            .collect();
        let channels = clip.skeleton.rotation_channels_of(&joints);
        let mean = |style: &str| -> f64 {
            let samples = reference
                .get(&(d.action.clone(), style.to_string()))
                .map(Vec::as_slice)
                .unwrap_or(&[]);
            let v: Vec<f64> = samples
                .iter()
                .filter(|r| r.skeleton.channel_count() == clip.skeleton.channel_count())
                .filter_map(|r| pcc(&clip.skeleton, &map, &motion, &r.motion, &channels))
                .collect();
            v.iter().sum::<f64>() / v.len().max(1) as f64
        };
        let (rho_target, rho_source) = (mean(&d.to), mean(&d.from));
        let curves = if keep_curves {
            let targets = reference
                .get(&(d.action.clone(), d.to.clone()))
                .map(Vec::as_slice)
                .unwrap_or(&[]);
            cycle_curves(&clip.skeleton, &map, &clip.motion, &motion, targets)
        } else {
            None
        };
        let output = Clip {
            skeleton: clip.skeleton.clone(),
            motion,
            source: None,
            warnings: Vec::new(),
        };
        let c = recognizer.classify(&output, maps).ok()?;
        Some(RestyleTrial {
            file: clip.file_name().to_string(),
            action: d.action.clone(),
            from: d.from.clone(),
            to: d.to.clone(),
            rho_target,
            rho_source,
            classified_style: c.style,
            classified_action: c.action,
            skate_before: skate(&clip, maps),
            skate_after: skate(&output, maps),
            curves,
        })
    }
}

impl RestyleReport {
    /// Share of trials meeting `f`.
    fn share(trials: &[&RestyleTrial], f: impl Fn(&RestyleTrial) -> bool) -> f64 {
        trials.iter().filter(|t| f(t)).count() as f64 / trials.len().max(1) as f64
    }

    /// PCC success, classifier agreement, action kept, over all trials.
    pub fn totals(&self) -> (f64, f64, f64) {
        let all: Vec<&RestyleTrial> = self.trials.iter().collect();
        (
            Self::share(&all, |t| t.rho_target > t.rho_source),
            Self::share(&all, |t| {
                t.classified_style.as_deref() == Some(t.to.as_str())
            }),
            Self::share(&all, |t| t.classified_action == t.action),
        )
    }

    /// How the takes were restyled, in words.
    pub fn how_text(&self) -> String {
        match self.how {
            How::Additive(s) => format!("additive, {s:?} space"),
            How::Retimed(s) => format!("additive, {s:?} space, retimed"),
            How::Forest => "ANN transfer".into(),
        }
    }

    /// Tables 7.7–7.8 rows: per action and pair, then all, as `[action, transformation,
    /// takes, PCC, style, action, skate in, skate out]`.
    pub fn table(&self) -> Vec<[String; 8]> {
        let mut groups: BTreeMap<(String, String, String), Vec<&RestyleTrial>> = BTreeMap::new();
        for t in &self.trials {
            groups
                .entry((t.action.clone(), t.from.clone(), t.to.clone()))
                .or_default()
                .push(t);
        }
        let mean = |v: &[&RestyleTrial], f: &dyn Fn(&RestyleTrial) -> f64| {
            v.iter().map(|t| f(t)).sum::<f64>() / v.len().max(1) as f64
        };
        let row = |action: String, pair: String, list: &[&RestyleTrial]| {
            let pct = |x: f64| format!("{:.1}%", 100.0 * x);
            [
                action,
                pair,
                list.len().to_string(),
                pct(Self::share(list, |t| t.rho_target > t.rho_source)),
                pct(Self::share(list, |t| {
                    t.classified_style.as_deref() == Some(t.to.as_str())
                })),
                pct(Self::share(list, |t| t.classified_action == t.action)),
                format!("{:.1}", mean(list, &|t| t.skate_before)),
                format!("{:.1}", mean(list, &|t| t.skate_after)),
            ]
        };
        let mut rows: Vec<[String; 8]> = groups
            .iter()
            .map(|((action, from, to), list)| row(action.clone(), format!("{from} → {to}"), list))
            .collect();
        let all: Vec<&RestyleTrial> = self.trials.iter().collect();
        rows.push(row("all".into(), String::new(), &all));
        rows
    }

    /// Tables 7.7–7.8: per action and pair.
    pub fn to_text(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(
            out,
            "{:<6} {:<22} {:>5} {:>8} {:>8} {:>8} {:>9} {:>9}   (weight {}, {})",
            "action",
            "transformation",
            "takes",
            "PCC",
            "style",
            "action",
            "skate in",
            "skate out",
            self.weight,
            self.how_text()
        );
        for [action, pair, takes, pcc, style, kept, skate_in, skate_out] in self.table() {
            let _ = writeln!(
                out,
                "{action:<6} {pair:<22} {takes:>5} {pcc:>8} {style:>8} {kept:>8} {skate_in:>9} {skate_out:>9}"
            );
        }
        let _ = writeln!(
            out,
            "PCC: output closer to the target style's takes than to the source's (eq. 6.12); style and action: the model's HMMs on the output; skate: foot speed in contact, cm/s"
        );
        out
    }
}
