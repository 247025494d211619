//! `motif segment`: run the online segmentation stage over a file, as fast as it can.

use std::path::PathBuf;

use clap::Args;
use serde_json::{Map, Value, json};

use super::eval::SegmentMethod as Method;
use super::{ConfigArgs, Reported, SegmenterArgs};
use motif::clip::Clip;
use motif::frame::nominal_fps;
use motif::recognizer::Recognizer;
use motif::segment::SegmenterConfig;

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
    /// Also emit a `likelihoods` event every N frames (online method, with --json).
    #[arg(long, value_name = "N", default_value_t = 0)]
    likelihoods: u64,
    /// online (the live stage) or exhaustive (the thesis's window search).
    #[arg(long, value_enum, default_value = "online")]
    method: Method,
    #[command(flatten)]
    segmenter: SegmenterArgs,
    #[command(flatten)]
    extra: ConfigArgs,
}

/// The thesis's search over the file's zero-phase features: one `segment` line per window.
fn exhaustive(
    recognizer: &Recognizer,
    clip: &Clip,
    maps: &motif::skeleton::canonical::CanonicalMaps,
    fps_in: f64,
) -> anyhow::Result<Vec<Value>> {
    let background = recognizer
        .background
        .as_ref()
        .ok_or_else(|| Reported("the model has no background model".into()))?;
    let rows = recognizer.feature_rows(clip, maps)?;
    let obs = recognizer.encode(&rows);
    let mut models = vec![background.hmm.clone()];
    let (mut min, mut max) = (vec![0], vec![0]);
    for a in &recognizer.actions {
        models.push(a.hmm.clone());
        let [shortest, _, longest] = recognizer
            .info
            .sample_frames
            .get(&a.name)
            .copied()
            .unwrap_or([10, 0, 600]);
        min.push(shortest as u64);
        max.push(longest as u64);
    }
    let fps = recognizer.preprocess.fps;
    let to_input = |f: u64| (f as f64 * fps_in / fps).round() as u64;
    // The styles are named on the style part's features when the model has one (none where
    // they refuse the skeleton); the part runs at the model's rate, row for row.
    let (namer, style_obs) = match recognizer.style_part.as_deref() {
        Some(part) => (
            part,
            part.feature_rows(clip, maps).ok().map(|r| part.encode(&r)),
        ),
        None => (recognizer, Some(obs.clone())),
    };
    let style_dim = namer.encoder.dim(namer.columns.len()).max(1);
    let windows = motif::segment::exhaustive::thesis_search(&models, &obs, &min, &max);
    Ok(windows
        .iter()
        .map(|w| {
            let action = &recognizer.actions[w.span.action - 1].name;
            let (start, end) = (w.span.start as usize, w.span.end as usize + 1);
            let part = style_obs
                .as_deref()
                .and_then(|o| o.get(start * style_dim..end * style_dim));
            let frames = (w.span.end - w.span.start + 1) as f64;
            let styles: Map<String, Value> = namer
                .styles
                .get(action)
                .zip(part)
                .map(|(list, part)| {
                    list.iter()
                        .map(|m| (m.name.clone(), (m.hmm.log_likelihood(part) / frames).into()))
                        .collect()
                })
                .unwrap_or_default();
            let style = styles
                .iter()
                .max_by(|a, b| {
                    a.1.as_f64()
                        .unwrap_or(f64::MIN)
                        .total_cmp(&b.1.as_f64().unwrap_or(f64::MIN))
                })
                .map(|(k, _)| k.clone());
            let (start, end) = (to_input(w.span.start), to_input(w.span.end + 1));
            json!({
                "event": "segment", "action": action, "style": style,
                "start_frame": start, "end_frame": end,
                "start_time": start as f64 / fps_in, "end_time": end as f64 / fps_in,
                "log_ratio": w.log_ratio, "style_scores": styles,
            })
        })
        .collect())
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
    if args.method == Method::Exhaustive {
        for line in exhaustive(&recognizer, &clip, &maps, fps_in).map_err(|e| bad(&e))? {
            print_line(&line, args.json);
        }
        return Ok(());
    }
    if let Some(metric) = args.method.metric() {
        let to_input = |f: u64| (f as f64 * fps_in / fps).round() as u64;
        let found = motif::segment::nearest::segment(&recognizer, metric, &clip, &maps)
            .map_err(|e| bad(&e))?;
        for (s, distance) in found {
            let action = &recognizer.actions[s.action - 1].name;
            let style = s
                .style
                .map(|i| recognizer.style_classes()[action][i].name.clone());
            let (start, end) = (to_input(s.start_frame), to_input(s.end_frame));
            let line = json!({
                "event": "segment", "action": action, "style": style,
                "start_frame": start, "end_frame": end,
                "start_time": start as f64 / fps_in, "end_time": end as f64 / fps_in,
                "confidence": s.confidence, "distance": distance,
            });
            print_line(&line, args.json);
        }
        return Ok(());
    }
    let config = SegmenterConfig {
        likelihood_every: args.likelihoods,
        ..args.segmenter.config()?
    };
    let lines = motif::pipeline::naming::clip_events(&recognizer, &clip, &maps, config)
        .map_err(|e| bad(&e))?;
    for line in lines {
        print_line(&line, args.json);
    }
    Ok(())
}

fn print_line(line: &Value, json: bool) {
    if json {
        println!("{line}");
    } else if line["event"] == "segment" {
        println!(
            "{:>7.2}–{:<7.2}s  frames {}–{}  {}, style {}",
            line["start_time"].as_f64().unwrap_or(0.0),
            line["end_time"].as_f64().unwrap_or(0.0),
            line["start_frame"],
            line["end_frame"],
            line["action"].as_str().unwrap_or(""),
            line["style"].as_str().unwrap_or("-"),
        );
    }
}
