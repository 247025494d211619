//! `motif run`, `motif replay`, `motif demo` and `motif check-config`: the live engine.

use std::io::Write;
use std::net::{SocketAddr, UdpSocket};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use clap::Args;

use super::Reported;
use motif::clip::Clip;
use motif::codec::osc::{self, FrameRef};
use motif::config::ConfigError;
use motif::engine::config::EngineConfig;
use motif::engine::{Engine, Report};
use motif::frame::Motion;
use motif::sinks::record::Stamp;
use motif::skeleton::Skeleton;

/// The shipped engine config and demo session, relative to the repository root.
pub(super) const DEFAULT_CONFIG: &str = "config/default.toml";
pub(super) const DEMO_SESSION: &str = "replay/sessions/walk-run-dash-walk.bvh.gz";

/// A config error with one problem per line.
fn config_error(e: ConfigError) -> Reported {
    match e {
        ConfigError::Invalid { origin, problems } => Reported(format!(
            "{origin}: {} problem{}:\n  {}",
            problems.len(),
            if problems.len() == 1 { "" } else { "s" },
            problems.join("\n  ")
        )),
        other => Reported(other.to_string()),
    }
}

pub(super) fn load_config(path: &Path) -> anyhow::Result<EngineConfig> {
    Ok(EngineConfig::load(path).map_err(config_error)?)
}

pub(super) fn engine(config: &EngineConfig) -> anyhow::Result<Engine> {
    let out: Box<dyn Write + Send> = if config.output.jsonl == "-" {
        Box::new(std::io::stdout())
    } else {
        let path = &config.output.jsonl;
        let file = std::fs::File::create(path)
            .map_err(|e| Reported(format!("output.jsonl {path}: {e}")))?;
        Box::new(std::io::BufWriter::new(file))
    };
    Ok(Engine::new(config.clone(), out).map_err(|e| Reported(e.to_string()))?)
}

pub(super) fn summary(report: &Report) {
    let rejected: u64 = report.rejected.values().sum();
    eprintln!(
        "motif: {} datagrams, {} frames routed, {} rejected {:?}, {} events, {} receive errors",
        report.datagrams,
        report.frames,
        rejected,
        report.rejected,
        report.events,
        report.source_errors
    );
}

/// Arguments of `motif run`.
#[derive(Args)]
pub struct RunArgs {
    /// The engine config (TOML; see config/default.toml).
    #[arg(long, value_name = "FILE")]
    config: PathBuf,
    /// Write the bound OSC port here once listening (useful with port 0).
    #[arg(long, value_name = "FILE")]
    port_file: Option<PathBuf>,
}

pub(super) async fn shutdown_signal() {
    let ctrl_c = tokio::signal::ctrl_c();
    #[cfg(unix)]
    {
        use tokio::signal::unix::{SignalKind, signal};
        match signal(SignalKind::terminate()) {
            Ok(mut term) => {
                tokio::select! {
                    _ = ctrl_c => {},
                    _ = term.recv() => {},
                }
            }
            Err(_) => {
                let _ = ctrl_c.await;
            }
        }
    }
    #[cfg(not(unix))]
    {
        let _ = ctrl_c.await;
    }
}

/// Arguments of `motif record`.
#[derive(Args)]
pub struct RecordArgs {
    /// The engine config (TOML; see config/default.toml).
    #[arg(long, value_name = "FILE")]
    config: PathBuf,
    /// The folder for `{performer}.bvh` and `{performer}.frames.csv`.
    #[arg(short = 'o', long = "out", value_name = "DIR")]
    out: PathBuf,
    /// Write the bound OSC port here once listening (useful with port 0).
    #[arg(long, value_name = "FILE")]
    port_file: Option<PathBuf>,
}

/// `motif record`: `motif run` with every received frame recorded into `-o DIR`.
pub fn record(args: &RecordArgs) -> anyhow::Result<()> {
    let mut config = load_config(&args.config)?;
    config.record = Some(motif::engine::config::RecordConfig {
        dir: args.out.clone(),
    });
    serve(&config, args.port_file.as_deref())
}

/// `motif run`: listen until Ctrl-C or SIGTERM, then score what was received and stop.
pub fn run(args: &RunArgs) -> anyhow::Result<()> {
    let config = load_config(&args.config)?;
    serve(&config, args.port_file.as_deref())
}

fn serve(config: &EngineConfig, port_file: Option<&Path>) -> anyhow::Result<()> {
    let engine = engine(config)?;
    let sockets = motif::engine::run::Sockets::bind(config).map_err(|e| Reported(e.to_string()))?;
    let at = sockets.addresses()?;
    eprintln!("motif: listening for OSC on {}", at.osc);
    if let Some(v) = at.vicon {
        eprintln!("motif: listening for Vicon Tracker on {v}");
    }
    if let Some(w) = at.web {
        eprintln!("motif: WebSocket events on ws://{w}/events (and /health, /metrics)");
    }
    if let Some(path) = port_file {
        let mut text = format!("{}\n", at.osc.port());
        if let Some(v) = at.vicon {
            text += &format!("vicon {}\n", v.port());
        }
        if let Some(w) = at.web {
            text += &format!("websocket {}\n", w.port());
        }
        std::fs::write(path, text)?;
    }
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()?;
    let report = runtime.block_on(motif::engine::run::run(engine, sockets, shutdown_signal()))?;
    summary(&report);
    Ok(())
}

