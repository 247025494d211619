//! Evaluation: classify labelled clips and lay the results out as the thesis's Table 7.5
//! (rows = action × style; columns = action accuracy, style accuracy; means per action;
//! overall), with confusion matrices.
//!
//! A clip's style counts as right when the predicted style equals its true style, whatever the
//! action verdict (the thesis reports the two accuracies separately).

pub mod crossval;
pub mod restyle;
pub mod segmentation;
pub mod streams;

use std::collections::BTreeMap;
use std::fmt::Write as _;

use rayon::prelude::*;
use serde::Serialize;

use crate::dataset::selection::{NO_STYLE, Selected};
use crate::recognizer::{Method, Recognizer, UNFAMILIAR};
use crate::skeleton::canonical::CanonicalMaps;

/// One clip's verdict.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Verdict {
    /// The file.
    pub file: String,
    /// True action class.
    pub action: String,
    /// True style.
    pub style: String,
    /// Predicted action.
    pub predicted_action: String,
    /// Predicted style.
    pub predicted_style: Option<String>,
    /// The predicted action's familiarity (HMMs of a model with training scores).
    pub familiarity: Option<f64>,
    /// The predicted style's familiarity.
    pub style_familiarity: Option<f64>,
}

/// How many clips scored below [`UNFAMILIAR`] against the training clips of their predicted
/// class, and how many of those were wrong.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Familiarity {
    /// Clips with a familiarity (the others' models have no training scores).
    pub clips: usize,
    /// Clips whose action is unfamiliar.
    pub action_unfamiliar: usize,
    /// Clips with the wrong action.
    pub action_wrong: usize,
    /// Clips with the wrong action that are flagged unfamiliar.
    pub action_wrong_unfamiliar: usize,
    /// Clips whose style is unfamiliar.
    pub style_unfamiliar: usize,
    /// Clips with the wrong style.
    pub style_wrong: usize,
    /// Clips with the wrong style that are flagged unfamiliar.
    pub style_wrong_unfamiliar: usize,
}

impl Familiarity {
    fn of(verdicts: &[Verdict]) -> Option<Familiarity> {
        let scored: Vec<&Verdict> = verdicts
            .iter()
            .filter(|v| v.familiarity.is_some())
            .collect();
        if scored.is_empty() {
            return None;
        }
        let low = |f: Option<f64>| f.is_some_and(|f| f < UNFAMILIAR);
        let count = |keep: &dyn Fn(&Verdict) -> bool| scored.iter().filter(|v| keep(v)).count();
        let action_wrong = |v: &Verdict| v.predicted_action != v.action;
        let style_wrong = |v: &Verdict| v.predicted_style.as_deref() != Some(v.style.as_str());
        Some(Familiarity {
            clips: scored.len(),
            action_unfamiliar: count(&|v| low(v.familiarity)),
            action_wrong: count(&action_wrong),
            action_wrong_unfamiliar: count(&|v| action_wrong(v) && low(v.familiarity)),
            style_unfamiliar: count(&|v| low(v.style_familiarity)),
            style_wrong: count(&style_wrong),
            style_wrong_unfamiliar: count(&|v| style_wrong(v) && low(v.style_familiarity)),
        })
    }
}

/// One (action, style) row of the table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    /// Action class.
    pub action: String,
    /// Style.
    pub style: String,
    /// Clips.
    pub clips: usize,
    /// Clips with the right action.
    pub action_correct: usize,
    /// Clips with the right style.
    pub style_correct: usize,
}

