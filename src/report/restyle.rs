//! The report of `motif eval restyle --report DIR`: Tables 7.7–7.8 and, for the first take of
//! a few transformations, the left leg's joint curves over the mean gait cycle before and
//! after, against the target style's.

use super::plot::{self, PlotError, Series};
use super::{Document, Table};
use crate::eval::restyle::RestyleReport;

/// Adds the evaluation's section and its joint-curve plots.
pub fn add(doc: &mut Document, report: &RestyleReport) -> Result<(), PlotError> {
    let (pcc, style, kept) = report.totals();
    doc.section("Re-stylisation (Tables 7.7–7.8)")
        .text(&format!(
            "{} held-out takes, weight {}, {}: PCC success {}, style agreement {}, action kept {}. \
         PCC: the output closer to the target style's takes than to the source's (eq. 6.12); \
         style and action: the model's HMMs on the output; skate: foot speed in contact, cm/s.",
            report.trials.len(),
            report.weight,
            report.how_text(),
            super::percent(pcc),
            super::percent(style),
            super::percent(kept)
        ));
    let mut table = Table::new(&[
        "action",
        "transformation",
        "takes",
        "PCC",
        "style",
        "action kept",
        "skate in",
        "skate out",
    ]);
    for row in report.table() {
        table.row(row.to_vec());
    }
    doc.table(table);
    doc.section("Joint curves").text(
        "The mean gait cycle (64 phase bins from a left-foot contact) of the left thigh's and \
         knee's main rotation channel: the input take, the output, and the mean of the target \
         style's reference takes.",
    );
    let with_curves = report
        .trials
        .iter()
        .filter_map(|t| Some((t, t.curves.as_ref()?)));
    for (i, (t, c)) in with_curves.enumerate() {
        let title = format!("{}: {} → {} ({})", t.action, t.from, t.to, t.file);
        let phase = |values: &[f64]| -> Vec<(f64, f64)> {
            let n = values.len().max(1) as f64;
            values
                .iter()
                .enumerate()
                .map(|(k, v)| (k as f64 / n, *v))
                .collect()
        };
        let panels: Vec<(String, Vec<Series>)> = c
            .channels
            .iter()
            .enumerate()
            .map(|(k, name)| {
                let series = |label: &str, v: &[Vec<f64>]| Series {
                    name: label.to_string(),
                    points: phase(&v[k]),
                };
                (
                    name.clone(),
                    vec![
                        series(&format!("before ({})", t.from), &c.before),
                        series(&format!("after ({})", t.to), &c.after),
                        series(&format!("target ({})", t.to), &c.target),
                    ],
                )
            })
            .collect();
        doc.figure(
            &format!("curves-{}.svg", i + 1),
            plot::panels(&title, "phase", "degrees", &panels)?,
            &title,
        );
    }
    Ok(())
}
