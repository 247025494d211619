//! The live engine end to end, on real sockets on 127.0.0.1: `motif run` on port 0, frames from
//! `motif replay` and from hand-made datagrams, and the events in its JSON-lines file.
//! Third-party senders and receivers are in `tests/engine_python.rs`.

mod common;

use common::engine::{WALK, of, one_masculine_walk, rejected, replay, start};

use std::net::UdpSocket;
use std::process::Command;
use std::time::Duration;

use serde_json::Value;

#[test]
fn a_replayed_walk_at_120_fps_comes_out_as_a_walk_segment() {
    let engine = start("");
    let walk = common::repo().join(WALK);
    replay(
        engine.port,
        &walk,
        &["--fps", "120", "--speed", "4", "--performer", "alice"],
    );
    let events = engine.stop();
    let segments = of(&events, "segment", "alice");
    assert_eq!(segments.len(), 1, "{events:?}");
    let s = segments[0];
    assert_eq!(
        (s["action"].as_str(), s["style"].as_str()),
        (Some("walk"), Some("masculine"))
    );
    // The clip is 215 frames at 30 fps: 857 at 120 fps, numbered from 0.
    assert!(s["start_frame"].as_u64().unwrap() <= 8, "{s}");
    assert!(s["end_frame"].as_u64().unwrap() >= 845, "{s}");
    let counters = of(&events, "counters", "alice");
    let c = counters[0];
    assert_eq!(
        c["fps"], 120.0,
        "the rate was estimated from the bundles' timetags"
    );
    assert_eq!(
        (c["received"].as_u64(), c["dropped"].as_u64()),
        (Some(857), Some(0)),
        "{c}"
    );
}

/// Valid frames of two performers interleaved with malformed datagrams: every valid frame is
/// scored, every malformed one counted by reason, and late and repeated frames handled.
#[test]
fn malformed_datagrams_are_counted_and_never_disturb_valid_frames() {
    let engine = start(
        "[[performers]]\nname = \"a\"\nfps = 30\n\n[[performers]]\nname = \"b\"\nfps = 30\n\n\
         [limits]\nmax_datagram = 4096\n",
    );
    let clip = motif::clip::Clip::read(common::repo().join(WALK)).unwrap();
    let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
    let to = format!("127.0.0.1:{}", engine.port);
    let send = |bytes: &[u8]| {
        socket.send_to(bytes, &to).unwrap();
    };
    let frame = |p: &str, n: u64| {
        motif::codec::osc::encode_frame(p, n, clip.motion.frame(n as usize), None)
    };
    let mut x = 0x9E37_79B9_u32;
    let mut random = |len: usize| -> Vec<u8> {
        (0..len)
            .map(|_| {
                x ^= x << 13;
                x ^= x >> 17;
                x ^= x << 5;
                x as u8
            })
            .collect()
    };
    let n = clip.motion.len() as u64;
    let mut malformed = 0;
    for t in 0..n {
        send(&frame("a", t));
        send(&frame("b", t));
        match t % 5 {
            0 => send(&random(40 + t as usize % 200)),
            1 => {
                let mut bytes = frame("a", t);
                bytes.truncate(bytes.len() / 2);
                send(&bytes);
            }
            2 => {
                // The same bytes with another address of the same length.
                let mut bytes = frame("a", t);
                let at = bytes
                    .windows(12)
                    .position(|w| w == b"/motif/frame")
                    .unwrap();
                bytes[at..at + 12].copy_from_slice(b"/motif/xxxxx");
                send(&bytes);
            }
            3 => send(&vec![0u8; 6_000]), // over limits.max_datagram
            _ => {
                // Wrong argument types: an int where a float belongs.
                let packet = rosc::OscPacket::Message(rosc::OscMessage {
                    addr: "/motif/frame".into(),
                    args: vec![
                        rosc::OscType::String("a".into()),
                        rosc::OscType::Int(t as i32),
                        rosc::OscType::Int(1),
                    ],
                });
                send(&rosc::encoder::encode(&packet).unwrap());
            }
        }
        malformed += 1;
        if t % 50 == 7 {
            send(&frame("b", t)); // a repeat
            send(&frame("b", t.saturating_sub(3))); // late
            // The wrong number of channels for the skeleton.
            let short = &clip.motion.frame(t as usize)[..5];
            send(&motif::codec::osc::encode_frame(
                "a",
                100_000 + t,
                short,
                None,
            ));
        }
        // About 1,000 frames a second per performer: faster than any capture system.
        std::thread::sleep(Duration::from_millis(1));
    }
    let events = engine.stop();
    for p in ["a", "b"] {
        let c = of(&events, "counters", p)[0];
        assert_eq!(c["dropped"].as_u64(), Some(0), "{c}");
        let received = c["received"].as_u64().unwrap();
        let scored = received
            - c["duplicated"].as_u64().unwrap()
            - c["out_of_order"].as_u64().unwrap()
            - c["wrong_channels"].as_u64().unwrap();
        assert_eq!(scored, n, "{p}: every valid frame scored: {c}");
        let segments = of(&events, "segment", p);
        assert_eq!(segments.len(), 1, "{p}: {segments:?}");
        assert_eq!(segments[0]["action"], "walk");
    }
    let b = of(&events, "counters", "b")[0];
    let repeats = (0..n).filter(|t| t % 50 == 7).count() as u64;
    let a = of(&events, "counters", "a")[0];
    assert_eq!(a["wrong_channels"].as_u64(), Some(repeats), "{a}");
    assert_eq!(b["duplicated"].as_u64(), Some(repeats), "{b}");
    assert_eq!(b["out_of_order"].as_u64(), Some(repeats), "{b}");
    let source = events.iter().find(|e| e["event"] == "source").unwrap();
    let rejected: u64 = source["rejected"]
        .as_object()
        .unwrap()
        .values()
        .map(|v| v.as_u64().unwrap())
        .sum();
    assert_eq!(rejected, malformed, "{source}");
    let reasons = source["rejected"].as_object().unwrap();
    for reason in ["not_osc", "oversize", "unknown_address", "bad_value"] {
        assert!(reasons.contains_key(reason), "{reason}: {source}");
    }
}

