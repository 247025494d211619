//! The thesis's nearest-neighbour segmentation (METHOD.md §2, Table 7.2) over a whole stream,
//! offline: see [`crate::model::knn`] for how references are placed and chosen. Each segment's
//! action and style are those of the reference that matched; its confidence is how far below
//! the method's threshold the match is (`1 − distance / threshold`).
//! With a style part ([`crate::recognizer::part`]) the references are the part's.

use super::Segment;
use crate::clip::Clip;
use crate::model::knn::Metric;
use crate::recognizer::{ClassifyError, Recognizer};
use crate::skeleton::canonical::CanonicalMaps;

/// The segments of `clip` (at the model's rate), in the clip's frames (a segment over feature
/// rows `a..=b` covers frames `a..=b + 1`).
pub fn segment(
    recognizer: &Recognizer,
    metric: Metric,
    clip: &Clip,
    maps: &CanonicalMaps,
) -> Result<Vec<(Segment, f64)>, ClassifyError> {
    // The references may be the style part's; the segments' action and style are numbered as
    // the model's own (its actions, and the styles it names, `style_classes`).
    let model = recognizer;
    let recognizer = recognizer.part_for(crate::recognizer::Method::KnnAbs);
    let knn = recognizer
        .knn
        .as_ref()
        .ok_or(ClassifyError::Missing("nearest-neighbour"))?;
    let rows = recognizer.feature_rows(clip, maps)?;
    let prepared = knn.prepare(&rows, recognizer.columns.len());
    let limit = knn.threshold(metric);
    Ok(knn
        .segment(metric, &prepared)
        .into_iter()
        .filter_map(|f| {
            let r = &knn.references[f.reference];
            let action = model.actions.iter().position(|a| a.name == r.action)?;
            let style = model
                .style_classes()
                .get(&r.action)
                .and_then(|list| list.iter().position(|m| m.name == r.style));
            let confidence = (1.0 - f.distance / limit).clamp(0.0, 1.0);
            Some((
                Segment {
                    action: action + 1,
                    style,
                    start_frame: f.start as u64,
                    end_frame: f.end as u64 + 1,
                    confidence,
                    style_confidence: None,
                    familiarity: None,
                    style_familiarity: None,
                    decided_frame: f.end as u64 + 1,
                },
                f.distance,
            ))
        })
        .collect())
}
