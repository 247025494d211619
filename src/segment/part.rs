//! The segmenter's style names and scores: its own style models', or its style part's
//! ([`super::part_stage`]) when the model has one.

use super::part_stage::Named;
use super::{Segmenter, Span};

impl Segmenter {
    /// The style name of an event's index under an action.
    pub fn style_name(&self, action: usize, style: usize) -> &str {
        match (&self.part, self.own_styles) {
            (Some(part), false) => &part.styles[action][style].0,
            _ => &self.styles[action][style].0,
        }
    }

    /// Per-frame log-likelihood of the last segment's style models, in style order.
    pub fn style_scores(&self, action: usize) -> &[f64] {
        match (&self.part, self.own_styles) {
            (Some(part), false) => &part.scores[..part.styles[action].len()],
            (None, false) => &[],
            _ => &self.style_scores[..self.styles[action].len()],
        }
    }

    /// The style the part names for `span` (none without a part stage).
    pub(super) fn part_style(&mut self, span: Span) -> Named {
        match &mut self.part {
            Some(part) => part.name(span.action, span.start, span.end),
            None => (None, None, None),
        }
    }
}
