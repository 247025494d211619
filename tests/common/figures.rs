//! Guards for the headline figures of `docs/RESULTS.md`: a test measures a figure, and the
//! guard fails when it moves from the value the page states by more than the stated tolerance,
//! either way (a figure that improves must be written down too), or when the page no longer
//! states that value. The shipped models and the evaluations are deterministic, so the
//! tolerance of a share is none beyond the page's own rounding, and that of a mean is what the
//! guard's caller states with a reason.

use super::repo;

/// `docs/RESULTS.md` as text.
fn results() -> String {
    std::fs::read_to_string(repo().join("docs/RESULTS.md")).expect("docs/RESULTS.md reads")
}

/// Fails unless `docs/RESULTS.md` holds `phrase`, whatever the line breaks and spacing.
pub fn stated_phrase(phrase: &str) {
    let squash = |t: &str| t.split_whitespace().collect::<Vec<_>>().join(" ");
    assert!(
        squash(&results()).contains(&squash(phrase)),
        "docs/RESULTS.md no longer states {phrase:?}"
    );
}

fn stated(what: &str, documented: &str) {
    assert!(
        results().contains(documented),
        "{what}: docs/RESULTS.md no longer states {documented}"
    );
}

/// `right` of `total` as `docs/RESULTS.md` writes a share: `documented` is either `"r/t"`
/// (exact) or a percentage with two decimals (`"98.78%"`) or one (`"98.6%"`), or `"100%"`,
/// matched to that rounding.
pub fn share(what: &str, right: usize, total: usize, documented: &str) {
    stated(what, documented);
    let percent = 100.0 * right as f64 / total.max(1) as f64;
    let measured = if documented.contains('/') {
        format!("{right}/{total}")
    } else if documented == "100%" || documented == "0%" {
        format!("{percent:.0}%")
    } else {
        let decimals = documented
            .trim_end_matches('%')
            .split_once('.')
            .map_or(0, |(_, d)| d.len());
        format!("{percent:.decimals$}%")
    };
    println!("{what}: {right}/{total} = {measured} (docs/RESULTS.md: {documented})");
    assert_eq!(
        measured, documented,
        "{what}: measured {right}/{total}, docs/RESULTS.md states {documented}"
    );
}

/// A measured value against the one `docs/RESULTS.md` states (`documented`, as written there),
/// within `tolerance`.
pub fn value(what: &str, measured: f64, documented: &str, tolerance: f64) {
    stated(what, documented);
    let expected: f64 = documented
        .trim_end_matches('%')
        .parse()
        .unwrap_or_else(|_| panic!("{what}: {documented} is not a number"));
    println!("{what}: {measured:.4} (docs/RESULTS.md: {documented} ± {tolerance})");
    assert!(
        (measured - expected).abs() <= tolerance,
        "{what}: measured {measured}, docs/RESULTS.md states {documented} (tolerance {tolerance})"
    );
}

/// The segmentation figures of an `eval segment --json` report.
#[derive(Debug, Clone, Copy)]
pub struct Segmentation {
    /// Clips found (right action, at least half the clip).
    pub detected: usize,
    /// Clips in the padded streams.
    pub trials: usize,
    /// Mean start and end errors of the detected clips, frames.
    pub start_error: f64,
    /// See `start_error`.
    pub end_error: f64,
    /// Segments beyond the clip's own in the padded streams.
    pub extra: u64,
    /// Segments in the distractor-only streams.
    pub false_segments: u64,
}

/// Reads [`Segmentation`] from a report.
pub fn segmentation(report: &serde_json::Value) -> Segmentation {
    let trials = report["trials"].as_array().expect("a report has trials");
    let hits: Vec<&serde_json::Value> = trials.iter().filter(|t| t["detected"] == true).collect();
    let mean = |k: &str| {
        hits.iter().map(|t| t[k].as_f64().unwrap()).sum::<f64>() / hits.len().max(1) as f64
    };
    Segmentation {
        detected: hits.len(),
        trials: trials.len(),
        start_error: mean("start_error"),
        end_error: mean("end_error"),
        extra: trials
            .iter()
            .map(|t| t["extra_segments"].as_u64().unwrap())
            .sum(),
        false_segments: report["false_segments"].as_u64().unwrap(),
    }
}
