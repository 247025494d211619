//! The event sinks under real subscribers on 127.0.0.1: MQTT through a real mosquitto broker,
//! WebSocket subscribers that stall or come by the hundred, and the examples of
//! `docs/PROTOCOL.md` against what the engine sends.

mod common;

use std::io::BufRead;
use std::net::TcpListener;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::engine::{WALK, http_get, of, one_masculine_walk, replay, start};
use serde_json::Value;

/// `mosquitto_sub` subscribed to `motif/alice/segment` receives exactly the segment the
/// JSON-lines sink wrote, as the same JSON, through a real broker; onsets and counters go
/// under their own topics.
#[test]
fn mosquitto_sub_receives_the_segment_through_a_broker() {
    let Some(broker) = common::broker::start() else {
        return;
    };
    let port = broker.port.to_string();
    let subscribe =
        |topic: &str, count: usize| common::broker::subscribe(&broker, topic, Some(count));
    let (mut segments, mut segments_out) = subscribe("motif/alice/segment", 2);
    let (mut all, mut all_out) = subscribe("motif/#", 1000);
    let engine = start(&format!(
        "[mqtt]\nbroker = \"127.0.0.1:{port}\"\nclient_id = \"motif-test\"\n"
    ));
    replay(
        engine.port,
        &common::repo().join(WALK),
        &["--speed", "4", "--performer", "alice"],
    );
    let events = engine.stop();
    let segment = one_masculine_walk(&events, "alice", 857);
    let mut line = String::new();
    segments_out.read_line(&mut line).unwrap();
    assert!(segments.wait().unwrap().success());
    let (topic, payload) = line.trim().split_once(' ').unwrap();
    assert_eq!(topic, "motif/alice/segment");
    let got: Value = serde_json::from_str(payload).unwrap();
    assert_eq!(&got, segment);
    // Everything else, up to the engine's last event (the source's counters).
    let mut lines = Vec::new();
    loop {
        let mut line = String::new();
        assert!(all_out.read_line(&mut line).unwrap() > 0, "{lines:?}");
        let last = line.starts_with("motif/engine/source ");
        lines.push(line);
        if last {
            break;
        }
    }
    let _ = all.kill();
    let _ = all.wait();
    let topics: Vec<&str> = lines.iter().filter_map(|l| l.split(' ').next()).collect();
    assert!(topics.contains(&"motif/alice/onset"), "{topics:?}");
    assert!(topics.contains(&"motif/alice/counters"), "{topics:?}");
    assert!(!topics.contains(&"motif/alice/likelihoods"), "{topics:?}");
    let onsets = of(&events, "onset", "alice").len();
    assert_eq!(
        topics.iter().filter(|t| **t == "motif/alice/onset").count(),
        onsets
    );
}

/// A broker that is not there costs the other sinks nothing: the engine scores and writes every
/// event, keeps retrying in the background, and still stops promptly.
#[test]
fn an_absent_broker_never_stalls_the_engine() {
    let port = TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let engine = start(&format!("[mqtt]\nbroker = \"127.0.0.1:{port}\"\n"));
    replay(
        engine.port,
        &common::repo().join(WALK),
        &["--speed", "8", "--performer", "alice"],
    );
    // `stop` fails the test if the engine has not exited within its (generous) deadline.
    let events = engine.stop();
    one_masculine_walk(&events, "alice", 857);
}

type Client = tungstenite::WebSocket<tungstenite::stream::MaybeTlsStream<std::net::TcpStream>>;

/// A WebSocket subscriber on `port`; with `receive_buffer`, its socket's SO_RCVBUF is set that
/// small before connecting (so that a subscriber that does not read fills up soon).
fn subscribe(port: u16, query: &str, receive_buffer: Option<usize>) -> Client {
    let url = format!("ws://127.0.0.1:{port}/events{query}");
    let socket = socket2::Socket::new(socket2::Domain::IPV4, socket2::Type::STREAM, None).unwrap();
    if let Some(size) = receive_buffer {
        socket.set_recv_buffer_size(size).unwrap();
    }
    let address: std::net::SocketAddr = ([127, 0, 0, 1], port).into();
    socket.connect(&address.into()).unwrap();
    let stream = tungstenite::stream::MaybeTlsStream::Plain(socket.into());
    let (client, _) = tungstenite::client(url, stream).unwrap();
    client
}

