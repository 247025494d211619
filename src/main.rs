//! The `motif` command line.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::{Args, Parser, Subcommand};

use motif::clip::Clip;
use motif::config;
use motif::dataset::labels::{LabelSchemes, LabelsConfig};
use motif::skeleton::canonical::{CanonicalMaps, CanonicalMapsConfig};
use motif::summary::ClipSummary;

/// motif: segment, classify and re-stylise human motion capture.
#[derive(Parser)]
#[command(version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Describe BVH files: joints, channels, frames, rate, duration, root path and label.
    Inspect(InspectArgs),
}

/// Files that extend the built-in skeleton maps and label schemes.
#[derive(Args)]
struct ConfigArgs {
    /// Extra canonical joint maps (TOML like config/skeletons.toml), tried before the built-in.
    #[arg(long, value_name = "FILE")]
    skeletons: Option<PathBuf>,
    /// Extra label schemes / style map (TOML like config/labels.toml), tried before the built-in.
    #[arg(long, value_name = "FILE")]
    labels: Option<PathBuf>,
}

impl ConfigArgs {
    fn load(&self) -> anyhow::Result<(CanonicalMaps, LabelSchemes)> {
        let maps = match &self.skeletons {
            Some(path) => config::read_toml::<CanonicalMapsConfig>(path)?
                .before_builtin()
                .build(&path.display().to_string())?,
            None => CanonicalMaps::builtin(),
        };
        let schemes = match &self.labels {
            Some(path) => config::read_toml::<LabelsConfig>(path)?
                .before_builtin()
                .build(&path.display().to_string())?,
            None => LabelSchemes::builtin(),
        };
        Ok((maps, schemes))
    }
}

#[derive(Args)]
struct InspectArgs {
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

/// Exit status for bad input (a malformed file, a bad config): 2, as for usage errors.
const BAD_INPUT: u8 = 2;

fn inspect(args: &InspectArgs) -> anyhow::Result<bool> {
    let (maps, schemes) = args.config.load()?;
    let mut all_ok = true;
    for path in &args.files {
        let shown = path.display().to_string();
        let clip = match Clip::read(path) {
            Ok(clip) => clip,
            Err(error) => {
                // `file:line:col: message` for malformed BVH; `file: message` otherwise.
                eprintln!("{error}");
                all_ok = false;
                continue;
            }
        };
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

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::from_default_env())
        .with_writer(std::io::stderr)
        .init();
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Inspect(args) => inspect(args),
    };
    match result {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(BAD_INPUT),
        Err(error) => {
            eprintln!("motif: {error:#}");
            ExitCode::from(BAD_INPUT)
        }
    }
}
