//! What the online stage makes of one clip, for plots: each class's likelihood over time and
//! the segments found.

use serde_json::Value;

use super::plot::{self, PlotError, Series, Span};
use crate::clip::Clip;
use crate::pipeline::naming::{ClipEventsError, clip_events};
use crate::recognizer::Recognizer;
use crate::segment::SegmenterConfig;
use crate::skeleton::canonical::CanonicalMaps;

/// The stage's view of a clip.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// Background first, then the model's actions (the plots' colour order).
    pub classes: Vec<String>,
    /// Each class's normalised likelihood over time (seconds).
    pub curves: Vec<Series>,
    /// The segments found.
    pub found: Vec<Span>,
    /// The clip's length, seconds.
    pub length: f64,
}

/// Runs the online stage over `clip`, taking the likelihoods every `every` model frames.
pub fn trace(
    recognizer: &Recognizer,
    clip: &Clip,
    maps: &CanonicalMaps,
    every: u64,
) -> Result<Trace, ClipEventsError> {
    let config = SegmenterConfig {
        likelihood_every: every.max(1),
        ..SegmenterConfig::default()
    };
    let events = clip_events(recognizer, clip, maps, config)?;
    let mut classes = vec!["background".to_string()];
    classes.extend(recognizer.actions.iter().map(|a| a.name.clone()));
    let mut curves: Vec<Series> = classes
        .iter()
        .map(|c| Series {
            name: c.clone(),
            points: Vec::new(),
        })
        .collect();
    let mut found = Vec::new();
    for e in &events {
        match e["event"].as_str() {
            Some("likelihoods") => {
                let t = e["time"].as_f64().unwrap_or(0.0);
                for c in &mut curves {
                    if let Some(p) = e["likelihoods"][&c.name].as_f64() {
                        c.points.push((t, p));
                    }
                }
            }
            Some("segment") => found.push(span_of(e)),
            _ => {}
        }
    }
    Ok(Trace {
        classes,
        curves,
        found,
        length: clip.motion.len() as f64 / crate::frame::nominal_fps(clip.motion.fps()),
    })
}

/// A `segment` event as a span labelled with its action and style.
pub fn span_of(segment: &Value) -> Span {
    let action = segment["action"].as_str().unwrap_or("?").to_string();
    let label = match segment["style"].as_str() {
        Some(style) => format!("{action} · {style}"),
        None => action.clone(),
    };
    Span {
        start: segment["start_time"].as_f64().unwrap_or(0.0),
        end: segment["end_time"].as_f64().unwrap_or(0.0),
        class: action,
        label,
    }
}

impl Trace {
    /// The likelihood curves above the segments found, and under them the `truth` rows given
    /// (the clip's label, or a composed stream's true segments).
    pub fn plot(&self, title: &str, truth: &[(String, Vec<Span>)]) -> Result<String, PlotError> {
        let mut rows = vec![("found".to_string(), self.found.clone())];
        rows.extend(truth.iter().cloned());
        plot::timeline(
            title,
            &self.classes,
            &self.curves,
            "likelihood",
            &rows,
            self.length,
        )
    }
}
