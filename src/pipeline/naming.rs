//! From the segmenter's events (indices, model frames) to the pipeline's [`Event`]s (names,
//! the input's frames and seconds), live and over a whole clip (`motif segment --json`).

use std::sync::Arc;

use serde_json::Value;

use super::event::{Classes, Event, Likelihoods, Onset, Segment};
use super::recycle::Buffers;
use crate::segment::{Event as SegmentEvent, Segmenter};

/// How model frame numbers become the input's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameMap {
    /// Input frames per model frame.
    pub ratio: f64,
    /// How far the resampler's output lags its input, in input frames (a causal anti-alias
    /// filter's delay; 0 offline and going up).
    pub delay: f64,
}

impl FrameMap {
    /// Where the motion of model frame `f` was in the input: a segment's start and end, a
    /// likelihood's frame.
    pub fn content(&self, f: u64) -> u64 {
        (f as f64 * self.ratio - self.delay).round().max(0.0) as u64
    }

    /// The input frame that had arrived when model frame `f` was scored: when an event was
    /// sent (`frame` of an onset or cancel, `decided_frame`).
    pub fn arrived(&self, f: u64) -> u64 {
        (f as f64 * self.ratio).round() as u64
    }
}

/// Turns the segmenter's events into the pipeline's: names from the model, the input's frame
/// numbers, seconds, and scores in recycled buffers (nothing allocated once warm).
#[derive(Debug)]
pub struct Namer {
    performer: Option<Arc<str>>,
    classes: Arc<Classes>,
    /// Model frames to the input's.
    frames: FrameMap,
    /// The input's rate, for times.
    fps_in: f64,
    buffers: Buffers,
}

impl Namer {
    /// Events of `performer` (none offline) named as `segmenter` names its classes.
    pub fn new(
        performer: Option<Arc<str>>,
        segmenter: &Segmenter,
        frames: FrameMap,
        fps_in: f64,
    ) -> Namer {
        Namer {
            performer,
            classes: Arc::new(Classes::of(segmenter)),
            frames,
            fps_in,
            buffers: Buffers::default(),
        }
    }

    /// The typed event for `event`, read with what `s` holds for it (likelihoods, scores).
    pub fn event(&mut self, s: &Segmenter, event: &SegmentEvent) -> Event {
        let (frames, fps_in) = (&self.frames, self.fps_in);
        let performer = self.performer.clone();
        match *event {
            SegmentEvent::Onset {
                action,
                start_frame,
                frame,
            }
            | SegmentEvent::Cancel {
                action,
                start_frame,
                frame,
            } => {
                let onset = Onset {
                    performer,
                    action: self.classes.actions[action].clone(),
                    start_frame: frames.content(start_frame),
                    frame: frames.arrived(frame),
                    time: frames.arrived(frame) as f64 / fps_in,
                };
                if matches!(event, SegmentEvent::Onset { .. }) {
                    Event::Onset(onset)
                } else {
                    Event::Cancel(onset)
                }
            }
            SegmentEvent::Likelihoods {
                frame,
                leader,
                phase,
            } => Event::Likelihoods(Likelihoods {
                performer,
                classes: self.classes.clone(),
                frame: frames.content(frame),
                time: frames.content(frame) as f64 / fps_in,
                leader,
                phase,
                values: self.buffers.fill(s.likelihoods().iter().copied()),
            }),
            SegmentEvent::Segment(seg) => {
                let (start, end) = (
                    frames.content(seg.start_frame),
                    frames.content(seg.end_frame),
                );
                let decided = frames.arrived(seg.decided_frame);
                let scores = s.segment_scores();
                Event::Segment(Segment {
                    performer,
                    classes: self.classes.clone(),
                    action: seg.action,
                    style: seg.style,
                    start_frame: start,
                    end_frame: end,
                    start_time: start as f64 / fps_in,
                    end_time: end as f64 / fps_in,
                    confidence: seg.confidence,
                    style_confidence: seg.style_confidence,
                    familiarity: seg.familiarity,
                    style_familiarity: seg.style_familiarity,
                    action_scores: self.buffers.fill(scores.iter().skip(1).copied()),
                    style_scores: self
                        .buffers
                        .fill(s.style_scores(seg.action).iter().copied()),
                    decided_frame: decided,
                    latency_s: (decided as f64 - end as f64) / fps_in,
                })
            }
        }
    }
}

/// Why a clip cannot be segmented.
#[derive(Debug, thiserror::Error)]
pub enum ClipEventsError {
    /// The clip cannot be brought to the model's rate.
    #[error(transparent)]
    Resample(#[from] crate::transforms::resample::ResampleError),
    /// The model cannot run on the clip's skeleton.
    #[error(transparent)]
    Segment(#[from] crate::segment::SegmentError),
}

/// Every event of the online stage over a whole clip (resampled to the model's rate first),
/// in the clip's own frames, as JSON: what `motif segment --json` prints.
pub fn clip_events(
    recognizer: &crate::recognizer::Recognizer,
    clip: &crate::clip::Clip,
    maps: &crate::skeleton::canonical::CanonicalMaps,
    config: crate::segment::SegmenterConfig,
) -> Result<Vec<Value>, ClipEventsError> {
    let fps_in = crate::frame::nominal_fps(clip.motion.fps());
    let fps = recognizer.preprocess.fps;
    let motion = crate::transforms::resample::resample(&clip.skeleton, &clip.motion, fps)?;
    let mut segmenter = Segmenter::new(recognizer, &clip.skeleton, maps, config)?;
    // Offline resampling is zero phase: no delay.
    let frames = FrameMap {
        ratio: fps_in / fps,
        delay: 0.0,
    };
    let mut namer = Namer::new(None, &segmenter, frames, fps_in);
    let mut lines = Vec::new();
    let mut collect = |s: &Segmenter, e: SegmentEvent| {
        lines.push(serde_json::to_value(namer.event(s, &e)).unwrap_or(Value::Null));
    };
    for frame in motion.frames() {
        segmenter.process(frame, &mut collect);
    }
    segmenter.flush(&mut collect);
    Ok(lines)
}

#[cfg(test)]
mod tests {
    use super::FrameMap;

    #[test]
    fn motion_frames_lose_the_resampler_delay_and_arrival_frames_do_not() {
        // 120 fps in, a 30 fps model, an anti-alias filter 4.02 input frames behind.
        let frames = FrameMap {
            ratio: 4.0,
            delay: 4.02,
        };
        assert_eq!(frames.content(100), 396);
        assert_eq!(frames.arrived(100), 400);
        // Never before the stream's first frame.
        assert_eq!(frames.content(0), 0);
        assert_eq!(frames.content(1), 0);
        let same = FrameMap {
            ratio: 1.0,
            delay: 0.0,
        };
        assert_eq!((same.content(7), same.arrived(7)), (7, 7));
    }
}
