//! The WebSocket and HTTP listener against careless or hostile clients, on the running engine
//! over loopback (issue 24): huge requests, error replies that echoed them whole, and a crowd
//! of upgrades at once past `websocket.max_subscribers`, close frames at shutdown, and
//! re-stylisation weights far out of range. Each failed on the engine before its
//! fix; `docs/RELIABILITY.md` lists them.

mod common;

use std::time::Duration;

use common::engine::start;
use common::target::{Target, lock_step};
use serde_json::Value;
use tungstenite::Message;

type Socket = tungstenite::WebSocket<tungstenite::stream::MaybeTlsStream<std::net::TcpStream>>;

/// A subscriber whose reads give up after 30 s (a test waiting for an event that never
/// comes fails instead of hanging).
fn connect(port: u16) -> tungstenite::Result<Socket> {
    let (ws, _) = tungstenite::connect(format!("ws://127.0.0.1:{port}/events"))?;
    if let tungstenite::stream::MaybeTlsStream::Plain(s) = ws.get_ref() {
        s.set_read_timeout(Some(Duration::from_secs(30)))?;
    }
    Ok(ws)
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

/// The largest change of a rotation channel from input to output over `frames`, in degrees
/// (wrapped). The root's travel is left out: it is scaled by the style and stays continuous.
fn largest_change(rotations: &[usize], out: &[Vec<f64>], frames: &[Vec<f64>]) -> f64 {
    out.iter()
        .zip(frames)
        .flat_map(|(o, f)| rotations.iter().map(|&c| (o[c], f[c])))
        .map(|(a, b)| ((a - b + 180.0).rem_euclid(360.0) - 180.0).abs())
        .fold(0.0, f64::max)
}

/// Re-stylisation weights past [-2, 2] (1e6 and -1e308 over the WebSocket, 3e38 over OSC) are
/// refused with the range, and the stage goes on as it was; the next valid request (weight 0)
/// is in effect from the next frame: after the ramp (0.25 s) the frames pass through. Before,
/// the wild weights were acknowledged, garbled the output, and a weight 1 after them had no
/// effect for seconds while the weight ramped back from a million.
#[test]
fn wild_weights_are_refused_and_the_next_request_takes_effect_at_once() {
    let clip = motif::clip::Clip::read(common::repo().join(common::engine::WALK)).unwrap();
    let frames: Vec<Vec<f64>> = clip.motion.frames().map(|f| f.to_vec()).collect();
    let joints: Vec<usize> = (0..clip.skeleton.len()).collect();
    let rotations = clip.skeleton.rotation_channels_of(&joints);
    let target = Target::bind();
    let engine = start(&format!(
        "[[performers]]\nname = \"p1\"\nfps = 30\n\n[websocket]\nbind = \"127.0.0.1:0\"\n\n\
         [restyle]\ntarget = \"127.0.0.1:{}\"\nfrom = \"masculine\"\nto = \"feminine\"\n\
         weight = 1.0\n",
        target.port()
    ));
    let mut ws = connect(engine.websocket.unwrap()).unwrap();
    let mut next_event = |kind: &str| loop {
        let v: Value = serde_json::from_str(&next_text(&mut ws).unwrap()).unwrap();
        if v["event"] == kind {
            return v;
        }
    };
    next_event("hello");
    let socket = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    let run = |range: std::ops::Range<usize>| -> Vec<Vec<f64>> {
        range
            .map(|t| lock_step(&socket, engine.port, &target, "p1", t as u64, &frames[t]))
            .collect()
    };
    let before = largest_change(&rotations, &run(0..100), &frames[0..100]);
    assert!(before > 5.0, "not restyled at weight 1: {before}°");

    let request = |w: &str| {
        format!(
            r#"{{"command":"style","performer":"p1","from":"masculine","to":"feminine","weight":{w}}}"#
        )
    };
    let mut hub = connect(engine.websocket.unwrap()).unwrap();
    for w in ["1e6", "-1e308"] {
        hub.send(Message::Text(request(w).into())).unwrap();
        let refused = next_event("style_refused");
        let reason = refused["reason"].as_str().unwrap();
        assert!(reason.contains("outside [-2, 2]"), "{refused}");
    }
    let command = motif::codec::osc::StyleCommand {
        performer: "p1".into(),
        from: "masculine".into(),
        to: "feminine".into(),
        weight: 3e38,
    };
    let bytes = motif::codec::osc::encode_style(&command);
    socket.send_to(&bytes, ("127.0.0.1", engine.port)).unwrap();
    assert!(
        next_event("style_refused")["reason"]
            .as_str()
            .unwrap()
            .contains("outside")
    );
    let after = largest_change(&rotations, &run(100..160), &frames[100..160]);
    assert!(
        after < before * 1.5,
        "{after}° after the refusals, {before}° before"
    );

    hub.send(Message::Text(request("0").into())).unwrap();
    assert_eq!(next_event("style")["weight"], 0.0);
    // 0.25 s at 30 fps is 7.5 frames of ramp: from the ninth frame on, the input.
    let out = run(160..180);
    let left = largest_change(&rotations, &out[9..], &frames[169..180]);
    assert!(
        left < 1e-3,
        "still {left}° off the input 9 frames after weight 0"
    );
    engine.stop();
}
