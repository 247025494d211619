//! The `motif` command line.

mod cli;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// motif: segment, classify and re-stylise human motion capture.
#[derive(Parser)]
#[command(version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// The ASF skeleton for every .amc file read (by default each AMC's ASF is found beside it:
    /// same name, the folder's only ASF, or the one whose name begins the AMC's before a `_`).
    #[arg(long, global = true, value_name = "FILE")]
    asf: Option<std::path::PathBuf>,
    /// Frames per second of .amc files, which do not say their rate.
    #[arg(long, global = true, value_name = "FPS", default_value_t = 120.0,
          value_parser = positive_fps)]
    amc_fps: f64,
}

fn positive_fps(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(fps) if (1.0..=2000.0).contains(&fps) => Ok(fps),
        _ => Err(format!(
            "{text:?} is not a rate from 1 to 2000 frames a second"
        )),
    }
}

#[derive(Subcommand)]
enum Command {
    /// Describe BVH files: joints, channels, frames, rate, duration, root path and label.
    Inspect(cli::inspect::InspectArgs),
    /// Write the features the models see, one row per frame (CSV or JSON lines).
    Features(cli::features::FeaturesArgs),
    /// Train action and style HMMs from labelled clips (config/train/*.toml).
    Train(cli::models::TrainArgs),
    /// Classify clips: action, style, per-class scores, confidence.
    Classify(cli::models::ClassifyArgs),
    /// Find and classify the actions in a recorded stream (the online stage, run over a file).
    Segment(cli::segment::SegmentArgs),
    /// Turn a take of one style into another (the additive style model or interpolation).
    Restyle(cli::restyle::RestyleArgs),
    /// Evaluate a model on labelled data.
    #[command(subcommand)]
    Eval(cli::eval::EvalCommand),
    /// Plot the online stage's likelihoods and segments over one file (SVG).
    Plot(cli::plot::PlotArgs),
    /// Inspect or export a model file.
    #[command(subcommand)]
    Model(cli::models::ModelCommand),
    /// Run the live engine: OSC in, events out as JSON lines (config/default.toml).
    Run(cli::engine::RunArgs),
    /// Run the live engine and record every frame received, per performer, to BVH.
    Record(cli::engine::RecordArgs),
    /// Send a BVH file as OSC frames in real time, or replay it into an in-process engine.
    Replay(cli::engine::ReplayArgs),
    /// Replay the shipped session through the default model, printing events as they happen
    /// (with --monitor, watch it in the browser).
    Demo(cli::demo::DemoArgs),
    /// Check an engine config and every model and skeleton it names, without running.
    CheckConfig(cli::engine::CheckConfigArgs),
}

impl Command {
    /// Whether the command writes to standard output and files only (no sockets): then a
    /// closed pipe (`motif eval ... | head`) ends it quietly, as it ends `cat`.
    fn writes_only_files(&self) -> bool {
        !matches!(
            self,
            Command::Run(_) | Command::Record(_) | Command::Replay(_) | Command::Demo(_)
        )
    }
}

/// Restores the default action of SIGPIPE, which Rust's runtime ignores: writing to a closed
/// pipe then ends the process, where `println!` would panic on the error. Not for the engine's
/// commands: a subscriber that goes away must not end the engine.
fn quiet_on_closed_pipe() {
    #[cfg(unix)]
    // SAFETY: called once at start-up, before any thread is spawned; SIG_DFL is a valid
    // disposition for SIGPIPE.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

/// Exit status for bad input (a malformed file, a bad config or option): 2, as for usage errors.
const BAD_INPUT: u8 = 2;

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        // Without RUST_LOG: warnings, and motif's own notes (performers starting, periodic
        // counters of the live engine).
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("warn,motif=info")),
        )
        .with_writer(std::io::stderr)
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .init();
    let cli = Cli::parse();
    if cli.command.writes_only_files() {
        quiet_on_closed_pipe();
    }
    motif::clip::acclaim::use_acclaim(motif::clip::acclaim::AcclaimOptions {
        asf: cli.asf.clone(),
        frame_time: Some(1.0 / cli.amc_fps),
    });
    let result = match &cli.command {
        Command::Inspect(args) => cli::inspect::run(args),
        Command::Features(args) => cli::features::run(args).map(|()| true),
        Command::Train(args) => cli::models::train(args).map(|()| true),
        Command::Classify(args) => cli::models::classify(args),
        Command::Segment(args) => cli::segment::run(args).map(|()| true),
        Command::Restyle(args) => cli::restyle::run(args).map(|()| true),
        Command::Eval(command) => cli::eval::eval(command).map(|()| true),
        Command::Plot(args) => cli::plot::run(args).map(|()| true),
        Command::Model(command) => cli::models::model(command).map(|()| true),
        Command::Run(args) => cli::engine::run(args).map(|()| true),
        Command::Record(args) => cli::engine::record(args).map(|()| true),
        Command::Replay(args) => cli::engine::replay(args).map(|()| true),
        Command::Demo(args) => cli::demo::run(args).map(|()| true),
        Command::CheckConfig(args) => cli::engine::check_config(args).map(|()| true),
    };
    match result {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(BAD_INPUT),
        Err(error) => {
            match error.downcast_ref::<cli::Reported>() {
                Some(reported) => eprintln!("{reported}"),
                None => eprintln!("motif: {error:#}"),
            }
            ExitCode::from(BAD_INPUT)
        }
    }
}
