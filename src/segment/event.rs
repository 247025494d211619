//! What the segmenter reports: decided segments and the events around them.

use super::decoder::Span;

/// A decided segment (frames are the input stream's).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// Action index (see [`Segmenter::action_name`](super::Segmenter::action_name)).
    pub action: usize,
    /// Style index within the action (see [`Segmenter::style_name`](super::Segmenter::style_name)).
    pub style: Option<usize>,
    /// First frame.
    pub start_frame: u64,
    /// Last frame (inclusive).
    pub end_frame: u64,
    /// Softmax share of the action over its rivals on the segment's frames.
    pub confidence: f64,
    /// The same for the style.
    pub style_confidence: Option<f64>,
    /// How the segment's score under its action's model compares with that model's training
    /// clips (see [`mod@crate::recognizer::familiarity`]); `None` without training scores.
    pub familiarity: Option<f64>,
    /// The same for the style.
    pub style_familiarity: Option<f64>,
    /// The frame at which the segment was decided.
    pub decided_frame: u64,
}

/// What the segmenter reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Event {
    /// An action seems under way.
    Onset {
        /// Action index.
        action: usize,
        /// Estimated first frame.
        start_frame: u64,
        /// The frame now.
        frame: u64,
    },
    /// A decided segment.
    Segment(Segment),
    /// An `onset` that will not become a segment: the best path no longer holds that action
    /// from that start (it went back to the background, or another onset replaced it, or a
    /// segment was decided past it).
    Cancel {
        /// Action index of the onset.
        action: usize,
        /// The onset's estimated first frame.
        start_frame: u64,
        /// The frame now.
        frame: u64,
    },
    /// Every `likelihood_every` frames: which model leads now, and how far into it the
    /// performer seems to be. The normalised likelihoods are [`Segmenter::likelihoods`](super::Segmenter::likelihoods).
    Likelihoods {
        /// The frame now.
        frame: u64,
        /// The leading model (0 = background).
        leader: usize,
        /// Estimated phase in the leading action, 0..1: frames since its start over the
        /// action's mean training length, capped at 1 (0 in the background). The action
        /// models are ergodic, so this is a duration estimate, not a state position.
        phase: f64,
    },
}

/// An onset not yet confirmed by a segment, in observation frames and the input's frames.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Pending {
    pub(super) action: usize,
    /// First observation of the action on the path, and the observation the onset came at.
    pub(super) start: u64,
    pub(super) at: u64,
    /// The onset event's `start_frame`.
    pub(super) start_frame: u64,
}

impl Pending {
    /// Whether `span` is this onset's segment: same action, over the onset's frames.
    pub(super) fn confirmed_by(&self, span: &Span) -> bool {
        span.action == self.action && span.start <= self.at && span.end >= self.start
    }
}
