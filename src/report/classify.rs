//! The report of `motif eval classify --report DIR`: per classifier, the Table 7.5 layout, the
//! confusion matrices and per-class accuracy bars; then the online stage's likelihoods over a
//! few of the clips.

use std::collections::BTreeMap;

use super::plot::{self, PlotError, Span};
use super::{Document, Table};
use crate::eval::Report;

/// Rows, columns and counts of a confusion table (true → predicted → count); the columns
/// are every class predicted or true, so the diagonal lines up.
pub fn matrix(
    table: &BTreeMap<String, BTreeMap<String, usize>>,
) -> (Vec<String>, Vec<String>, Vec<Vec<usize>>) {
    let rows: Vec<String> = table.keys().cloned().collect();
    let mut columns = rows.clone();
    for p in table.values().flat_map(|m| m.keys()) {
        if !columns.contains(p) {
            columns.push(p.clone());
        }
    }
    let counts = rows
        .iter()
        .map(|r| {
            columns
                .iter()
                .map(|c| table[r].get(c).copied().unwrap_or(0))
                .collect()
        })
        .collect();
    (rows, columns, counts)
}

/// Adds `report`'s section: the table, both confusion matrices and the accuracy bars.
pub fn add(doc: &mut Document, report: &Report) -> Result<(), PlotError> {
    let method = report.method.name();
    doc.section(&format!("Classifier: {method}")).text(&format!(
        "{} clips: action {}, style {} ({:.2} ms per clip, features included, one core).",
        report.clips,
        super::percent(report.action_accuracy),
        super::percent(report.style_accuracy),
        1e3 * report.seconds_per_clip
    ));
    if let Some(line) = report.familiarity_summary() {
        doc.text(&super::sentence(line));
    }
    let mut table = Table::new(&[
        "action",
        "style",
        "clips",
        "action accuracy",
        "style accuracy",
    ]);
    for row in report.table() {
        table.row(row.to_vec());
    }
    doc.table(table);
    for (kind, confusion) in [
        ("action", &report.action_confusion),
        ("style", &report.style_confusion),
    ] {
        let (rows, columns, counts) = matrix(confusion);
        let title = format!("{kind} confusion ({method})");
        doc.figure(
            &format!("{method}-{kind}-confusion.svg"),
            plot::confusion(&title, &rows, &columns, &counts)?,
            &title,
        );
    }
    let labels: Vec<String> = report
        .rows
        .iter()
        .map(|r| format!("{} {}", r.action, r.style))
        .collect();
    let share = |n: usize, d: usize| {
        if d == 0 {
            0.0
        } else {
            100.0 * n as f64 / d as f64
        }
    };
    let series = vec![
        (
            "action".to_string(),
            report
                .rows
                .iter()
                .map(|r| share(r.action_correct, r.clips))
                .collect(),
        ),
        (
            "style".to_string(),
            report
                .rows
                .iter()
                .map(|r| share(r.style_correct, r.clips))
                .collect(),
        ),
    ];
    let title = format!("accuracy per action and style ({method})");
    doc.figure(
        &format!("{method}-accuracy.svg"),
        plot::bars(&title, &labels, &series)?,
        &title,
    );
    if !report.failures.is_empty() {
        let mut t = Table::new(&["not scored", "why"]);
        for (file, why) in &report.failures {
            t.row(vec![file.clone(), why.clone()]);
        }
        doc.table(t);
    }
    Ok(())
}

/// The truth row for a clip labelled `action` (a model class) and `style`, `length` s long.
pub fn label_row(action: &str, style: Option<&str>, length: f64) -> (String, Vec<Span>) {
    let label = match style {
        Some(s) => format!("{action} · {s}"),
        None => action.to_string(),
    };
    (
        "label".to_string(),
        vec![Span {
            start: 0.0,
            end: length,
            class: action.to_string(),
            label,
        }],
    )
}
