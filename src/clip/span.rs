//! [`Span`]: a stretch of a take (a cut, [`crate::dataset::cuts`]), as [`super::Clip::excerpt`]
//! takes it.

use serde::{Deserialize, Serialize};

/// A span of a take, in milliseconds from its first frame (whole milliseconds keep
/// `dataset::selection::Selected` comparable and hashable).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Span {
    /// Start, ms.
    pub start_ms: u32,
    /// End, ms (after the start).
    pub end_ms: u32,
}

impl Span {
    /// The span's frames `[first, last)` in a take of `frames` frames at `fps`; `None` when it
    /// holds fewer than two frames of the take.
    pub fn frames(&self, fps: f64, frames: usize) -> Option<(usize, usize)> {
        let first = (self.start_ms as f64 * fps / 1000.0).round() as usize;
        let last = ((self.end_ms as f64 * fps / 1000.0).round() as usize).min(frames);
        (last >= first + 2).then_some((first, last))
    }
}
