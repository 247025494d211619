//! Performers over an installation's lifetime, on the running engine over loopback (issue
//! 24): junk names that would fill `limits.max_performers` for good, performers whose
//! recordings would share a file, and a performer who goes silent with a segment open. Each
//! failed on the engine before its fix; `docs/RELIABILITY.md` lists them.

mod common;

use std::net::UdpSocket;
use std::time::Duration;

use common::engine::{WALK, of, rejected, start, wait_until};
use motif::clip::Clip;
use motif::codec::osc::encode_frame;
use serde_json::Value;

/// The events written so far (the JSON-lines sink flushes each one).
fn written(events: &std::path::Path) -> Vec<Value> {
    std::fs::read_to_string(events)
        .unwrap_or_default()
        .lines()
        .filter_map(|l| serde_json::from_str(l).ok())
        .collect()
}

/// Sends the walk as `performer`, numbered from 0, with capture times at its 30 fps (so
/// `fps = "auto"` finds its rate though the frames go faster).
fn send_walk(socket: &UdpSocket, port: u16, clip: &Clip, performer: &str) {
    for (t, frame) in clip.motion.frames().enumerate() {
        let time = 1.8e9 + t as f64 / 30.0;
        let bytes = encode_frame(performer, t as u64, frame, Some(time));
        socket.send_to(&bytes, ("127.0.0.1", port)).unwrap();
        std::thread::sleep(Duration::from_micros(500));
    }
}

/// Three one-frame junk names and a declared performer fill `max_performers = 4`: a real
/// performer is refused. Before, it stayed refused for the engine's lifetime (still after 70 s
/// idle); now the junk names are retired after `performer_idle_s` (each with its last
/// `counters` event), the real performer gets a slot and its walk, and the declared performer,
/// silent as long, is never retired.
#[test]
fn idle_performers_are_retired_and_free_their_slots() {
    let clip = Clip::read(common::repo().join(WALK)).unwrap();
    let engine = start(
        "[limits]\nmax_performers = 4\nperformer_idle_s = 1.0\n\n\
         [[performers]]\nname = \"named\"\nfps = 30\n",
    );
    let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
    let one = |name: &str| {
        let bytes = encode_frame(name, 0, clip.motion.frame(0), None);
        socket.send_to(&bytes, ("127.0.0.1", engine.port)).unwrap();
    };
    one("named");
    for junk in ["junk0", "junk1", "junk2"] {
        one(junk);
    }
    std::thread::sleep(Duration::from_millis(100));
    one("p"); // refused: four performers already
    wait_until(
        "the junk performers retired",
        Duration::from_secs(30),
        || {
            let events = written(&engine.events);
            ["junk0", "junk1", "junk2"]
                .iter()
                .all(|j| of(&events, "counters", j).len() == 1)
        },
    );
    assert!(of(&written(&engine.events), "counters", "named").is_empty());
    send_walk(&socket, engine.port, &clip, "p");
    let events = engine.stop();
    assert_eq!(rejected(&events, "too_many_performers"), 1);
    let source = events.iter().find(|e| e["event"] == "source").unwrap();
    assert_eq!(source["retired"], 3, "{source}");
    let segments = of(&events, "segment", "p");
    assert_eq!(segments.len(), 1, "{segments:?}");
    assert_eq!(segments[0]["action"], "walk");
    for name in ["junk0", "junk1", "junk2", "named", "p"] {
        assert_eq!(of(&events, "counters", name).len(), 1, "{name}");
    }
}

/// Performers `a/b` and `a_b` both recorded to `a_b.bvh` before, which ended corrupt; and a
/// performer retired and back again would overwrite its first recording. Now each gets a file
/// of its own, and each file replays to what its performer sent.
#[test]
fn recordings_of_performers_whose_names_look_alike_never_share_a_file() {
    let clip = Clip::read(common::repo().join(WALK)).unwrap();
    let rec = tempfile::tempdir().unwrap();
    let engine = start(&format!(
        "[limits]\nperformer_idle_s = 1.0\n\n[record]\ndir = {:?}\n",
        rec.path()
    ));
    let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
    let send = |performer: &str, frames: usize| {
        for t in 0..frames {
            let bytes = encode_frame(performer, t as u64, clip.motion.frame(t), None);
            socket.send_to(&bytes, ("127.0.0.1", engine.port)).unwrap();
            std::thread::sleep(Duration::from_micros(500));
        }
    };
    send("a/b", 100);
    send("a_b", 60);
    send("A_B", 40);
    wait_until("a/b retired", Duration::from_secs(30), || {
        of(&written(&engine.events), "counters", "a/b").len() == 1
    });
    send("a/b", 30);
    engine.stop();
    let mut lengths: Vec<(String, usize)> = std::fs::read_dir(rec.path())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "bvh"))
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().to_string();
            (name, Clip::read(&p).unwrap().motion.len())
        })
        .collect();
    lengths.sort();
    let want = [
        ("A_B-3.bvh", 40),
        ("a_b-2.bvh", 60),
        ("a_b-4.bvh", 30),
        ("a_b.bvh", 100),
    ];
    let want: Vec<(String, usize)> = want.iter().map(|(n, l)| (n.to_string(), *l)).collect();
    assert_eq!(lengths, want);
}