/// Everything an evaluation found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    /// The classifier.
    pub method: Method,
    /// Mean time to classify one clip (features included), seconds of one core.
    pub seconds_per_clip: f64,
    /// Per (action, style) cell.
    pub rows: Vec<Row>,
    /// Overall action accuracy (correct / clips).
    pub action_accuracy: f64,
    /// Overall style accuracy.
    pub style_accuracy: f64,
    /// Clips scored.
    pub clips: usize,
    /// Action confusion: true → predicted → count.
    pub action_confusion: BTreeMap<String, BTreeMap<String, usize>>,
    /// Style confusion: true → predicted → count.
    pub style_confusion: BTreeMap<String, BTreeMap<String, usize>>,
    /// Every verdict.
    pub verdicts: Vec<Verdict>,
    /// Clips that could not be scored, with why.
    pub failures: Vec<(String, String)>,
    /// Clips unlike their predicted class's training clips (HMMs; `None` for the others).
    pub familiarity: Option<Familiarity>,
}

/// Classifies every clip with `method` and tallies the results.
pub fn evaluate(
    recognizer: &Recognizer,
    clips: &[Selected],
    maps: &CanonicalMaps,
    method: Method,
) -> Report {
    type Outcome = Result<Verdict, (String, String)>;
    let timed: Vec<(Outcome, f64)> = clips
        .par_iter()
        .map(|s| {
            let file = s.display();
            let clip = match s.read() {
                Ok(c) => c,
                Err(e) => return (Err((file, e.to_string())), 0.0),
            };
            let started = std::time::Instant::now();
            let c = recognizer.classify_with(method, &clip, maps);
            let seconds = started.elapsed().as_secs_f64();
            let c = match c {
                Ok(c) => c,
                Err(e) => return (Err((file, e.to_string())), seconds),
            };
            (
                Ok(Verdict {
                    file,
                    action: s.action.clone(),
                    style: s.style.clone(),
                    predicted_action: c.action,
                    predicted_style: c.style,
                    familiarity: c.familiarity,
                    style_familiarity: c.style_familiarity,
                }),
                seconds,
            )
        })
        .collect();
    let seconds_per_clip = timed.iter().map(|t| t.1).sum::<f64>() / timed.len().max(1) as f64;
    let outcomes: Vec<Outcome> = timed.into_iter().map(|t| t.0).collect();
    let mut verdicts = Vec::new();
    let mut failures = Vec::new();
    for o in outcomes {
        match o {
            Ok(v) => verdicts.push(v),
            Err(f) => failures.push(f),
        }
    }
    tally(method, seconds_per_clip, verdicts, failures)
}

/// The thesis's greedy extension of nearest-neighbour classification (§4.2): the distance of
/// every test clip to every reference; the nearest (test, reference) pair of all is decided
/// (the test takes the reference's action and style), both are set aside, and again, the
/// references coming back once all are used.
pub fn evaluate_greedy(
    recognizer: &Recognizer,
    clips: &[Selected],
    maps: &CanonicalMaps,
    metric: crate::model::knn::Metric,
    method: Method,
) -> Report {
    let started = std::time::Instant::now();
    let recognizer = recognizer.part_for(method);
    let Some(knn) = &recognizer.knn else {
        return tally(
            method,
            0.0,
            Vec::new(),
            vec![("model".into(), "no references".into())],
        );
    };
    let prepared: Vec<Result<Vec<f32>, (String, String)>> = clips
        .par_iter()
        .map(|s| {
            let file = s.display();
            let clip = s.read().map_err(|e| (file.clone(), e.to_string()))?;
            let rows = recognizer
                .feature_rows(&clip, maps)
                .map_err(|e| (file.clone(), e.to_string()))?;
            Ok(knn.prepare(&rows, recognizer.columns.len()))
        })
        .collect();
    let mut failures = Vec::new();
    let mut tests = Vec::new();
    for (s, p) in clips.iter().zip(prepared) {
        match p {
            Ok(rows) => tests.push((s, rows)),
            Err(f) => failures.push(f),
        }
    }
    let distances: Vec<Vec<f64>> = tests
        .par_iter()
        .map(|(_, rows)| {
            knn.references
                .iter()
                .map(|r| knn.distance(metric, &r.rows, rows))
                .collect()
        })
        .collect();
    let mut open_tests: Vec<bool> = vec![true; tests.len()];
    let mut open_refs: Vec<bool> = vec![true; knn.references.len()];
    let mut verdicts = Vec::new();
    while open_tests.iter().any(|o| *o) {
        if !open_refs.iter().any(|o| *o) {
            open_refs.iter_mut().for_each(|o| *o = true);
        }
        let mut best: Option<(usize, usize, f64)> = None;
        for (t, row) in distances.iter().enumerate().filter(|(t, _)| open_tests[*t]) {
            for (r, d) in row.iter().enumerate().filter(|(r, _)| open_refs[*r]) {
                if best.is_none_or(|b| *d < b.2) {
                    best = Some((t, r, *d));
                }
            }
        }
        let Some((t, r, _)) = best else { break };
        open_tests[t] = false;
        open_refs[r] = false;
        let (s, _) = &tests[t];
        let reference = &knn.references[r];
        verdicts.push(Verdict {
            file: s.path.display().to_string(),
            action: s.action.clone(),
            style: s.style.clone(),
            predicted_action: reference.action.clone(),
            predicted_style: Some(reference.style.clone()),
            familiarity: None,
            style_familiarity: None,
        });
    }
    let seconds = started.elapsed().as_secs_f64() / tests.len().max(1) as f64;
    tally(method, seconds, verdicts, failures)
}

