//! The HTTP listener's accept loop (WebSocket `/events`, `/health`, `/metrics`, `/status`, the
//! monitor), hardened against clients that hold connections open.
//!
//! Written here on hyper's HTTP/1 connection builder rather than `axum::serve`, which has no
//! header read timeout (it sets no timer, so hyper's is off), no cap on open connections, and
//! retries a failed `accept` every second without saying so:
//! - a connection must send its request head within `websocket.header_timeout_s` (and, between
//!   two requests on one kept-alive connection, the next one) or it is closed;
//! - at most `websocket.max_connections` HTTP connections are open at once; one more is
//!   answered `503` and closed at once (a WebSocket subscriber leaves this count when its
//!   upgrade completes and is held to `websocket.max_subscribers` instead);
//! - an `accept` that fails for want of file descriptors (or memory) backs off from 10 ms up to
//!   1 s, and the failures are logged at most once a second, with how many there were.

use std::future::Future;
use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

use hyper_util::rt::{TokioIo, TokioTimer};
use hyper_util::service::TowerToHyperService;
use tokio::net::TcpListener;
use tokio::sync::Semaphore;

use super::config::WebSocketConfig;
use super::metrics::Metrics;

/// What the listener allows a client.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HttpLimits {
    /// How long a connection may take to send a request head.
    pub header_timeout: Duration,
    /// Most HTTP connections open at once.
    pub max_connections: usize,
}

impl HttpLimits {
    /// The limits `[websocket]` sets.
    pub fn of(config: &WebSocketConfig) -> HttpLimits {
        HttpLimits {
            header_timeout: Duration::from_secs_f64(config.header_timeout_s),
            max_connections: config.max_connections,
        }
    }
}

/// The answer to a connection past [`HttpLimits::max_connections`].
const BUSY: &[u8] =
    b"HTTP/1.1 503 Service Unavailable\r\ncontent-length: 0\r\nconnection: close\r\n\r\n";

const FIRST_BACKOFF: Duration = Duration::from_millis(10);
const LAST_BACKOFF: Duration = Duration::from_secs(1);

/// Serves `app` on `listener` within `limits` until `shutdown` completes; counts what it
/// refuses in `metrics`.
pub async fn serve(
    listener: TcpListener,
    app: axum::Router,
    limits: HttpLimits,
    metrics: Arc<Metrics>,
    shutdown: impl Future<Output = ()>,
) {
    let open = Arc::new(Semaphore::new(limits.max_connections));
    let mut builder = hyper::server::conn::http1::Builder::new();
    builder
        .timer(TokioTimer::new())
        .header_read_timeout(limits.header_timeout);
    let mut failures = Throttled::default();
    let mut backoff = FIRST_BACKOFF;
    tokio::pin!(shutdown);
    loop {
        let accepted = tokio::select! {
            accepted = listener.accept() => accepted,
            () = &mut shutdown => return,
        };
        let stream = match accepted {
            Ok((stream, _)) => {
                backoff = FIRST_BACKOFF;
                stream
            }
            Err(e) => {
                metrics.accept_errors.fetch_add(1, Ordering::Relaxed);
                failures.warn(&e);
                if starved(&e) {
                    tokio::time::sleep(backoff).await;
                    backoff = (backoff * 2).min(LAST_BACKOFF);
                }
                continue;
            }
        };
        let Ok(permit) = open.clone().try_acquire_owned() else {
            metrics.http_refused.fetch_add(1, Ordering::Relaxed);
            // A fresh socket's send buffer takes these few bytes; if not, closing says enough.
            let _ = stream.try_write(BUSY);
            continue;
        };
        let connection = builder
            .serve_connection(TokioIo::new(stream), TowerToHyperService::new(app.clone()))
            .with_upgrades();
        let metrics = metrics.clone();
        tokio::spawn(async move {
            let _permit = permit;
            if let Err(e) = connection.await
                && e.is_timeout()
            {
                metrics.http_timeouts.fetch_add(1, Ordering::Relaxed);
            }
        });
    }
}

/// Whether `accept` failed for want of descriptors or memory (so retrying at once would spin),
/// rather than for one connection that went away.
fn starved(e: &std::io::Error) -> bool {
    e.raw_os_error().is_some_and(|code| {
        [libc::EMFILE, libc::ENFILE, libc::ENOBUFS, libc::ENOMEM].contains(&code)
    })
}

/// Accept failures, logged at most once a second.
#[derive(Default)]
struct Throttled {
    last: Option<Instant>,
    unreported: u64,
}

impl Throttled {
    fn warn(&mut self, e: &std::io::Error) {
        self.unreported += 1;
        if self
            .last
            .is_some_and(|t| t.elapsed() < Duration::from_secs(1))
        {
            return;
        }
        tracing::warn!(
            "HTTP listener: accept failed {} time(s) since the last report, last: {e}",
            self.unreported
        );
        self.last = Some(Instant::now());
        self.unreported = 0;
    }
}
