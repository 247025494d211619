//! Events as JSON objects (`docs/PROTOCOL.md`): what `motif segment --json` prints and what the
//! engine's sinks send.

use serde_json::{Map, Value, json};

use crate::segment::{Event, Segmenter};

/// One event as JSON, with names; `to_input` turns a model frame number into the input's,
/// and times are input frames over `fps_in`.
pub fn event_json(
    s: &Segmenter,
    event: &Event,
    to_input: &dyn Fn(u64) -> u64,
    fps_in: f64,
) -> Value {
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
            "start_frame": to_input(start_frame), "frame": to_input(frame),
            "time": to_input(frame) as f64 / fps_in,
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
                "event": "likelihoods", "frame": to_input(frame), "time": to_input(frame) as f64 / fps_in,
                "leader": s.action_name(leader), "phase": phase, "likelihoods": likelihoods,
            })
        }
        Event::Segment(seg) => {
            let (start, end) = (to_input(seg.start_frame), to_input(seg.end_frame));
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
                "action_scores": action_scores, "style_scores": style_scores,
                "decided_frame": to_input(seg.decided_frame),
                "latency_s": (to_input(seg.decided_frame) as f64 - end as f64) / fps_in,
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
    let to_input = |f: u64| (f as f64 * fps_in / fps).round() as u64;
    let mut lines = Vec::new();
    let mut collect = |s: &Segmenter, e: Event| lines.push(event_json(s, &e, &to_input, fps_in));
    for frame in motion.frames() {
        segmenter.process(frame, &mut collect);
    }
    segmenter.flush(&mut collect);
    Ok(lines)
}