/// Arguments of `motif replay`.
#[derive(Args)]
pub struct ReplayArgs {
    /// A BVH file, plain or gzipped.
    #[arg(value_name = "FILE")]
    file: PathBuf,
    /// Send at this rate (resampled; rotations by slerp), as a capture system at that rate would
    /// [default: 120; a recording replays at its own].
    #[arg(long, value_name = "F")]
    fps: Option<f64>,
    /// Play this many times faster than real time (frames keep their capture times).
    #[arg(long, default_value_t = 1.0)]
    speed: f64,
    /// Start again at the end, numbering on, until interrupted.
    #[arg(long = "loop")]
    repeat: bool,
    /// The performer name sent with each frame.
    #[arg(long, default_value = "replay")]
    performer: String,
    /// Send OSC to this address instead of running the engine in-process.
    #[arg(long, value_name = "HOST:PORT")]
    to: Option<SocketAddr>,
    /// The engine config for an in-process replay.
    #[arg(long, value_name = "FILE", default_value = DEFAULT_CONFIG)]
    config: PathBuf,
    /// Send the file's hierarchy (`/motif/skeleton`, as BVH text) before the first frame and
    /// again every second, for an engine whose config does not name this skeleton.
    #[arg(long)]
    send_skeleton: bool,
}

/// The frames to play, at `fps` (or the file's rate).
pub(super) fn frames(file: &Path, fps: Option<f64>) -> anyhow::Result<(Motion, f64)> {
    Ok(motif::sources::replay::motion_at(file, fps).map_err(|e| Reported(e.to_string()))?)
}

/// Plays `motion` in real time (see [`motif::sources::replay::run`]); (frames sent, frames sent late).
pub(super) fn play(
    motion: &Motion,
    fps: f64,
    speed: f64,
    repeat: bool,
    send: &mut motif::sources::replay::Send<'_, anyhow::Error>,
) -> anyhow::Result<(u64, u64)> {
    let pace = motif::sources::replay::Pace::new(fps, speed, repeat)
        .map_err(|e| Reported(e.to_string()))?;
    motif::sources::replay::run(motion, pace, send)
}

/// `motif replay`.
pub fn replay(args: &ReplayArgs) -> anyhow::Result<()> {
    motif::sources::replay::Pace::check_speed(args.speed).map_err(|e| Reported(e.to_string()))?;
    let sidecar = motif::sinks::record::sidecar_path(&args.file);
    if sidecar.is_file() {
        return replay_recording(args, &sidecar);
    }
    let (motion, fps) = frames(&args.file, Some(args.fps.unwrap_or(120.0)))?;
    let skeleton = Clip::read(&args.file)?.skeleton;
    let markers = motif::engine::markers::is_marker_skeleton(&skeleton);
    let hierarchy = Hierarchy::of(args, &skeleton, fps);
    match args.to {
        Some(to) => {
            let bind = if to.ip().is_loopback() {
                "127.0.0.1:0"
            } else {
                "0.0.0.0:0"
            };
            let socket = UdpSocket::bind(bind)?;
            let mut count = 0;
            let (sent, late) = play(&motion, fps, args.speed, args.repeat, &mut |n, f, t| {
                if let Some(datagram) = hierarchy.as_ref().and_then(|h| h.due(count)) {
                    socket.send_to(datagram, to)?;
                }
                count += 1;
                let bytes = if markers {
                    osc::encode_markers(&args.performer, n, f, Some(t))
                } else {
                    osc::encode_frame(&args.performer, n, f, Some(t))
                };
                socket.send_to(&bytes, to)?;
                Ok(())
            })?;
            eprintln!(
                "motif: sent {sent} frames at {fps} fps to {to} ({late} more than 2 ms late)"
            );
            Ok(())
        }
        None => {
            let config = load_config(&args.config)?;
            let mut engine = engine(&config)?;
            if let Some(h) = &hierarchy {
                engine.datagram(&h.datagram);
            }
            let replay = (fps, args.speed, args.repeat);
            in_process(engine, &motion, replay, &args.performer, markers)
        }
    }
}

/// `--send-skeleton`'s datagram: the file's hierarchy as `/motif/skeleton` (BVH text), sent
/// before the first frame and then once a second of frames.
struct Hierarchy {
    datagram: Vec<u8>,
    /// Frames in a second.
    every: u64,
}

impl Hierarchy {
    /// The datagram of `skeleton` for `args.performer`, when `--send-skeleton` asks for it.
    fn of(args: &ReplayArgs, skeleton: &Skeleton, fps: f64) -> Option<Hierarchy> {
        args.send_skeleton.then(|| Hierarchy {
            datagram: osc::encode_skeleton(
                &args.performer,
                &motif::clip::hierarchy::bvh_text(skeleton),
            ),
            every: fps.round().max(1.0) as u64,
        })
    }