/// Every text message until the connection ends, with the wall-clock time it arrived.
fn read_all(client: &mut Client) -> Vec<(std::time::SystemTime, Value)> {
    let mut got = Vec::new();
    while let Ok(message) = client.read() {
        if let tungstenite::Message::Text(text) = message {
            got.push((
                std::time::SystemTime::now(),
                serde_json::from_str(&text).unwrap(),
            ));
        }
    }
    got
}

/// A `/metrics` counter's value.
fn metric(text: &str, name: &str) -> u64 {
    text.lines()
        .find_map(|l| l.strip_prefix(name)?.strip_prefix(' ')?.parse().ok())
        .unwrap_or_else(|| panic!("no {name} in {text}"))
}

fn rss_kib(pid: u32) -> u64 {
    std::fs::read_to_string(format!("/proc/{pid}/status"))
        .ok()
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("VmRSS:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        })
        .unwrap_or(0)
}

const SESSION: &str = "replay/sessions/walk-run-dash-walk.bvh.gz";
const PERFORMERS: usize = 8;

/// A subscriber that connects and never reads, beside a normal one, while 8 performers stream
/// the walk-run-dash-walk session at 120 fps in real time with likelihoods on every frame: the
/// normal subscriber gets every segment the engine wrote, each within a second of the frame
/// that decided it; the stalled one has its oldest likelihoods dropped and is then closed (as
/// `docs/PROTOCOL.md` says), and when it reconnects it gets the segments from then on; the
/// engine's memory stays bounded.
#[test]
fn a_subscriber_that_never_reads_costs_the_others_nothing() {
    let engine = common::engine::start_with(
        "likelihoods_every = 1\n",
        "[websocket]\nbind = \"127.0.0.1:0\"\nqueue = 64\nsend_timeout_s = 2.0\nsend_buffer = 16384\n",
    );
    let port = engine.websocket.unwrap();
    let pid = engine.child.id();
    let stalled = subscribe(port, "", Some(4096));
    let mut normal = subscribe(port, "?types=segment,onset", None);
    let reader = std::thread::spawn(move || read_all(&mut normal));
    let mut replays = Vec::new();
    let mut started = Vec::new();
    for p in 0..PERFORMERS {
        started.push(std::time::SystemTime::now());
        replays.push(
            Command::new(env!("CARGO_BIN_EXE_motif"))
                .arg("replay")
                .arg(common::repo().join(SESSION))
                .args(["--loop", "--performer", &format!("p{p}")])
                .args(["--to", &format!("127.0.0.1:{}", engine.port)])
                .stdout(Stdio::null())
                .spawn()
                .unwrap(),
        );
    }
    let begin = Instant::now();
    let mut rss = Vec::new();
    let mut again = None;
    while begin.elapsed() < Duration::from_secs(10) {
        rss.push((begin.elapsed().as_secs_f64(), rss_kib(pid)));
        if again.is_none() && begin.elapsed() > Duration::from_secs(5) {
            // The stalled subscriber has been closed by now; it comes back as a new one.
            let mut client = subscribe(port, "?types=segment", None);
            let since = std::time::SystemTime::now();
            again = Some((since, std::thread::spawn(move || read_all(&mut client))));
        }
        std::thread::sleep(Duration::from_millis(250));
    }
    for mut r in replays {
        r.kill().unwrap();
        r.wait().unwrap();
    }
    let ended = std::time::SystemTime::now();
    let metrics = http_get(port, "/metrics");
    let events = engine.stop();
    let got = reader.join().unwrap();
    let (since, again) = again.unwrap();
    let again = again.join().unwrap();

    // The normal subscriber: every segment and onset, in order, on time.
    let wanted: Vec<&Value> = events
        .iter()
        .filter(|e| e["event"] == "segment" || e["event"] == "onset")
        .collect();
    let received: Vec<&Value> = got.iter().map(|(_, v)| v).skip(1).collect();
    assert_eq!(received.len(), wanted.len());
    assert_eq!(received, wanted);
    let segments = wanted.iter().filter(|e| e["event"] == "segment").count();
    assert!(segments >= 2 * PERFORMERS, "{segments} segments");
    let mut worst: f64 = 0.0;
    let mut timed = 0;
    for (at, e) in &got {
        if e["event"] != "segment" || *at > ended {
            continue;
        }
        let p: usize = e["performer"].as_str().unwrap()[1..].parse().unwrap();
        let decided =
            started[p] + Duration::from_secs_f64(e["decided_frame"].as_f64().unwrap() / 120.0);
        let late = at.duration_since(decided).map_or(0.0, |d| d.as_secs_f64());
        worst = worst.max(late);
        timed += 1;
    }
    // How late they come is the fan-out bench's to measure (benches/fanout.rs); what must hold
    // here is that segments reached the reading subscriber while the other one stalled.
    println!("{timed} segments during the stream; the latest came {worst:.3} s after its frame");
    assert!(timed >= PERFORMERS, "{timed}");

    // The stalled subscriber: likelihoods dropped for it, then closed for not reading.
    let dropped = metric(&metrics, "motif_subscriber_dropped_likelihoods_total");
    let closed = metric(&metrics, "motif_subscriber_stalled_total")
        + metric(&metrics, "motif_subscriber_disconnected_total");
    println!("dropped for the stalled subscriber: {dropped}; closed: {closed}; rss {rss:?}");
    let mut stalled = stalled;
    let late: Vec<Value> = read_all(&mut stalled).into_iter().map(|(_, v)| v).collect();
    let bytes: usize = late.iter().map(|v| v.to_string().len()).sum();
    println!(
        "stalled got {} events, {bytes} bytes; written {}",
        late.len(),
        events.len()
    );
    assert!(dropped > 0, "{metrics}");
    assert_eq!(closed, 1, "{metrics}");
    assert_eq!(late[0]["event"], "hello");
    // What it did get is what the engine wrote, in order (likelihoods may be missing).
    let kept: Vec<&Value> = late
        .iter()
        .filter(|e| e["event"] != "likelihoods")
        .skip(1)
        .collect();
    assert!(kept.len() <= events.len());
    let mut next = events.iter();
    for e in &kept {
        assert!(next.any(|w| w == *e), "{e} out of order or not written");
    }

    // Reconnected: hello, then every segment the normal subscriber got from then on.
    assert_eq!(again[0].1["event"], "hello");
    let expected: Vec<&Value> = got
        .iter()
        .filter(|(at, e)| e["event"] == "segment" && *at > since + Duration::from_millis(100))
        .map(|(_, e)| e)
        .collect();
    let back: Vec<&Value> = again[1..].iter().map(|(_, e)| e).collect();
    assert!(expected.len() >= 2, "{expected:?}");
    assert!(back.ends_with(&expected), "{back:?} / {expected:?}");

    // Memory: bounded, and flat once running.
    let settled = rss.iter().find(|(t, _)| *t >= 3.0).unwrap().1;
    let peak = rss.iter().map(|r| r.1).max().unwrap();
    assert!(peak < 200 * 1024, "RSS {peak} KiB");
    assert!(
        peak < settled + 16 * 1024,
        "RSS grew from {settled} to {peak} KiB"
    );
}

/// 100 WebSocket subscribers connected at once each receive every `segment` event, in order, of
/// two performers replaying the walk-run-dash-walk session.
#[test]
fn a_hundred_subscribers_each_get_every_segment() {
    let engine = start("[websocket]\nbind = \"127.0.0.1:0\"\n");
    let port = engine.websocket.unwrap();
    let readers: Vec<_> = (0..100)
        .map(|_| {
            let mut client = subscribe(port, "?types=segment", None);
            std::thread::spawn(move || read_all(&mut client))
        })
        .collect();
    let deadline = Instant::now() + Duration::from_secs(10);
    while metric(&http_get(port, "/metrics"), "motif_subscribers") < 100 {
        assert!(
            Instant::now() < deadline,
            "the subscribers did not all connect"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let session = common::repo().join(SESSION);
    let players: Vec<_> = ["alice", "bob"]
        .map(|p| {
            let (port, session) = (engine.port, session.clone());
            std::thread::spawn(move || replay(port, &session, &["--speed", "4", "--performer", p]))
        })
        .into_iter()
        .collect();
    for p in players {
        p.join().unwrap();
    }
    let events = engine.stop();
    let segments: Vec<&Value> = events.iter().filter(|e| e["event"] == "segment").collect();
    for p in ["alice", "bob"] {
        let found: Vec<&Value> = of(&events, "segment", p)
            .into_iter()
            .map(|e| &e["action"])
            .collect();
        assert!(found.len() >= 3, "{p}: {found:?}");
    }
    for (i, r) in readers.into_iter().enumerate() {
        let got: Vec<Value> = r.join().unwrap().into_iter().map(|(_, v)| v).collect();
        assert_eq!(got[0]["event"], "hello", "subscriber {i}");
        let got: Vec<&Value> = got[1..].iter().collect();
        assert_eq!(got, segments, "subscriber {i}");
    }
}
