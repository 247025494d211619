//! What a pipeline gives, and why one cannot be built.

use super::event::{Event, Values};
use crate::segment::SegmentError;
use crate::transforms::resample::ResampleError;

/// What a pipeline gives for a frame.
#[derive(Debug, Clone, PartialEq)]
pub enum Output {
    /// An event for the sinks.
    Event(Event),
    /// A frame as re-stylised, for `restyle.target` and the restyled recording.
    Restyled(Restyled),
}

/// A frame as re-stylised: the input's number and times, the restyled values.
#[derive(Debug, Clone, PartialEq)]
pub struct Restyled {
    /// The sender's frame number.
    pub number: u64,
    /// The sender's capture time, if it gave one.
    pub capture_time: Option<f64>,
    /// When the input frame arrived (seconds on the engine's clock).
    pub arrival: f64,
    /// Channel values in the skeleton's order.
    pub values: Values,
}

/// Why a performer's pipeline cannot be built.
#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    /// The segmenter cannot run this model on this skeleton.
    #[error(transparent)]
    Segment(#[from] SegmentError),
    /// The rate cannot be resampled.
    #[error(transparent)]
    Resample(#[from] ResampleError),
}
