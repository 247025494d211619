//! The engine as one library call: bind its sockets ([`Sockets::bind`]), then [`run`] it on
//! them until shutdown, as `motif run` does.

use std::future::Future;
use std::net::SocketAddr;
use std::time::Duration;

use super::config::EngineConfig;
use super::error::EngineError;
use super::{Engine, Report};
use crate::sinks::{http, serve, ws};
use crate::sources::{Router, udp};

/// The engine's sockets, bound (non-blocking) before any runtime starts.
#[derive(Debug)]
pub struct Sockets {
    /// The OSC/UDP source.
    pub osc: std::net::UdpSocket,
    /// The Vicon Tracker source, when configured.
    pub vicon: Option<std::net::UdpSocket>,
    /// The WebSocket and HTTP listener, when configured.
    pub web: Option<std::net::TcpListener>,
}

/// Where the sockets listen (useful with port 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Addresses {
    /// The OSC/UDP source.
    pub osc: SocketAddr,
    /// The Vicon Tracker source.
    pub vicon: Option<SocketAddr>,
    /// The WebSocket and HTTP server.
    pub web: Option<SocketAddr>,
}

impl Sockets {
    /// Binds every socket `config` names.
    pub fn bind(config: &EngineConfig) -> Result<Sockets, EngineError> {
        let failed = |key: &str, bind: &str, e: std::io::Error| EngineError::Bind {
            what: format!("{key} {bind}"),
            message: e.to_string(),
        };
        let osc =
            udp::bind(&config.osc.bind).map_err(|e| failed("osc.bind", &config.osc.bind, e))?;
        let vicon = match &config.vicon {
            Some(v) => Some(udp::bind(&v.bind).map_err(|e| failed("vicon.bind", &v.bind, e))?),
            None => None,
        };
        let web = match &config.websocket {
            Some(w) => Some(
                ws::listen(&w.bind, w.send_buffer)
                    .map_err(|e| failed("websocket.bind", &w.bind, e))?,
            ),
            None => None,
        };
        Ok(Sockets { osc, vicon, web })
    }

    /// Where they listen.
    pub fn addresses(&self) -> std::io::Result<Addresses> {
        Ok(Addresses {
            osc: self.osc.local_addr()?,
            vicon: self.vicon.as_ref().map(|s| s.local_addr()).transpose()?,
            web: self.web.as_ref().map(|s| s.local_addr()).transpose()?,
        })
    }
}

/// Runs `engine` on `sockets` until `shutdown` completes: the HTTP server (WebSocket events,
/// `/health`, `/metrics`, `/status`, the monitor) on the listener, datagrams from the sources
/// into the engine; then the engine is finished (every queued frame scored, open segments and
/// counters written) while the server keeps sending, and subscribers get up to 2 s to take
/// what is still queued for them. Must run inside a tokio runtime.
pub async fn run(
    mut engine: Engine,
    sockets: Sockets,
    shutdown: impl Future<Output = ()>,
) -> std::io::Result<Report> {
    let hub = engine.hub();
    let web = engine.config.websocket.as_ref().map(serve::HttpLimits::of);
    if let (Some(listener), Some(hub), Some(limits)) = (sockets.web, hub.clone(), web) {
        let listener = tokio::net::TcpListener::from_std(listener)?;
        let metrics = hub.metrics.clone();
        let app = http::router(hub);
        tokio::spawn(serve::serve(
            listener,
            app,
            limits,
            metrics,
            std::future::pending(),
        ));
    }
    let sources = udp::Sockets {
        osc: tokio::net::UdpSocket::from_std(sockets.osc)?,
        vicon: sockets
            .vicon
            .map(tokio::net::UdpSocket::from_std)
            .transpose()?,
    };
    udp::run(&sources, &mut engine, shutdown).await;
    // Finish off the runtime's thread so the WebSocket tasks keep sending meanwhile: the
    // events of the last frames (open segments, counters) still reach subscribers.
    let report = tokio::task::spawn_blocking(move || engine.finish())
        .await
        .map_err(std::io::Error::other)??;
    if let Some(hub) = hub {
        let deadline = tokio::time::Instant::now() + Duration::from_secs(2);
        while hub.pending() > 0 && tokio::time::Instant::now() < deadline {
            tokio::time::sleep(Duration::from_millis(10)).await;
        }
        // Then each connection ends with a close frame, not a reset.
        hub.close_all();
        let deadline = tokio::time::Instant::now() + Duration::from_secs(1);
        while !hub.is_empty() && tokio::time::Instant::now() < deadline {
            tokio::time::sleep(Duration::from_millis(10)).await;
        }
    }
    Ok(report)
}

impl Router for Engine {
    fn datagram(&mut self, bytes: &[u8]) {
        Engine::datagram(self, bytes);
    }

    fn vicon_datagram(&mut self, bytes: &[u8]) {
        Engine::vicon_datagram(self, bytes);
    }

    fn source_error(&mut self, socket: &str, error: &std::io::Error) {
        Engine::source_error(self, socket, error);
    }

    fn max_datagram(&self) -> usize {
        self.config.limits.max_datagram
    }

    fn tick(&mut self) {
        self.retire_idle();
    }
}
