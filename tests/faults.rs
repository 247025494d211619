//! Faults on the running engine over loopback (each test well under a minute): lossy,
//! reordered, duplicated and bursty streams; a performer that stops mid-walk and comes back
//! later; SIGTERM while several performers stream; a skeleton change. An MQTT broker that
//! restarts and receive errors on the source socket are `tests/faults_sources.rs`.

mod common;

use std::net::UdpSocket;
use std::process::Command;
use std::time::Duration;

use common::engine::{WALK, of, start};

const SESSION: &str = "replay/sessions/walk-run-dash-walk.bvh.gz";
use motif::clip::Clip;
use motif::codec::osc::encode_frame;
use serde_json::Value;

/// A seeded xorshift in [0, 1).
struct Random(u64);

impl Random {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The frame numbers of the walk as an impaired network delivers them: each lost with
/// probability `loss`, duplicated with `duplicate`, and swapped with the next with `swap`.
fn impaired(n: u64, loss: f64, duplicate: f64, swap: f64, seed: u64) -> Vec<u64> {
    let mut r = Random(seed);
    let mut out: Vec<u64> = Vec::new();
    for t in 0..n {
        if r.next() < loss {
            continue;
        }
        out.push(t);
        if r.next() < duplicate {
            out.push(t);
        }
    }
    let mut i = 0;
    while i + 1 < out.len() {
        if r.next() < swap {
            out.swap(i, i + 1);
            i += 2;
        } else {
            i += 1;
        }
    }
    out
}

/// What the pipeline's rules make of `numbers` (at `fps`, gaps up to 0.25 s bridged):
/// (duplicated, out of order, bridged, gaps).
fn expected_counts(numbers: &[u64], fps: f64) -> (u64, u64, u64, u64) {
    let (mut dup, mut late, mut bridged, mut gaps) = (0, 0, 0, 0);
    let mut last: Option<u64> = None;
    for &n in numbers {
        match last {
            Some(l) if n == l => dup += 1,
            Some(l) if n < l => late += 1,
            Some(l) => {
                let gap = n - l - 1;
                if gap as f64 > 0.25 * fps {
                    gaps += 1;
                } else {
                    bridged += gap;
                }
                last = Some(n);
            }
            None => last = Some(n),
        }
    }
    (dup, late, bridged, gaps)
}

fn count(c: &Value, key: &str) -> u64 {
    c[key].as_u64().unwrap_or_else(|| panic!("{key} in {c}"))
}

/// The shipped session (walk, run, dash, walk; 563 frames at 30 fps) with 1, 5 and 20% of its
/// frames lost (and 5% duplicated, 5% swapped with their neighbour, bursts of 20 frames back
/// to back) still gives the clean stream's four segments, each starting and ending within 2
/// frames (1 and 5% loss) or 4 frames (20%) of the clean stream's, and every counter is what
/// the loss, duplicates and swaps make it.
#[test]
fn lossy_reordered_duplicated_bursty_streams_still_give_the_sessions_segments() {
    let clip = Clip::read(common::repo().join(SESSION)).unwrap();
    let n = clip.motion.len() as u64;
    let cases = [
        ("clean", 0.0, 0.0, 0.0),
        ("loss1", 0.01, 0.05, 0.05),
        ("loss5", 0.05, 0.05, 0.05),
        ("loss20", 0.20, 0.05, 0.05),
    ];
    let declared: String = cases
        .iter()
        .map(|(p, ..)| format!("[[performers]]\nname = \"{p}\"\nfps = 30\n\n"))
        .collect();
    let engine = start(&declared);
    let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
    let mut sent = Vec::new();
    for (i, (p, loss, dup, swap)) in cases.iter().enumerate() {
        let numbers = impaired(n, *loss, *dup, *swap, 17 + i as u64);
        for (k, &t) in numbers.iter().enumerate() {
            let bytes = encode_frame(p, t, clip.motion.frame(t as usize), None);
            socket.send_to(&bytes, ("127.0.0.1", engine.port)).unwrap();
            // Bursts: every 50 frames, 20 go back to back; otherwise about 2,000 a second.
            if k % 50 >= 20 {
                std::thread::sleep(Duration::from_micros(500));
            }
        }
        sent.push(numbers);
    }
    let events = engine.stop();
    let clean: Vec<Value> = of(&events, "segment", "clean")
        .into_iter()
        .cloned()
        .collect();
    // At the file's 30 fps the run and the dash are one run segment.
    assert_eq!(clean.len(), 3, "{clean:?}");
    for ((p, loss, ..), numbers) in cases.iter().zip(&sent) {
        let c = of(&events, "counters", p)[0];
        assert_eq!(count(c, "received"), numbers.len() as u64, "{p}: {c}");
        assert_eq!(count(c, "dropped"), 0, "{p}: {c}");
        let (dup, late, bridged, gaps) = expected_counts(numbers, 30.0);
        assert_eq!(
            (
                count(c, "duplicated"),
                count(c, "out_of_order"),
                count(c, "bridged"),
                count(c, "gaps")
            ),
            (dup, late, bridged, gaps),
            "{p}: {c}"
        );
        let segments = of(&events, "segment", p);
        assert_eq!(segments.len(), clean.len(), "{p}: {segments:?}");
        let tolerance = if *loss > 0.1 { 4 } else { 2 };
        for (s, c) in segments.iter().zip(&clean) {
            assert_eq!(s["action"], c["action"], "{p}: {s} against {c}");
            for key in ["start_frame", "end_frame"] {
                let (a, b) = (count(s, key), count(c, key));
                println!("{p}: {} {key} {a} (clean {b})", s["action"]);
                assert!(a.abs_diff(b) <= tolerance, "{p}: {key} {a}, clean {b}");
            }
        }
    }
}

/// A performer that stops mid-walk and resumes later (its frame numbers two minutes on) gives
/// the first part as a segment when the gap is seen, then the rest as its own segment; the
/// gap is counted. (The pause is shorter than `limits.silence_s` here, so the gap, not the
/// silence, ends the first part: `tests/hardening_performers.rs` has the silence.)
#[test]
fn a_performer_that_stops_mid_walk_and_resumes_later_gives_both_parts() {
    let clip = Clip::read(common::repo().join(WALK)).unwrap();
    let n = clip.motion.len() as u64;
    let engine = start(
        "[limits]\nsilence_s = 60.0\nperformer_idle_s = 120.0\n\n\
         [[performers]]\nname = \"p\"\nfps = 30\n",
    );
    let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
    let send = |number: u64, t: u64| {
        let bytes = encode_frame("p", number, clip.motion.frame(t as usize), None);
        socket.send_to(&bytes, ("127.0.0.1", engine.port)).unwrap();
        std::thread::sleep(Duration::from_micros(500));
    };
    let half = n / 2;
    for t in 0..half {
        send(t, t);
    }
    std::thread::sleep(Duration::from_secs(2));
    let later = 2 * 60 * 30;
    for t in half..n {
        send(later + t, t);
    }
    let events = engine.stop();
    let c = of(&events, "counters", "p")[0];
    assert_eq!(count(c, "gaps"), 1, "{c}");
    assert_eq!(count(c, "received"), n, "{c}");
    let segments = of(&events, "segment", "p");
    assert_eq!(segments.len(), 2, "{segments:?}");
    assert!(count(segments[0], "end_frame") < half, "{}", segments[0]);
    assert!(
        count(segments[1], "start_frame") >= later + half,
        "{}",
        segments[1]
    );
    for s in &segments {
        assert_eq!(s["action"], "walk");
    }
}

/// SIGTERM while four performers stream the walk with recording on: the engine stops cleanly;
/// every performer's recording is complete (its frame count is what the counters say was
/// received) and replayable, and the segments the engine wrote for each are what `motif
/// segment` finds in its recording: no event was lost for the frames it had taken.
#[test]
fn sigterm_during_a_busy_stream_loses_no_event_and_recordings_replay() {
    let clip = Clip::read(common::repo().join(WALK)).unwrap();
    let n = clip.motion.len() as u64;
    let rec = tempfile::tempdir().unwrap();
    let performers = ["p0", "p1", "p2", "p3"];
    let declared: String = performers
        .iter()
        .map(|p| format!("[[performers]]\nname = \"{p}\"\nfps = 30\n\n"))
        .collect();
    let engine = start(&format!("{declared}[record]\ndir = {:?}\n", rec.path()));
    let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
    // Three walks in a row per performer, numbered on; SIGTERM during the third.
    let stop_at = 2 * n + n / 2;
    let pid = engine.child.id();
    for k in 0..3 * n {
        if k == stop_at {
            let status = Command::new("kill")
                .args(["-TERM", &pid.to_string()])
                .status()
                .unwrap();
            assert!(status.success());
        }
        for p in performers {
            let bytes = encode_frame(p, k, clip.motion.frame((k % n) as usize), None);
            // The engine may be gone: a refused send is fine.
            let _ = socket.send_to(&bytes, ("127.0.0.1", engine.port));
        }
        std::thread::sleep(Duration::from_micros(300));
    }
    let (events, _) = engine.finish();
    for p in performers {
        let c = of(&events, "counters", p)[0];
        let received = count(c, "received");
        assert!(
            received >= stop_at - 10,
            "{p}: only {received} frames before SIGTERM: {c}"
        );
        let path = rec.path().join(format!("{p}.bvh"));
        let recorded = Clip::read(&path).unwrap();
        assert_eq!(
            recorded.motion.len() as u64,
            received,
            "{p}: recording incomplete"
        );
        let replayed = Command::new(env!("CARGO_BIN_EXE_motif"))
            .args(["segment", "--json", "--model"])
            .arg(common::repo().join("models/default.motif"))
            .arg(&path)
            .output()
            .unwrap();
        assert!(replayed.status.success());
        let offline: Vec<Value> = String::from_utf8_lossy(&replayed.stdout)
            .lines()
            .map(|l| serde_json::from_str::<Value>(l).unwrap())
            .filter(|e| e["event"] == "segment")
            .collect();
        let live = of(&events, "segment", p);
        assert!(live.len() >= 2, "{p}: {live:?}");
        assert_eq!(
            live.len(),
            offline.len(),
            "{p}: live {live:?}, offline {offline:?}"
        );
        for (a, b) in live.iter().zip(&offline) {
            for key in ["action", "style", "start_frame", "end_frame"] {
                assert_eq!(a[key], b[key], "{p}: {key}: live {a}, offline {b}");
            }
        }
    }
}

/// A sender that switches to another skeleton mid-walk (a joint more: 6 channels more per
/// frame) and back: the other skeleton's frames are counted as the wrong channel count and
/// skipped, the gap they leave is bridged or restarts the stage, and the walk around them is
/// still found, all of it: the 6 bridged frames may end a segment (the decision delay is 9
/// frames), but the walk after them is a segment of its own to the last frame.
#[test]
fn a_skeleton_change_mid_session_is_counted_and_the_stream_goes_on() {
    let clip = Clip::read(common::repo().join(WALK)).unwrap();
    let n = clip.motion.len() as u64;
    let engine = start("[[performers]]\nname = \"p\"\nfps = 30\n");
    let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
    let (from, to) = (100, 106);
    for t in 0..n {
        let mut values = clip.motion.frame(t as usize).to_vec();
        if (from..to).contains(&t) {
            values.extend([0.0; 6]);
        }
        let bytes = encode_frame("p", t, &values, None);
        socket.send_to(&bytes, ("127.0.0.1", engine.port)).unwrap();
        std::thread::sleep(Duration::from_micros(500));
    }
    let events = engine.stop();
    let c = of(&events, "counters", "p")[0];
    assert_eq!(count(c, "wrong_channels"), to - from, "{c}");
    assert_eq!(count(c, "received"), n, "{c}");
    assert_eq!(count(c, "bridged"), to - from, "{c}");
    let segments = of(&events, "segment", "p");
    assert!((1..=2).contains(&segments.len()), "{segments:?}");
    assert!(
        segments.iter().all(|s| s["action"] == "walk"),
        "{segments:?}"
    );
    assert_eq!(segments[0]["start_frame"], 0, "{segments:?}");
    assert_eq!(
        segments[segments.len() - 1]["end_frame"],
        n - 1,
        "{segments:?}"
    );
    for pair in segments.windows(2) {
        let (end, start) = (
            pair[0]["end_frame"].as_u64(),
            pair[1]["start_frame"].as_u64(),
        );
        assert!(
            end >= Some(from - 1) && start <= Some(to + 1),
            "{segments:?}"
        );
    }
}