/// A performer who stops sending mid-walk (walks out of the volume, tracking lost): before,
/// the open segment reached subscribers only when the engine stopped; now it is settled after
/// `limits.silence_s` of silence, while the engine runs, at the last frame received. A stall
/// shorter than that changes nothing, and frames that come back start a new stream.
#[test]
fn a_performer_who_goes_silent_gets_the_segment_settled_while_the_engine_runs() {
    let clip = Clip::read(common::repo().join(WALK)).unwrap();
    let n = clip.motion.len();
    // The default `limits.silence_s`, 0.5 s.
    let engine = start("[[performers]]\nname = \"p\"\nfps = 30\n");
    let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
    let send = |t: usize| {
        let bytes = encode_frame("p", t as u64, clip.motion.frame(t), None);
        socket.send_to(&bytes, ("127.0.0.1", engine.port)).unwrap();
        std::thread::sleep(Duration::from_micros(500));
    };
    // A stall of 0.2 s part-way: nothing settles.
    for t in 0..n / 3 {
        send(t);
    }
    std::thread::sleep(Duration::from_millis(200));
    assert!(of(&written(&engine.events), "segment", "p").is_empty());
    for t in n / 3..n {
        send(t);
    }
    wait_until(
        "the walk settled by silence",
        Duration::from_secs(30),
        || !of(&written(&engine.events), "segment", "p").is_empty(),
    );
    let settled = of(&written(&engine.events), "segment", "p")[0].clone();
    assert_eq!(settled["action"], "walk");
    assert!(
        settled["end_frame"].as_u64().unwrap() + 10 >= n as u64,
        "settled at the last frame: {settled}"
    );
    // The walk again, numbered on: a stream of its own, its own segment.
    for t in 0..n {
        let bytes = encode_frame("p", (n + t) as u64, clip.motion.frame(t), None);
        socket.send_to(&bytes, ("127.0.0.1", engine.port)).unwrap();
        std::thread::sleep(Duration::from_micros(500));
    }
    let events = engine.stop();
    let segments = of(&events, "segment", "p");
    assert_eq!(segments.len(), 2, "{segments:?}");
    assert_eq!(segments[0], &settled);
    assert!(segments[1]["start_frame"].as_u64().unwrap() >= n as u64);
    let c = of(&events, "counters", "p")[0];
    assert_eq!(c["received"], 2 * n as u64, "{c}");
    assert_eq!(c["gaps"], 0, "{c}");
}

/// Performer names at ingest: one with a newline (it used to inject lines into `/metrics`
/// and break every Prometheus parser from then on), one of 60 KB (64 such made a 23 MB page)
/// and one with a tab are rejected and counted (`bad_performer_name`); a name with a quote and
/// a backslash is taken, and `/metrics` parses with the Prometheus client's own parser, giving
/// that name back exactly.
#[test]
fn bad_performer_names_are_rejected_and_metrics_stay_parseable() {
    let Some(python) = common::reference_python() else {
        return;
    };
    let clip = Clip::read(common::repo().join(WALK)).unwrap();
    let engine = start("[websocket]\nbind = \"127.0.0.1:0\"\n");
    let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
    let long = "x".repeat(60_000);
    let odd = "quote\"back\\slash é";
    for name in ["evil\nmotif_fake_total 1", long.as_str(), "tab\there", odd] {
        for t in 0..3 {
            let bytes = encode_frame(name, t, clip.motion.frame(t as usize), None);
            socket.send_to(&bytes, ("127.0.0.1", engine.port)).unwrap();
        }
    }
    let port = engine.websocket.unwrap();
    let mut page = String::new();
    wait_until("the odd name on /metrics", Duration::from_secs(30), || {
        page = common::engine::http_get(port, "/metrics");
        page.contains("back")
    });
    let body = page.split("\r\n\r\n").nth(1).unwrap_or_default();
    assert!(body.len() < 16_384, "{} bytes", body.len());
    let mut child = std::process::Command::new(python)
        .arg(common::repo().join("tests/reference/prometheus_parse.py"))
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::io::Write::write_all(&mut child.stdin.take().unwrap(), body.as_bytes()).unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "the parser refused the page:\n{body}");
    let parsed: Value = serde_json::from_slice(&out.stdout).unwrap();
    let performers: std::collections::BTreeSet<&str> = parsed["samples"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|s| s["labels"]["performer"].as_str())
        .collect();
    assert_eq!(performers, [odd].into_iter().collect());
    let events = engine.stop();
    assert_eq!(rejected(&events, "bad_performer_name"), 9);
}