/// The table of a set of verdicts.
pub(crate) fn tally(
    method: Method,
    seconds_per_clip: f64,
    verdicts: Vec<Verdict>,
    failures: Vec<(String, String)>,
) -> Report {
    let mut cells: BTreeMap<(String, String), Row> = BTreeMap::new();
    let mut action_confusion: BTreeMap<String, BTreeMap<String, usize>> = BTreeMap::new();
    let mut style_confusion: BTreeMap<String, BTreeMap<String, usize>> = BTreeMap::new();
    for v in &verdicts {
        let row = cells
            .entry((v.action.clone(), v.style.clone()))
            .or_insert_with(|| Row {
                action: v.action.clone(),
                style: v.style.clone(),
                clips: 0,
                action_correct: 0,
                style_correct: 0,
            });
        row.clips += 1;
        row.action_correct += usize::from(v.predicted_action == v.action);
        row.style_correct += usize::from(v.predicted_style.as_deref() == Some(v.style.as_str()));
        *action_confusion
            .entry(v.action.clone())
            .or_default()
            .entry(v.predicted_action.clone())
            .or_default() += 1;
        if v.style == NO_STYLE {
            continue; // no style to judge
        }
        let predicted = v.predicted_style.clone().unwrap_or_else(|| "-".into());
        *style_confusion
            .entry(v.style.clone())
            .or_default()
            .entry(predicted)
            .or_default() += 1;
    }
    let rows: Vec<Row> = cells.into_values().collect();
    let clips = verdicts.len();
    let styled: usize = rows
        .iter()
        .filter(|r| r.style != NO_STYLE)
        .map(|r| r.clips)
        .sum();
    let ratio = |n: usize, d: usize| if d == 0 { 0.0 } else { n as f64 / d as f64 };
    Report {
        method,
        seconds_per_clip,
        action_accuracy: ratio(rows.iter().map(|r| r.action_correct).sum(), clips),
        style_accuracy: ratio(rows.iter().map(|r| r.style_correct).sum(), styled),
        rows,
        clips,
        action_confusion,
        style_confusion,
        familiarity: Familiarity::of(&verdicts),
        verdicts,
        failures,
    }
}

fn percent(n: usize, d: usize) -> String {
    if d == 0 {
        "-".into()
    } else {
        format!("{:.2}%", 100.0 * n as f64 / d as f64)
    }
}