    /// The datagram, when frame `i` (counted from 0) is due to be preceded by it.
    fn due(&self, i: u64) -> Option<&[u8]> {
        (i % self.every == 0).then_some(self.datagram.as_slice())
    }
}

/// Replays a recording (`motif record`): the recorded frames with their recorded numbers and
/// capture times (arrival times where the sender gave none), paced by those times.
fn replay_recording(args: &ReplayArgs, sidecar: &Path) -> anyhow::Result<()> {
    if args.fps.is_some() || args.repeat {
        return Err(Reported(format!(
            "{}: a recording (with {}) replays as recorded: --fps and --loop do not apply",
            args.file.display(),
            sidecar.display()
        ))
        .into());
    }
    let clip = Clip::read(&args.file).map_err(|e| Reported(e.to_string()))?;
    let stamps =
        motif::sinks::record::read_sidecar(sidecar).map_err(|e| Reported(e.to_string()))?;
    if stamps.len() != clip.motion.len() {
        return Err(Reported(format!(
            "{}: {} frames but {} rows in {}",
            args.file.display(),
            clip.motion.len(),
            stamps.len(),
            sidecar.display()
        ))
        .into());
    }
    let time = |s: &Stamp| s.capture_time.unwrap_or(s.arrival);
    let as_markers = motif::engine::markers::is_marker_skeleton(&clip.skeleton);
    enum Target {
        Socket(UdpSocket, SocketAddr),
        Engine(Box<Engine>),
    }
    let mut target = match args.to {
        Some(to) => {
            let bind = if to.ip().is_loopback() {
                "127.0.0.1:0"
            } else {
                "0.0.0.0:0"
            };
            Target::Socket(UdpSocket::bind(bind)?, to)
        }
        None => Target::Engine(Box::new(engine(&load_config(&args.config)?)?)),
    };
    let t0 = stamps.first().map_or(0.0, time);
    let start = Instant::now();
    let hierarchy = Hierarchy::of(args, &clip.skeleton, clip.motion.fps());
    for (i, (s, frame)) in stamps.iter().zip(clip.motion.frames()).enumerate() {
        let due = start + Duration::from_secs_f64(((time(s) - t0) / args.speed).max(0.0));
        let now = Instant::now();
        if due > now {
            std::thread::sleep(due - now);
        }
        if let Some(datagram) = hierarchy.as_ref().and_then(|h| h.due(i as u64)) {
            match &mut target {
                Target::Socket(socket, to) => {
                    socket.send_to(datagram, *to)?;
                }
                Target::Engine(engine) => engine.datagram(datagram),
            }
        }
        match &mut target {
            Target::Socket(socket, to) => {
                let encode = if as_markers {
                    osc::encode_markers
                } else {
                    osc::encode_frame
                };
                let bytes = encode(&args.performer, s.number, frame, Some(time(s)));
                socket.send_to(&bytes, *to)?;
            }
            Target::Engine(engine) => engine.push(FrameRef::decoded(
                &args.performer,
                s.number,
                frame,
                Some(time(s)),
                as_markers,
            )),
        }
    }
    match target {
        Target::Engine(engine) => summary(&engine.finish()?),
        Target::Socket(_, to) => eprintln!("motif: sent {} recorded frames to {to}", stamps.len()),
    }
    Ok(())
}

/// Replays into an engine in this process; events go to the config's sink as they happen.
/// Plays `motion` into an engine in this process at `(fps, speed, repeat)`.
fn in_process(
    mut engine: Engine,
    motion: &Motion,
    (fps, speed, repeat): (f64, f64, bool),
    performer: &str,
    markers: bool,
) -> anyhow::Result<()> {
    play(motion, fps, speed, repeat, &mut |number, frame, t| {
        engine.push(FrameRef::decoded(
            performer,
            number,
            frame,
            Some(t),
            markers,
        ));
        Ok(())
    })?;
    let report = engine.finish()?;
    summary(&report);
    Ok(())
}

/// Arguments of `motif check-config`.
#[derive(Args)]
pub struct CheckConfigArgs {
    /// The engine config to check.
    #[arg(value_name = "FILE")]
    config: PathBuf,
}

/// `motif check-config`: load and check the config and every model and skeleton it names.
pub fn check_config(args: &CheckConfigArgs) -> anyhow::Result<()> {
    let config = load_config(&args.config)?;
    // Build everything but the recordings (checking must not create files) and the MQTT
    // connection (nor publish to a broker).
    let dry = EngineConfig {
        record: None,
        mqtt: None,
        ..config.clone()
    };
    let engine = Engine::new(dry, Box::new(std::io::sink()))
        .map_err(|e| Reported(format!("{}: {e}", args.config.display())))?;
    engine.finish()?;
    println!(
        "{}: ok (OSC on {}, {} declared performer{}, model {})",
        args.config.display(),
        config.osc.bind,
        config.performers.len(),
        if config.performers.len() == 1 {
            ""
        } else {
            "s"
        },
        config.defaults.model.display()
    );
    Ok(())
}
