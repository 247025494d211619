//! What the reader returns ([`Bvh`]) and its settings ([`ParseOptions`]).

use super::error::BvhWarning;
use crate::frame::Motion;
use crate::skeleton::Skeleton;

/// A parsed BVH text.
#[derive(Debug, Clone, PartialEq)]
pub struct Bvh {
    /// The hierarchy.
    pub skeleton: Skeleton,
    /// The frames, with `skeleton.channel_count()` values each.
    pub motion: Motion,
    /// Oddities that did not stop the read.
    pub warnings: Vec<BvhWarning>,
}

/// What to do when `Frames:` disagrees with the rows present.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FrameCountPolicy {
    /// Any disagreement is an error.
    Strict,
    /// Keep the rows present and warn, unless the shortfall exceeds
    /// `max(2, max_missing_fraction × declared)` frames, which means a truncated file
    /// (or a corrupt count such as `Frames: 99999999` over two rows) and is an error.
    /// Extra rows are always kept.
    Tolerant {
        /// The largest shortfall accepted, as a fraction of the declared count.
        max_missing_fraction: f64,
    },
    /// Keep whatever rows are present and warn.
    AcceptRows,
}

/// Reader settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParseOptions {
    /// What to do when `Frames:` disagrees with the rows present.
    pub frame_count: FrameCountPolicy,
    /// The deepest joint nesting accepted. Real skeletons are under 30 deep.
    pub max_depth: usize,
}

impl Default for ParseOptions {
    /// Tolerant of a shortfall up to 10% (at least 2 frames); nesting up to 256 levels.
    fn default() -> Self {
        ParseOptions {
            frame_count: FrameCountPolicy::Tolerant {
                max_missing_fraction: 0.1,
            },
            max_depth: 256,
        }
    }
}