fn confusion_text(
    out: &mut String,
    title: &str,
    table: &BTreeMap<String, BTreeMap<String, usize>>,
) {
    let mut predicted: Vec<&String> = table.values().flat_map(|m| m.keys()).collect();
    predicted.sort();
    predicted.dedup();
    let _ = writeln!(out, "\n{title} (rows: true, columns: predicted)");
    let _ = write!(out, "{:<12}", "");
    for p in &predicted {
        let _ = write!(out, "{p:>11}");
    }
    let _ = writeln!(out);
    for (truth, row) in table {
        let _ = write!(out, "{truth:<12}");
        for p in &predicted {
            let _ = write!(out, "{:>11}", row.get(*p).copied().unwrap_or(0));
        }
        let _ = writeln!(out);
    }
}

impl Report {
    /// The Table 7.5 rows: each (action, style), then each action's mean, then the overall
    /// figures, as `[action, style, clips, action accuracy, style accuracy]`.
    /// Clips with no style label (CMU's, HDM05's: [`NO_STYLE`]) have no style accuracy: their
    /// rows show `-`, and the means leave them out.
    pub fn table(&self) -> Vec<[String; 5]> {
        let mut out = Vec::new();
        // Per action: clips, actions right, styled clips, styles right.
        let mut by_action: BTreeMap<&str, [usize; 4]> = BTreeMap::new();
        for r in &self.rows {
            let styled = if r.style == NO_STYLE { 0 } else { r.clips };
            out.push([
                r.action.clone(),
                r.style.clone(),
                r.clips.to_string(),
                percent(r.action_correct, r.clips),
                percent(r.style_correct, styled),
            ]);
            let e = by_action.entry(&r.action).or_default();
            e[0] += r.clips;
            e[1] += r.action_correct;
            e[2] += styled;
            e[3] += r.style_correct;
        }
        for (action, [n, a, styled, s]) in &by_action {
            out.push([
                action.to_string(),
                "(mean)".into(),
                n.to_string(),
                percent(*a, *n),
                percent(*s, *styled),
            ]);
        }
        let [a, styled, s] = by_action.values().fold([0; 3], |acc, v| {
            [acc[0] + v[1], acc[1] + v[2], acc[2] + v[3]]
        });
        out.push([
            "overall".into(),
            String::new(),
            self.clips.to_string(),
            percent(a, self.clips),
            percent(s, styled),
        ]);
        out
    }

    /// How many clips were unlike their predicted class's training clips, and how many of
    /// them were wrong (`None` for a method or model without familiarity).
    pub fn familiarity_summary(&self) -> Option<String> {
        let f = self.familiarity.as_ref()?;
        Some(format!(
            "unlike their predicted class's training clips (familiarity < {UNFAMILIAR}): \
             actions {} of {} ({} of the {} wrong), styles {} of {} ({} of the {} wrong)",
            f.action_unfamiliar,
            f.clips,
            f.action_wrong_unfamiliar,
            f.action_wrong,
            f.style_unfamiliar,
            f.clips,
            f.style_wrong_unfamiliar,
            f.style_wrong
        ))
    }

    /// The report as text: [`Self::table`], the timing, the confusion matrices, failures.
    pub fn to_text(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(
            out,
            "{:<10} {:<11} {:>6} {:>10} {:>10}",
            "action", "style", "clips", "action", "style"
        );
        for [action, style, clips, a, s] in self.table() {
            let _ = writeln!(out, "{action:<10} {style:<11} {clips:>6} {a:>10} {s:>10}");
        }
        let _ = writeln!(
            out,
            "method {}: {:.2} ms per clip (features included, one core)",
            self.method.name(),
            1e3 * self.seconds_per_clip
        );
        if let Some(line) = self.familiarity_summary() {
            let _ = writeln!(out, "{line}");
        }
        confusion_text(&mut out, "action confusion", &self.action_confusion);
        confusion_text(&mut out, "style confusion", &self.style_confusion);
        for (file, why) in &self.failures {
            let _ = writeln!(out, "not scored: {file}: {why}");
        }
        out
    }
}
