//! `motif segment`: run the online segmentation stage over a file, as fast as it can.

use std::path::PathBuf;

use clap::Args;
use serde_json::{Map, Value, json};

use super::{ConfigArgs, Reported};
use motif::clip::Clip;
use motif::frame::nominal_fps;
use motif::recognizer::Recognizer;
use motif::segment::{Event, Segmenter, SegmenterConfig};
use motif::transforms::resample;

/// Arguments of `motif segment`.
#[derive(Args)]
pub struct SegmentArgs {
    /// The model file (with a background model).
    #[arg(long, value_name = "FILE")]
    model: PathBuf,
    /// A BVH file, plain or gzipped, at any rate.
    #[arg(value_name = "FILE")]
    file: PathBuf,
    /// One JSON object per event (otherwise one line of text per segment).
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    extra: ConfigArgs,
}

/// One event as JSON, with names, times (s) and frames of the input file.
fn event_json(s: &Segmenter, event: &Event, to_input: &dyn Fn(u64) -> u64, fps_in: f64) -> Value {
    match *event {
        Event::Onset {
            action,
            start_frame,
            frame,
        } => json!({
            "event": "onset", "action": s.action_name(action),
            "start_frame": to_input(start_frame), "frame": to_input(frame),
            "time": to_input(frame) as f64 / fps_in,
        }),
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

/// Segments the file.
pub fn run(args: &SegmentArgs) -> anyhow::Result<()> {
    let recognizer = Recognizer::load(&args.model)
        .map_err(|e| Reported(format!("{}: {e}", args.model.display())))?;
    let maps = args.extra.maps()?;
    let clip = Clip::read(&args.file).map_err(|e| Reported(e.to_string()))?;
    let bad = |e: &dyn std::fmt::Display| Reported(format!("{}: {e}", args.file.display()));
    let fps_in = nominal_fps(clip.motion.fps());
    let fps = recognizer.preprocess.fps;
    let motion = resample::resample(&clip.skeleton, &clip.motion, fps).map_err(|e| bad(&e))?;
    let mut segmenter = Segmenter::new(
        &recognizer,
        &clip.skeleton,
        &maps,
        SegmenterConfig::default(),
    )
    .map_err(|e| bad(&e))?;
    let to_input = |f: u64| (f as f64 * fps_in / fps).round() as u64;
    let mut lines = Vec::new();
    let mut collect = |s: &Segmenter, e: Event| lines.push(event_json(s, &e, &to_input, fps_in));
    for frame in motion.frames() {
        segmenter.process(frame, &mut collect);
    }
    segmenter.flush(&mut collect);
    for line in lines {
        if args.json {
            println!("{line}");
        } else if line["event"] == "segment" {
            println!(
                "{:>7.2}–{:<7.2}s  frames {}–{}  {} ({:.0}%), style {}",
                line["start_time"].as_f64().unwrap_or(0.0),
                line["end_time"].as_f64().unwrap_or(0.0),
                line["start_frame"],
                line["end_frame"],
                line["action"].as_str().unwrap_or(""),
                100.0 * line["confidence"].as_f64().unwrap_or(0.0),
                line["style"].as_str().unwrap_or("-"),
            );
        }
    }
    Ok(())
}
