//! `motif inspect`: describe BVH files.

use std::path::PathBuf;

use anyhow::Context;
use clap::Args;

use super::ConfigArgs;
use motif::clip::Clip;
use motif::summary::ClipSummary;

/// Arguments of `motif inspect`.
#[derive(Args)]
pub struct InspectArgs {
    /// BVH files, plain or gzipped.
    #[arg(required = true, value_name = "FILE")]
    files: Vec<PathBuf>,
    /// One JSON object per file (keys: joints, channels, frames, frame_time, fps, duration_s,
    /// label, …).
    #[arg(long)]
    json: bool,
    /// Also list every joint with its channels and canonical part.
    #[arg(long)]
    joints: bool,
    #[command(flatten)]
    config: ConfigArgs,
}

/// Reports every file; returns whether all of them could be read.
pub fn run(args: &InspectArgs) -> anyhow::Result<bool> {
    let maps = args.config.maps()?;
    let schemes = args.config.schemes()?;
    let mut all_ok = true;
    for path in &args.files {
        let clip = match Clip::read(path) {
            Ok(clip) => clip,
            Err(error) => {
                // `file:line:col: message` for malformed BVH; `file: message` otherwise.
                eprintln!("{error}");
                all_ok = false;
                continue;
            }
        };
        let shown = path.display().to_string();
        let summary = ClipSummary::new(&clip, &shown, &maps, &schemes, args.joints);
        if args.json {
            println!(
                "{}",
                serde_json::to_string(&summary).context("serialising the summary")?
            );
        } else {
            print!("{}", summary.to_text());
        }
    }
    Ok(all_ok)
}
