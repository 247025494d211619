//! `motif demo`: the shipped session replayed through the default model, events as they
//! happen; with `--monitor`, the monitor page served while it plays.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::Args;

use super::Reported;
use super::engine::{
    DEFAULT_CONFIG, DEMO_SESSION, engine, frames, load_config, play, shutdown_signal, summary,
};
use motif::codec::osc::FrameRef;
use motif::engine::config::WebSocketConfig;

/// Arguments of `motif demo`.
#[derive(Args)]
pub struct DemoArgs {
    /// Play this many times faster than real time.
    #[arg(long, default_value_t = 1.0)]
    speed: f64,
    /// Send at this rate (the session is resampled, as a 120 fps capture would arrive).
    #[arg(long, default_value_t = 120.0)]
    fps: f64,
    /// Serve the monitor page (and the WebSocket events) at http://ADDR/ while the session
    /// plays, and after it until interrupted [ADDR: the config's websocket.bind, else
    /// 127.0.0.1:9101].
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = "")]
    monitor: Option<String>,
    /// Play the session again and again (frame numbers and times go on) until interrupted.
    #[arg(long = "loop")]
    repeat: bool,
    /// The engine config.
    #[arg(long, value_name = "FILE", default_value = DEFAULT_CONFIG)]
    config: PathBuf,
    /// Write the monitor's port here once listening (useful with `--monitor 127.0.0.1:0`).
    #[arg(long, value_name = "FILE", requires = "monitor")]
    port_file: Option<PathBuf>,
    /// Replay this BVH file instead of the shipped session (on the config's skeleton).
    #[arg(long, value_name = "FILE", default_value = DEMO_SESSION)]
    session: PathBuf,
}

/// `motif demo`.
pub fn run(args: &DemoArgs) -> anyhow::Result<()> {
    check_args(args)?;
    let mut config = load_config(&args.config)?;
    if let Some(bind) = &args.monitor {
        let mut web = config
            .websocket
            .take()
            .unwrap_or_else(|| WebSocketConfig::at("127.0.0.1:9101"));
        if !bind.is_empty() {
            web.bind = bind.clone();
        }
        config.websocket = Some(web);
    }
    let mut engine = engine(&config)?;
    let stop = Arc::new(AtomicBool::new(false));
    let server = match (&args.monitor, &config.websocket, engine.hub()) {
        (Some(_), Some(web), Some(hub)) => Some(serve_monitor(args, web, hub, stop.clone())?),
        _ => None,
    };
    let about = if args.session == Path::new(DEMO_SESSION) {
        " (walk, run, dash, walk; 18.8 s)"
    } else {
        ""
    };
    eprintln!(
        "motif: replaying {}{about} at {} fps through {}",
        args.session.display(),
        args.fps,
        config.defaults.model.display()
    );
    let (motion, fps) = frames(&args.session, Some(args.fps))?;
    let played = play(
        &motion,
        fps,
        args.speed,
        args.repeat,
        &mut |number, frame, t| {
            if stop.load(Ordering::Relaxed) {
                return Err(Interrupted.into());
            }
            engine.push(FrameRef::decoded("demo", number, frame, Some(t), false));
            Ok(())
        },
    );
    if let Err(e) = played
        && !e.is::<Interrupted>()
    {
        return Err(e);
    }
    let report = engine.finish()?;
    summary(&report);
    if let Some(server) = server {
        if !stop.load(Ordering::Relaxed) {
            eprintln!("motif: the session has ended; the monitor stays up until Ctrl-C");
        }
        server
            .join()
            .map_err(|_| anyhow::anyhow!("the monitor's server panicked"))??;
    }
    Ok(())
}

/// The demo's files are there and its speed is a speed.
fn check_args(args: &DemoArgs) -> anyhow::Result<()> {
    for path in [args.config.as_path(), args.session.as_path()] {
        if !path.is_file() {
            let shipped = path == Path::new(DEFAULT_CONFIG) || path == Path::new(DEMO_SESSION);
            return Err(Reported(if shipped {
                format!(
                    "{} is not here: run motif demo from the repository's root",
                    path.display()
                )
            } else {
                format!("{}: no such file", path.display())
            })
            .into());
        }
    }
    motif::sources::replay::Pace::check_speed(args.speed).map_err(|e| Reported(e.to_string()))?;
    Ok(())
}

/// Serves the monitor on its own thread until Ctrl-C or SIGTERM (which also sets `stop`).
fn serve_monitor(
    args: &DemoArgs,
    web: &WebSocketConfig,
    hub: Arc<motif::sinks::ws::Hub>,
    stop: Arc<AtomicBool>,
) -> anyhow::Result<std::thread::JoinHandle<anyhow::Result<()>>> {
    let listener = motif::sinks::ws::listen(&web.bind, web.send_buffer)
        .map_err(|e| Reported(format!("--monitor {}: {e}", web.bind)))?;
    let address = listener.local_addr()?;
    let limits = motif::sinks::serve::HttpLimits::of(web);
    eprintln!("motif: the monitor is at http://{address}/");
    if let Some(path) = &args.port_file {
        std::fs::write(path, format!("{}\n", address.port()))?;
    }
    Ok(std::thread::spawn(move || -> anyhow::Result<()> {
        let runtime = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()?;
        runtime.block_on(async move {
            let listener = tokio::net::TcpListener::from_std(listener)?;
            let metrics = hub.metrics.clone();
            let app = motif::sinks::http::router(hub);
            let shutdown = async move {
                shutdown_signal().await;
                stop.store(true, Ordering::Relaxed);
            };
            motif::sinks::serve::serve(listener, app, limits, metrics, shutdown).await;
            Ok(())
        })
    }))
}

/// Ctrl-C or SIGTERM during the replay.
#[derive(Debug, thiserror::Error)]
#[error("interrupted")]
struct Interrupted;
