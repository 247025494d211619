//! The live engine and third-party software on real sockets on 127.0.0.1: frames sent with
//! python-osc, and the events received by the Python OSC receiver and WebSocket subscriber of
//! `examples/python/` (reference tools installed by `.ci/run`; skipped with a reason without
//! them).

mod common;

use common::engine::{WALK, of, one_masculine_walk, replay, start, start_with};

use std::process::{Child, Command, Stdio};
use std::time::Duration;

use serde_json::Value;

/// python-osc, a third-party sender, sends plain messages (no bundles, no timetags): the
/// performer is declared at 30 fps, so the rate does not depend on how fast they arrive.
#[test]
fn frames_from_python_osc_are_segmented() {
    let Some(python) = common::reference_python() else {
        return;
    };
    let engine = start("[[performers]]\nname = \"py\"\nfps = 30\n");
    let script = r#"
import gzip, sys, time
from bvh import Bvh
from pythonosc.udp_client import SimpleUDPClient
mocap = Bvh(gzip.open(sys.argv[1], "rt").read())
client = SimpleUDPClient("127.0.0.1", int(sys.argv[2]))
for n, frame in enumerate(mocap.frames):
    client.send_message("/motif/frame", ["py", n] + [float(v) for v in frame])
    time.sleep(0.002)
print(len(mocap.frames))
"#;
    let out = Command::new(python)
        .args(["-c", script])
        .arg(common::repo().join(WALK))
        .arg(engine.port.to_string())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let sent: u64 = String::from_utf8_lossy(&out.stdout).trim().parse().unwrap();
    let events = engine.stop();
    let segments = of(&events, "segment", "py");
    assert_eq!(segments.len(), 1, "{events:?}");
    assert_eq!(segments[0]["action"], "walk");
    assert_eq!(
        of(&events, "counters", "py")[0]["received"].as_u64(),
        Some(sent)
    );
}

/// OSC out: the python-osc receiver of `examples/python/`, as a game engine's OSC plugin would,
/// receives the walk's `/motif/segment` with the documented arguments.
#[test]
fn python_osc_receives_the_segment_over_osc_out() {
    let Some(python) = common::reference_python() else {
        return;
    };
    let mut receiver = Command::new(python)
        .arg(common::repo().join("examples/python/osc_receiver.py"))
        .args(["--port", "0", "--until", "/motif/segment"])
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdout = std::io::BufReader::new(receiver.stdout.take().unwrap());
    let mut line = String::new();
    std::io::BufRead::read_line(&mut stdout, &mut line).unwrap();
    let port: u16 = line.trim().parse().unwrap();
    let engine = start_with(&format!("osc = [\"127.0.0.1:{port}\"]\n"), "");
    replay(
        engine.port,
        &common::repo().join(WALK),
        &["--speed", "4", "--performer", "alice"],
    );
    let events = engine.stop();
    one_masculine_walk(&events, "alice", 857);
    let mut text = String::new();
    std::io::Read::read_to_string(&mut stdout, &mut text).unwrap();
    assert!(receiver.wait().unwrap().success());
    let got: Vec<Value> = serde_json::from_str(text.trim()).unwrap();
    let segment = got
        .iter()
        .find(|m| m[0] == "/motif/segment")
        .unwrap_or_else(|| panic!("{got:?}"));
    assert_eq!(segment[1], "alice");
    assert_eq!(
        (segment[2].as_str(), segment[3].as_str()),
        (Some("walk"), Some("masculine"))
    );
    assert!(segment[4].as_f64().unwrap() > 0.5);
    let live = &of(&events, "segment", "alice")[0];
    assert_eq!(segment[5], live["start_frame"]);
    assert_eq!(segment[6], live["end_frame"]);
    for (at, key) in [(7, "familiarity"), (8, "style_familiarity")] {
        let sent = segment[at].as_f64().unwrap();
        let json = live[key].as_f64().unwrap();
        assert!(
            (sent - json).abs() < 1e-6,
            "{key}: {sent} over OSC, {json} in JSON"
        );
    }
    assert!(got.iter().any(|m| m[0] == "/motif/onset"));
}

/// The WebSocket sink: the Python `websockets` subscriber of `examples/python/`, subscribed to one performer's segments gets
/// `hello`, then exactly that performer's walk segment (decided at shutdown, and still sent); a
/// second, unfiltered one gets both performers' events; `/health` and `/metrics` answer on the
/// same port.
#[test]
fn python_websockets_subscribers_get_hello_and_the_segment() {
    let Some(python) = common::reference_python() else {
        return;
    };
    let engine = start("[websocket]\nbind = \"127.0.0.1:0\"\n");
    let port = engine
        .websocket
        .expect("the engine reports its WebSocket port");
    let client = |query: &str, until: &str| {
        let mut child = Command::new(&python)
            .arg(common::repo().join("examples/python/ws_subscriber.py"))
            .arg(format!("ws://127.0.0.1:{port}/events{query}"))
            .args(["--until", until])
            .stdout(Stdio::piped())
            .spawn()
            .unwrap();
        let mut out = std::io::BufReader::new(child.stdout.take().unwrap());
        let mut line = String::new();
        std::io::BufRead::read_line(&mut out, &mut line).unwrap();
        assert_eq!(line.trim(), "connected");
        (child, out)
    };
    let (mut filtered, mut filtered_out) = client("?performers=alice&types=segment", "segment");
    // Until the `counters` events at shutdown: bob's segment comes while alice still walks
    // (settled once bob falls silent), and this subscriber must still be there to count.
    let (mut everything, mut everything_out) = client("", "counters");
    let get = |path: &str| common::engine::http_get(port, path);
    common::engine::wait_until("both subscribed", Duration::from_secs(30), || {
        get("/metrics").contains("motif_subscribers 2")
    });
    let walk = common::repo().join(WALK);
    // Another performer first: the filtered subscriber must not see it.
    replay(engine.port, &walk, &["--speed", "8", "--performer", "bob"]);
    replay(
        engine.port,
        &walk,
        &["--speed", "8", "--performer", "alice"],
    );
    let health = get("/health");
    assert!(health.starts_with("HTTP/1.1 200"), "{health}");
    let metrics = get("/metrics");
    assert!(metrics.contains("motif_frames_total 1714"), "{metrics}");
    let read = |child: &mut Child, out: &mut std::io::BufReader<std::process::ChildStdout>| {
        let mut text = String::new();
        std::io::Read::read_to_string(out, &mut text).unwrap();
        assert!(child.wait().unwrap().success());
        serde_json::from_str::<Vec<Value>>(text.trim()).unwrap()
    };
    // Each walk's segment is settled when its performer falls silent (`limits.silence_s`), or
    // at shutdown, which still sends what is open.
    let events = engine.stop();
    let got = read(&mut filtered, &mut filtered_out);
    assert_eq!(got[0]["event"], "hello", "{got:?}");
    assert_eq!(
        got[0]["classes"]["actions"]["walk"]
            .as_array()
            .unwrap()
            .len(),
        7
    );
    assert_eq!(got.len(), 2, "hello, then only alice's segment: {got:?}");
    assert_eq!(got[1], *of(&events, "segment", "alice")[0]);
    let all = read(&mut everything, &mut everything_out);
    assert!(
        all.iter()
            .any(|e| e["event"] == "onset" && e["performer"] == "bob"),
        "{all:?}"
    );
    assert!(
        all.iter()
            .any(|e| e["event"] == "onset" && e["performer"] == "alice"),
        "{all:?}"
    );
}
