//! Events as JSON objects (`docs/PROTOCOL.md`): what `motif segment --json` prints and what the
//! engine's sinks send.

use serde_json::{Map, Value, json};

use crate::segment::{Event, Segmenter};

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

/// One event as JSON, with names; `frames` turns model frame numbers into the input's, and
/// times are input frames over `fps_in`.
pub fn event_json(s: &Segmenter, event: &Event, frames: &FrameMap, fps_in: f64) -> Value {
    match *event {
        Event::Onset {
            action,
            start_frame,
            frame,
        }
        | Event::Cancel {
            action,
            start_frame,
            frame,
        } => json!({
            "event": if matches!(event, Event::Onset { .. }) { "onset" } else { "cancel" },
            "action": s.action_name(action),
            "start_frame": frames.content(start_frame), "frame": frames.arrived(frame),
            "time": frames.arrived(frame) as f64 / fps_in,
        }),
        Event::Likelihoods {
            frame,
            leader,
            phase,
        } => {
            let likelihoods: Map<String, Value> = s
                .likelihoods()
                .iter()
                .enumerate()
                .map(|(m, l)| (s.action_name(m).to_string(), (*l).into()))
                .collect();
            json!({
                "event": "likelihoods", "frame": frames.content(frame), "time": frames.content(frame) as f64 / fps_in,
                "leader": s.action_name(leader), "phase": phase, "likelihoods": likelihoods,
            })
        }
        Event::Segment(seg) => {
            let (start, end) = (
                frames.content(seg.start_frame),
                frames.content(seg.end_frame),
            );
            let action_scores: Map<String, Value> = (1..s.segment_scores().len())
                .map(|a| (s.action_name(a).to_string(), s.segment_scores()[a].into()))
                .collect();
            let style_scores: Map<String, Value> = s
                .style_scores(seg.action)
                .iter()
                .enumerate()
                .map(|(i, v)| (s.style_name(seg.action, i).to_string(), (*v).into()))
                .collect();
            json!({
                "event": "segment", "action": s.action_name(seg.action),
                "style": seg.style.map(|i| s.style_name(seg.action, i)),
                "start_frame": start, "end_frame": end,
                "start_time": start as f64 / fps_in, "end_time": end as f64 / fps_in,
                "confidence": seg.confidence, "style_confidence": seg.style_confidence,
                "familiarity": seg.familiarity, "style_familiarity": seg.style_familiarity,
                "action_scores": action_scores, "style_scores": style_scores,
                "decided_frame": frames.arrived(seg.decided_frame),
                "latency_s": (frames.arrived(seg.decided_frame) as f64 - end as f64) / fps_in,
            })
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
/// in the clip's own frames: what `motif segment --json` prints.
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
    let mut lines = Vec::new();
    let mut collect = |s: &Segmenter, e: Event| lines.push(event_json(s, &e, &frames, fps_in));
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