#[test]
fn shipped_configs_load_and_a_bad_one_lists_every_problem() {
    let root = common::repo();
    let mut files = vec![root.join("config/default.toml")];
    for entry in std::fs::read_dir(root.join("config/examples")).unwrap() {
        files.push(entry.unwrap().path());
    }
    assert!(files.len() >= 3);
    for file in &files {
        let out = Command::new(env!("CARGO_BIN_EXE_motif"))
            .arg("check-config")
            .arg(file)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}: {}",
            file.display(),
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(
        &bad,
        "[osc]\nbind = \"nowhere\"\n[defaults]\nmodel = \"none.motif\"\nskeleton = \"none.bvh\"\nfps = 0\n\
         [limits]\nqueue = 2\n[restyle]\ntarget = \"here\"\nrecord = true\nramp_s = -1\nfrom = \"masculine\"\n",
    )
    .unwrap();
    for verb in ["check-config", "run"] {
        let mut command = Command::new(env!("CARGO_BIN_EXE_motif"));
        command.arg(verb);
        if verb == "run" {
            command.arg("--config");
        }
        let out = command.arg(&bad).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{verb}");
        let text = String::from_utf8_lossy(&out.stderr);
        for key in [
            "osc.bind",
            "defaults.model",
            "defaults.skeleton",
            "defaults.fps",
            "limits.queue",
            "restyle.target",
            "restyle.record needs a [record] section",
            "restyle.ramp_s",
            "restyle.from and restyle.to go together",
        ] {
            assert!(text.contains(key), "{verb}: {key} missing from {text}");
        }
    }
}

/// A session recorded by `motif record`, replayed with `motif replay`, gives the same events as
/// it did live, field for field.
#[test]
fn a_recorded_session_replays_to_the_same_events() {
    let root = common::repo();
    let rec = tempfile::tempdir().unwrap();
    let engine = start(&format!("[record]\ndir = {:?}\n", rec.path()));
    replay(
        engine.port,
        &root.join("replay/sessions/walk-run-dash-walk.bvh.gz"),
        &["--fps", "120", "--speed", "8", "--performer", "alice"],
    );
    let live = engine.stop();
    let bvh = rec.path().join("alice.bvh");
    let info = Command::new(env!("CARGO_BIN_EXE_motif"))
        .args(["inspect", "--json"])
        .arg(&bvh)
        .output()
        .unwrap();
    assert!(info.status.success(), "the recording reads as BVH");
    let info: Value = serde_json::from_slice(&info.stdout).unwrap();
    assert_eq!(info["frames"], 2249);
    assert_eq!(info["fps"], 120.0);
    // Replay the recording into an in-process engine writing to another file.
    let out = rec.path().join("replayed.jsonl");
    let config = rec.path().join("replay.toml");
    std::fs::write(
        &config,
        format!(
            "[osc]\nbind = \"127.0.0.1:0\"\n[defaults]\nmodel = {:?}\nskeleton = {:?}\n[output]\njsonl = {:?}\n",
            root.join("models/default.motif"),
            root.join(WALK),
            out
        ),
    )
    .unwrap();
    let status = Command::new(env!("CARGO_BIN_EXE_motif"))
        .arg("replay")
        .arg(&bvh)
        .args(["--speed", "20", "--performer", "alice", "--config"])
        .arg(&config)
        .status()
        .unwrap();
    assert!(status.success());
    let replayed: Vec<Value> = std::fs::read_to_string(&out)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let decisions = |events: &[Value]| -> Vec<Value> {
        events
            .iter()
            .filter(|e| e["event"] == "segment" || e["event"] == "onset")
            .cloned()
            .collect()
    };
    let (a, b) = (decisions(&live), decisions(&replayed));
    assert!(a.len() >= 6, "{a:?}");
    assert_eq!(a, b);
}

