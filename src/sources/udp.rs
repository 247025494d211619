//! The receive loop: datagrams from the OSC socket (and the Vicon socket, when there is one)
//! into a [`Router`] (the engine) until shutdown.
//!
//! A receive error (an ICMP error queued on the socket, a kernel out of buffers, ...) never
//! stops the engine: it is counted ([`Router::source_error`]: the `source` event's
//! `source_errors`, `motif_source_errors_total` on `/metrics`), logged at the 1st, 2nd, 4th,
//! 8th... occurrence, and the socket is read again. A socket whose errors keep coming (more
//! than [`PERSISTENT`] in a row) is read at most once per [`BACKOFF`] until it gives a
//! datagram, so it cannot spin a core; datagrams that arrive meanwhile wait in the socket's
//! receive buffer and are read in order, not lost. One socket's errors never delay the other.

use std::future::Future;
use std::time::Duration;

use tokio::net::UdpSocket;
use tokio::time::Instant;

use super::Router;

/// Errors in a row after which a socket is read at most once per [`BACKOFF`].
pub const PERSISTENT: u32 = 64;

/// The pause between reads of a socket whose errors persist.
pub const BACKOFF: Duration = Duration::from_millis(1);

/// How often the loop calls [`Router::tick`].
pub const TICK: Duration = Duration::from_millis(250);

/// Datagrams read in one go when they are already waiting (a burst of performers' frames),
/// before the loop looks at the other socket and at shutdown again.
pub const BURST: usize = 64;

/// A UDP socket bound to `bind` (non-blocking), with a large receive buffer (4 MiB asked; the
/// system may give less) so bursts are not lost in the kernel while the engine is busy.
pub fn bind(bind: &str) -> std::io::Result<std::net::UdpSocket> {
    let address: std::net::SocketAddr = bind
        .parse()
        .map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidInput, e))?;
    let socket = socket2::Socket::new(
        socket2::Domain::for_address(address),
        socket2::Type::DGRAM,
        Some(socket2::Protocol::UDP),
    )?;
    if let Err(e) = socket.set_recv_buffer_size(4 << 20) {
        tracing::warn!("could not enlarge the receive buffer: {e}");
    }
    socket.bind(&address.into())?;
    socket.set_nonblocking(true)?;
    Ok(socket.into())
}

/// The sockets the engine reads.
pub struct Sockets {
    /// `/motif/frame`, `/motif/markers` and `/motif/style` messages.
    pub osc: UdpSocket,
    /// Vicon Tracker datagrams, when configured.
    pub vicon: Option<UdpSocket>,
}

/// One socket's buffer and error streak.
struct Reader {
    buffer: Vec<u8>,
    /// Errors since the last datagram.
    streak: u32,
    /// When the socket may be read again (after a persistent streak).
    resume: Option<Instant>,
}

impl Reader {
    fn new(size: usize) -> Reader {
        Reader {
            buffer: vec![0; size],
            streak: 0,
            resume: None,
        }
    }

    /// The next datagram's length, or the error; waits forever without a socket.
    async fn next(&mut self, socket: Option<&UdpSocket>) -> std::io::Result<usize> {
        let Some(socket) = socket else {
            return std::future::pending().await;
        };
        if let Some(at) = self.resume {
            tokio::time::sleep_until(at).await;
        }
        socket.recv_from(&mut self.buffer).await.map(|(n, _)| n)
    }

    /// After a datagram: the ones already waiting, up to [`BURST`], without going back to the
    /// runtime between them; stops at the first error (given to `take`, then read again the
    /// usual way).
    fn burst(&mut self, socket: &UdpSocket, mut take: impl FnMut(Result<&[u8], std::io::Error>)) {
        for _ in 0..BURST {
            match socket.try_recv_from(&mut self.buffer) {
                Ok((n, _)) => take(Ok(&self.buffer[..n])),
                Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => return,
                Err(e) => {
                    self.outcome(true);
                    take(Err(e));
                    return;
                }
            }
        }
    }

    /// Notes the outcome of [`Reader::next`].
    fn outcome(&mut self, failed: bool) {
        if failed {
            self.streak = self.streak.saturating_add(1);
            self.resume = (self.streak > PERSISTENT).then(|| Instant::now() + BACKOFF);
        } else {
            self.streak = 0;
            self.resume = None;
        }
    }
}

/// Feeds every datagram of `sockets` to `router` until `shutdown` completes. An OSC datagram
/// longer than the router's [`Router::max_datagram`] is passed on with one byte more than the
/// limit, so the decoder rejects it as oversize. Must run inside a tokio runtime.
pub async fn run(sockets: &Sockets, router: &mut impl Router, shutdown: impl Future<Output = ()>) {
    let mut osc = Reader::new(router.max_datagram() + 1);
    let mut vicon = Reader::new(65_536);
    let mut tick = tokio::time::interval(TICK);
    tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
    tokio::pin!(shutdown);
    loop {
        tokio::select! {
            _ = tick.tick() => router.tick(),
            received = osc.next(Some(&sockets.osc)) => {
                osc.outcome(received.is_err());
                match received {
                    Ok(n) => {
                        router.datagram(&osc.buffer[..n]);
                        osc.burst(&sockets.osc, |r| match r {
                            Ok(bytes) => router.datagram(bytes),
                            Err(e) => router.source_error("osc", &e),
                        });
                    }
                    Err(e) => router.source_error("osc", &e),
                }
            }
            received = vicon.next(sockets.vicon.as_ref()) => {
                vicon.outcome(received.is_err());
                match received {
                    Ok(n) => {
                        router.vicon_datagram(&vicon.buffer[..n]);
                        if let Some(socket) = &sockets.vicon {
                            vicon.burst(socket, |r| match r {
                                Ok(bytes) => router.vicon_datagram(bytes),
                                Err(e) => router.source_error("vicon", &e),
                            });
                        }
                    }
                    Err(e) => router.source_error("vicon", &e),
                }
            }
            _ = &mut shutdown => break,
        }
    }
}
