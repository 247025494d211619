//! The segmentation report as text: the Table 7.3 layout and its summary lines.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use super::{SegmentationReport, Trial};
use crate::recognizer::UNFAMILIAR;

fn stats(trials: &[&Trial], fps: f64) -> [String; 4] {
    let hits: Vec<&&Trial> = trials.iter().filter(|t| t.detected).collect();
    let mean = |f: &dyn Fn(&Trial) -> Option<f64>| {
        let v: Vec<f64> = hits.iter().filter_map(|t| f(t)).collect();
        if v.is_empty() {
            f64::NAN
        } else {
            v.iter().sum::<f64>() / v.len() as f64
        }
    };
    let error = |e: f64| format!("{e:.2} ({:.0} ms)", e / fps * 1000.0);
    [
        trials.len().to_string(),
        format!("{}/{}", hits.len(), trials.len()),
        error(mean(&|t| t.start_error)),
        error(mean(&|t| t.end_error)),
    ]
}

impl SegmentationReport {
    /// The Table 7.3 rows: each (action, style), then overall, as `[action, style, clips,
    /// detected, start error, end error]` (errors in frames, with milliseconds).
    pub fn table(&self) -> Vec<[String; 6]> {
        let mut cells: BTreeMap<(&str, &str), Vec<&Trial>> = BTreeMap::new();
        for t in &self.trials {
            cells.entry((&t.action, &t.style)).or_default().push(t);
        }
        let all: Vec<&Trial> = self.trials.iter().collect();
        cells
            .iter()
            .map(|((a, s), trials)| (a.to_string(), s.to_string(), trials))
            .chain(std::iter::once((
                "overall".to_string(),
                String::new(),
                &all,
            )))
            .map(|(a, s, trials)| {
                let [clips, detected, start, end] = stats(trials, self.fps);
                [a, s, clips, detected, start, end]
            })
            .collect()
    }

    /// The median decision latency, seconds.
    pub fn median_latency(&self) -> f64 {
        median(self.trials.iter().filter_map(|t| t.latency_s).collect())
    }

    /// The median onset latency (true start to the first onset), seconds; NaN without onsets.
    pub fn median_onset_latency(&self) -> f64 {
        median(
            self.trials
                .iter()
                .filter_map(|t| t.onset_latency_s)
                .collect(),
        )
    }

    /// The thesis's Table 7.3 layout, then detection, false segments and latency.
    pub fn to_text(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(
            out,
            "{:<10} {:<11} {:>5} {:>11} {:>17} {:>17}",
            "action", "style", "clips", "detected", "start error", "end error"
        );
        for [a, s, clips, detected, start, end] in self.table() {
            let _ = writeln!(
                out,
                "{a:<10} {s:<11} {clips:>5} {detected:>11} {start:>17} {end:>17}"
            );
        }
        let median = self.median_latency();
        let extra: usize = self.trials.iter().map(|t| t.extra_segments).sum();
        let _ = writeln!(
            out,
            "\nerrors in frames at {} fps; median decision latency {median:.2} s",
            self.fps
        );
        let _ = writeln!(out, "extra segments in the padded streams: {extra}");
        let rate = if self.distractor_minutes > 0.0 {
            self.false_segments as f64 / self.distractor_minutes
        } else {
            f64::NAN
        };
        let _ = writeln!(
            out,
            "distractor-only streams: {} false segments in {:.1} min ({rate:.2} per minute)",
            self.false_segments, self.distractor_minutes
        );
        if let Some(onsets) = self.onset_summary() {
            let _ = writeln!(out, "{onsets}");
        }
        if let Some(styles) = self.style_summary() {
            let _ = writeln!(out, "{styles}");
        }
        out
    }

    /// How many detected segments got the clip's style, and how many were unlike their
    /// class's training clips (`None` when no detected segment has a style).
    pub fn style_summary(&self) -> Option<String> {
        let detected: Vec<&Trial> = self
            .trials
            .iter()
            .filter(|t| t.detected && t.found_style.is_some())
            .collect();
        if detected.is_empty() {
            return None;
        }
        let wrong = |t: &&&Trial| t.found_style.as_deref() != Some(t.style.as_str());
        let low = |f: Option<f64>| f.is_some_and(|f| f < UNFAMILIAR);
        let mut line = format!(
            "styles of the detected segments: {} of {} right",
            detected.len() - detected.iter().filter(wrong).count(),
            detected.len()
        );
        if detected.iter().any(|t| t.familiarity.is_some()) {
            let _ = write!(
                line,
                "; unlike their class's training clips (familiarity < {UNFAMILIAR}): actions {} \
                 of {}, styles {} ({} of the {} wrong)",
                detected.iter().filter(|t| low(t.familiarity)).count(),
                detected.len(),
                detected.iter().filter(|t| low(t.style_familiarity)).count(),
                detected
                    .iter()
                    .filter(|t| wrong(t) && low(t.style_familiarity))
                    .count(),
                detected.iter().filter(wrong).count()
            );
        }
        Some(line)
    }

    /// How many clips had an onset, how soon, and how many onsets the distractor-only streams
    /// got (`None` without onsets: the nearest-neighbour methods).
    pub fn onset_summary(&self) -> Option<String> {
        let onsets = self
            .trials
            .iter()
            .filter(|t| t.onset_latency_s.is_some())
            .count();
        (onsets > 0).then(|| {
            format!(
                "onsets: {onsets} of {} clips announced, median {:.2} s after the true start; \
                 {} onsets in the distractor-only streams ({:.2} per minute), each later \
                 cancelled or a false segment",
                self.trials.len(),
                self.median_onset_latency(),
                self.false_onsets,
                self.false_onsets as f64 / self.distractor_minutes.max(f64::MIN_POSITIVE)
            )
        })
    }
}

/// The median of `values` (the upper one of an even count); NaN when empty.
fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values.get(values.len() / 2).copied().unwrap_or(f64::NAN)
}
