//! The HTTP listener against connections that are held open (issue 24, case 8: slowloris), on
//! the running engine over loopback. Before, 1,000 connections sending one header byte a
//! second stayed open for good and, with the default file limit, left `/health`, `/metrics`
//! and the WebSocket unreachable. Now a request head must arrive within
//! `websocket.header_timeout_s`, at most `websocket.max_connections` are open (one more is
//! answered 503), and an accept that finds no file descriptor backs off and is logged at most
//! once a second. `docs/RELIABILITY.md` lists the cases.

mod common;

use std::io::{ErrorKind, Read, Write};
use std::net::TcpStream;
use std::time::{Duration, Instant};

use common::engine::{http_get, start, start_limited};

/// A request head that never ends: after it, one more header byte at a time.
const HEAD: &[u8] = b"GET /health HTTP/1.1\r\nHost: x\r\nX-Slow: ";

/// Connections sending their request head a byte at a time (slowloris).
struct Slow {
    open: Vec<TcpStream>,
    sent: usize,
    /// When each connection the server closed was found closed, from the connect.
    closed: Vec<Duration>,
    began: Instant,
}

impl Slow {
    fn connect(port: u16, n: usize) -> Slow {
        let open = (0..n)
            .map(|_| {
                let s = TcpStream::connect(("127.0.0.1", port)).unwrap();
                s.set_nonblocking(true).unwrap();
                s
            })
            .collect();
        Slow {
            open,
            sent: 0,
            closed: Vec::new(),
            began: Instant::now(),
        }
    }

    /// Sends every open connection its next byte; counts and drops those the server closed.
    fn trickle(&mut self) {
        let byte = [HEAD.get(self.sent).copied().unwrap_or(b'a')];
        self.sent += 1;
        let mut still = Vec::new();
        for mut s in self.open.drain(..) {
            let mut buf = [0u8; 512];
            let open = s.write(&byte).is_ok()
                && match s.read(&mut buf) {
                    // A 503 (the close follows) or the close itself.
                    Ok(_) => false,
                    Err(e) => e.kind() == ErrorKind::WouldBlock,
                };
            if open {
                still.push(s);
            } else {
                self.closed.push(self.began.elapsed());
            }
        }
        self.open = still;
    }
}