/// The Vicon Tracker source: the walk sent as one object per joint (global rotations and
/// positions, packets built in Tracker's layout) comes out as the same walk segment.
#[test]
fn a_walk_from_vicon_tracker_packets_is_segmented() {
    let engine = start(
        "[vicon]\nbind = \"127.0.0.1:0\"\nperformer = \"tracker\"\n\n\
         [[performers]]\nname = \"tracker\"\nfps = 30\n",
    );
    let port = engine.vicon.expect("the engine reports its Vicon port");
    let mut walk = common::engine::ViconWalk::new();
    let clip = walk.clip.clone();
    let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
    for t in 0..clip.motion.len() {
        socket
            .send_to(&walk.packet(t, 5_000 + t as u32), ("127.0.0.1", port))
            .unwrap();
        if t % 3 == 0 {
            socket.send_to(b"\x01\x00", ("127.0.0.1", port)).unwrap(); // truncated
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    let events = engine.stop();
    let segment = one_masculine_walk(&events, "tracker", clip.motion.len());
    assert!(segment["start_frame"].as_u64().unwrap() >= 5_000);
    assert_eq!(
        rejected(&events, "vicon_truncated"),
        clip.motion.len().div_ceil(3) as u64
    );
}

/// A marker performer: the walk sent as `/motif/markers` (one position per canonical joint, from
/// forward kinematics) through the position-feature model comes out as the same walk; joint
/// frames for it, and marker frames for a joint performer, are rejected as the wrong kind.
#[test]
fn a_walk_as_marker_positions_is_segmented() {
    use motif::skeleton::canonical::{CanonicalJoint, CanonicalMaps};
    let root = common::repo();
    let clip = motif::clip::Clip::read(root.join(WALK)).unwrap();
    let map = CanonicalMaps::builtin().resolve(&clip.skeleton).unwrap();
    let joints: Vec<CanonicalJoint> = CanonicalJoint::ALL
        .into_iter()
        .filter(|j| map.get(*j).is_some())
        .collect();
    let names: Vec<String> = joints.iter().map(|j| format!("{:?}", j.name())).collect();
    let engine = start(&format!(
        "[[performers]]\nname = \"mk\"\nfps = 30\nmodel = {:?}\nmarkers = [{}]\n\n\
         [[performers]]\nname = \"joints\"\nfps = 30\n",
        root.join("models/markers.motif"),
        names.join(", ")
    ));
    let fk = motif::skeleton::kinematics::ForwardKinematics::new(&clip.skeleton);
    let mut pose = fk.new_pose();
    let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
    let to = ("127.0.0.1", engine.port);
    let mut wrong = 0;
    for (t, frame) in clip.motion.frames().enumerate() {
        fk.solve(frame, &mut pose);
        let positions: Vec<f64> = joints
            .iter()
            .flat_map(|j| {
                let p = pose.positions[map.get(*j).unwrap()];
                [p.x, p.y, p.z]
            })
            .collect();
        let n = t as u64;
        socket
            .send_to(
                &motif::codec::osc::encode_markers("mk", n, &positions, None),
                to,
            )
            .unwrap();
        if t % 10 == 0 {
            socket
                .send_to(&motif::codec::osc::encode_frame("mk", n, frame, None), to)
                .unwrap();
            socket
                .send_to(
                    &motif::codec::osc::encode_markers("joints", n, &positions, None),
                    to,
                )
                .unwrap();
            wrong += 2;
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    let events = engine.stop();
    one_masculine_walk(&events, "mk", clip.motion.len());
    assert_eq!(rejected(&events, "wrong_kind_for_performer"), wrong);
}

/// A marker set that lacks joints the model was trained on is refused at start-up, with the
/// first missing column named, rather than scored wrongly.
#[test]
fn a_marker_set_the_model_cannot_use_is_refused_at_start() {
    let root = common::repo();
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("few.toml");
    std::fs::write(
        &config,
        format!(
            "[osc]\nbind = \"127.0.0.1:0\"\n[defaults]\nmodel = {:?}\nskeleton = {:?}\n\n\
             [[performers]]\nname = \"few\"\nmodel = {:?}\nmarkers = [\"hips\", \"left_upper_leg\", \
             \"left_lower_leg\", \"left_foot\", \"right_upper_leg\", \"right_lower_leg\", \"right_foot\"]\n",
            root.join("models/default.motif"),
            root.join(WALK),
            root.join("models/markers.motif"),
        ),
    )
    .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_motif"))
        .arg("check-config")
        .arg(&config)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let text = String::from_utf8_lossy(&out.stderr);
    assert!(
        text.contains("feature columns") && text.contains("spine.pos_right"),
        "{text}"
    );
}
