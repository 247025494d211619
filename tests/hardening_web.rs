//! The WebSocket and HTTP listener against careless or hostile clients, on the running engine
//! over loopback (issue 24): huge requests, error replies that echoed them whole, and a crowd
//! of upgrades at once past `websocket.max_subscribers`. Each failed on the engine before its
//! fix; `docs/RELIABILITY.md` lists them.

mod common;

use std::time::Duration;

use common::engine::start;
use serde_json::Value;
use tungstenite::Message;

type Socket = tungstenite::WebSocket<tungstenite::stream::MaybeTlsStream<std::net::TcpStream>>;

fn connect(port: u16) -> tungstenite::Result<Socket> {
    tungstenite::connect(format!("ws://127.0.0.1:{port}/events")).map(|(ws, _)| ws)
}

/// The next text message (skipping pings); `None` once the server has closed.
fn next_text(ws: &mut Socket) -> Option<String> {
    loop {
        match ws.read() {
            Ok(Message::Text(t)) => return Some(t.to_string()),
            Ok(Message::Close(_)) | Err(_) => return None,
            Ok(_) => {}
        }
    }
}

/// The engine's peak resident memory (kB), from `/proc`.
fn peak_kb(pid: u32) -> u64 {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches(" kB").parse().ok())
        .unwrap()
}

/// Eight subscribers at once each send an 8 MiB request. Before, such requests were taken and
/// echoed whole in the `error` reply (20 of 10–16 MiB: 1.04 GB resident); now a request over
/// `websocket.max_request` (64 KiB) closes its connection at once, the engine's memory stays
/// where it was, and a new subscriber is served as before. A refused request under the cap is
/// quoted in its `error` reply by a short prefix only.
#[test]
fn huge_requests_close_their_connection_and_replies_quote_a_prefix() {
    let engine = start("[websocket]\nbind = \"127.0.0.1:0\"\n");
    let port = engine.websocket.unwrap();
    let before = peak_kb(engine.child.id());
    let big = "x".repeat(8 << 20);
    let closed: Vec<bool> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..8)
            .map(|_| {
                s.spawn(|| {
                    let mut ws = connect(port).unwrap();
                    assert!(next_text(&mut ws).unwrap().contains("hello"));
                    // The send may already fail: the server closes as soon as it reads the
                    // frame's length.
                    let _ = ws.send(Message::Text(big.clone().into()));
                    next_text(&mut ws).is_none()
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert!(
        closed.iter().all(|&c| c),
        "every huge request closed its connection"
    );
    let grown = peak_kb(engine.child.id()).saturating_sub(before);
    assert!(grown < 32 * 1024, "peak memory grew by {grown} kB");
    let mut ws = connect(port).unwrap();
    assert!(next_text(&mut ws).unwrap().contains("hello"));
    let junk = format!("{{\"style\": \"{}\"}}", "y".repeat(10_000));
    ws.send(Message::Text(junk.into())).unwrap();
    let reply: Value = serde_json::from_str(&next_text(&mut ws).unwrap()).unwrap();
    assert_eq!(reply["event"], "error", "{reply}");
    let quoted = reply["request"].as_str().unwrap();
    assert!(
        quoted.len() <= 200 + '…'.len_utf8() && quoted.ends_with('…'),
        "{} bytes quoted",
        quoted.len()
    );
    drop(ws);
    engine.stop();
}

/// 60 upgrades at once with `max_subscribers = 4`: before, the limit was checked against the
/// subscribers already registered, so a crowd arriving together passed it (3,000 at once with
/// 128 allowed: 1,633 accepted); now a place is taken before the upgrade completes, so at
/// most 4 are served and the rest get HTTP 503. Once they leave, their places are free again.
#[test]
fn a_crowd_of_upgrades_at_once_cannot_pass_max_subscribers() {
    let engine = start("[websocket]\nbind = \"127.0.0.1:0\"\nmax_subscribers = 4\n");
    let port = engine.websocket.unwrap();
    let barrier = std::sync::Barrier::new(60);
    let sockets: Vec<Option<Socket>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..60)
            .map(|_| {
                s.spawn(|| {
                    barrier.wait();
                    match connect(port) {
                        Ok(ws) => Some(ws),
                        Err(tungstenite::Error::Http(r)) if r.status() == 503 => None,
                        Err(e) => panic!("neither served nor refused with 503: {e}"),
                    }
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let served = sockets.iter().filter(|s| s.is_some()).count();
    assert!((1..=4).contains(&served), "{served} served");
    drop(sockets);
    common::engine::wait_until("the places freed", Duration::from_secs(30), || {
        let all: Vec<_> = (0..4).filter_map(|_| connect(port).ok()).collect();
        all.len() == 4
    });
    engine.stop();
}

/// At shutdown a subscriber gets the last events and then a close frame (1001, going away).
/// Before, the socket closed without one, which clients report as an abnormal closure (1006).
#[test]
fn subscribers_get_a_close_frame_at_shutdown() {
    let engine = start("[websocket]\nbind = \"127.0.0.1:0\"\n");
    let port = engine.websocket.unwrap();
    let mut ws = connect(port).unwrap();
    assert!(next_text(&mut ws).unwrap().contains("hello"));
    let walk = common::repo().join(common::engine::WALK);
    common::engine::replay(engine.port, &walk, &["--speed", "8", "--performer", "p"]);
    engine.stop();
    let mut events = Vec::new();
    let close = loop {
        match ws.read() {
            Ok(Message::Text(t)) => events.push(serde_json::from_str::<Value>(&t).unwrap()),
            Ok(Message::Close(frame)) => break frame,
            Ok(_) => {}
            Err(e) => panic!("no close frame: {e} (after {} events)", events.len()),
        }
    };
    let close = close.expect("a close frame with a code");
    assert_eq!(u16::from(close.code), 1001, "{close:?}");
    assert!(
        events.iter().any(|e| e["event"] == "counters"),
        "{events:?}"
    );
}