/// How long until `/health` answers 200, asking again after a 503 or a failed connection;
/// `None` if not within `deadline`.
fn health_within(port: u16, deadline: Duration) -> Option<Duration> {
    let start = Instant::now();
    while start.elapsed() < deadline {
        let left = deadline
            .saturating_sub(start.elapsed())
            .max(Duration::from_millis(1));
        if let Ok(mut s) = TcpStream::connect(("127.0.0.1", port)) {
            s.set_read_timeout(Some(left)).unwrap();
            let mut text = String::new();
            if s.write_all(b"GET /health HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n")
                .is_ok()
                && s.read_to_string(&mut text).is_ok()
                && text.starts_with("HTTP/1.1 200")
            {
                return Some(start.elapsed());
            }
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    None
}

/// The value of counter `name` in `/metrics`.
fn counter(port: u16, name: &str) -> u64 {
    let page = http_get(port, "/metrics");
    page.lines()
        .find_map(|l| l.strip_prefix(name)?.strip_prefix(' ')?.parse().ok())
        .unwrap_or_else(|| panic!("no {name} in {page}"))
}

/// 40 connections trickling a header byte every 250 ms against `max_connections = 16` and a
/// one-second header timeout: the 24 past the cap are answered 503 and closed at once, the 16 others are
/// closed within the timeout, `/health` answers while the trickle goes on, and a kept-alive
/// connection that sends nothing after its request is closed as well.
#[test]
fn slow_and_idle_connections_are_closed_and_the_cap_answers_503() {
    let engine = start(
        "[websocket]\nbind = \"127.0.0.1:0\"\nheader_timeout_s = 1.0\nmax_connections = 16\n",
    );
    let port = engine.websocket.unwrap();
    let mut slow = Slow::connect(port, 40);
    let began = slow.began;
    let health = std::thread::scope(|s| {
        let probe = s.spawn(|| health_within(port, Duration::from_secs(20)));
        while began.elapsed() < Duration::from_secs(4) || !probe.is_finished() {
            slow.trickle();
            std::thread::sleep(Duration::from_millis(250));
        }
        probe.join().unwrap()
    });
    let health = health.expect("/health did not answer during the trickle");
    assert!(health < Duration::from_secs(10), "/health took {health:?}");
    assert!(
        slow.open.is_empty(),
        "{} slow connections still open",
        slow.open.len()
    );
    // Those past the cap went before the header timeout could have closed them (the server
    // counts them; the client may see the 503 or only the close).
    let early = slow
        .closed
        .iter()
        .filter(|&&t| t < Duration::from_millis(750))
        .count();
    assert!(early >= 24, "{early} closed in the first 750 ms");
    assert!(
        slow.closed.iter().all(|&t| t < Duration::from_secs(4)),
        "{:?}",
        slow.closed
    );

    let mut idle = TcpStream::connect(("127.0.0.1", port)).unwrap();
    idle.write_all(b"GET /health HTTP/1.1\r\nHost: x\r\n\r\n")
        .unwrap();
    idle.set_read_timeout(Some(Duration::from_secs(20)))
        .unwrap();
    let mut reply = Vec::new();
    let mut buf = [0u8; 4096];
    while !reply.ends_with(b"}") {
        let n = idle.read(&mut buf).unwrap();
        assert!(n > 0, "closed before the reply");
        reply.extend_from_slice(&buf[..n]);
    }
    let kept = Instant::now();
    let closed = matches!(idle.read(&mut buf), Ok(0) | Err(_));
    assert!(closed, "the idle connection sent more");
    let idle_for = kept.elapsed();
    assert!(
        idle_for < Duration::from_secs(5),
        "an idle kept-alive connection stayed {idle_for:?}"
    );

    assert!(counter(port, "motif_http_refused_total") >= 24);
    assert!(counter(port, "motif_http_header_timeouts_total") >= 17);
    engine.stop();
}

/// The engine may hold 64 file descriptors; 80 connections trickling a header byte a second
/// take every one it has left. With the default limits `/health` answers once the header
/// timeout (10 s) has closed them, while the trickle goes on; the failed accepts are counted
/// and logged at most once a second.
#[test]
fn out_of_descriptors_the_listener_backs_off_and_recovers() {
    let engine = start_limited("[websocket]\nbind = \"127.0.0.1:0\"\n", 64);
    let port = engine.websocket.unwrap();
    let mut slow = Slow::connect(port, 80);
    let began = slow.began;
    let health = std::thread::scope(|s| {
        let probe = s.spawn(|| {
            std::thread::sleep(Duration::from_secs(1));
            health_within(port, Duration::from_secs(40))
        });
        for tick in 0.. {
            if probe.is_finished() {
                break;
            }
            if tick % 10 == 0 {
                slow.trickle();
            }
            std::thread::sleep(Duration::from_millis(100));
        }
        probe.join().unwrap()
    });
    let attack = began.elapsed();
    assert!(
        health.is_some(),
        "/health did not answer within 40 s of the attack"
    );
    drop(slow);
    std::thread::sleep(Duration::from_millis(500));
    assert!(counter(port, "motif_http_accept_errors_total") > 0);
    let (_, log) = engine.stop_logged();
    let reports = log.lines().filter(|l| l.contains("accept failed")).count();
    assert!(reports >= 1, "no accept failure logged: {log}");
    assert!(
        reports as f64 <= attack.as_secs_f64() + 2.0,
        "{reports} reports in {attack:?}: {log}"
    );
    assert!(log.contains("os error 24"), "{log}");
}
