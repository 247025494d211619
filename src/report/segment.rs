//! The report of `motif eval segment --report DIR`: the Table 7.3 layout, the detection and
//! false-segment figures, and a few padded test streams drawn in full (likelihoods over time,
//! the segments found against the true pieces).

use super::plot::{self, PlotError, Series, Span};
use super::{Document, Table};
use crate::eval::segmentation::{Example, SegmentationReport};

/// Adds the evaluation's section and its example streams.
pub fn add(doc: &mut Document, report: &SegmentationReport) -> Result<(), PlotError> {
    let extra: usize = report.trials.iter().map(|t| t.extra_segments).sum();
    let rate = if report.distractor_minutes > 0.0 {
        report.false_segments as f64 / report.distractor_minutes
    } else {
        f64::NAN
    };
    doc.section("Segmentation (Table 7.3 layout)")
        .text(&format!(
            "Errors in frames at {} fps. Median decision latency {:.2} s. Extra segments in the \
         padded streams: {extra}. Distractor-only streams: {} false segments in {:.1} min \
         ({rate:.2} per minute).",
            report.fps,
            report.median_latency(),
            report.false_segments,
            report.distractor_minutes
        ));
    for line in [report.onset_summary(), report.style_summary()]
        .into_iter()
        .flatten()
    {
        doc.text(&super::sentence(line));
    }
    let mut table = Table::new(&[
        "action",
        "style",
        "clips",
        "detected",
        "start error",
        "end error",
    ]);
    for row in report.table() {
        table.row(row.to_vec());
    }
    doc.table(table);
    doc.section("Test streams").text(
        "A few padded streams in full: each class's likelihood over time, the segments found, \
         and the true pieces (padding, the clip, padding).",
    );
    for (i, e) in report.examples.iter().enumerate() {
        let title = format!("{} padded with {}", e.file, e.padding);
        doc.figure(
            &format!("stream-{}.svg", i + 1),
            stream_plot(&title, e)?,
            &title,
        );
    }
    Ok(())
}

fn spans(list: &[(f64, f64, String, String)]) -> Vec<Span> {
    list.iter()
        .map(|(start, end, class, label)| Span {
            start: *start,
            end: *end,
            class: class.clone(),
            label: label.clone(),
        })
        .collect()
}

/// One example stream: likelihood curves above the found and true rows.
pub fn stream_plot(title: &str, e: &Example) -> Result<String, PlotError> {
    let curves: Vec<Series> = e
        .classes
        .iter()
        .enumerate()
        .map(|(k, name)| Series {
            name: name.clone(),
            points: e
                .likelihoods
                .iter()
                .filter_map(|(t, l)| l.get(k).map(|p| (*t, *p)))
                .collect(),
        })
        .collect();
    let rows = vec![
        ("found".to_string(), spans(&e.found)),
        ("true".to_string(), spans(&e.truth)),
    ];
    plot::timeline(title, &e.classes, &curves, "likelihood", &rows, e.length)
}
