//! A performer's skeleton sent over the wire (`/motif/skeleton`, docs/PROTOCOL.md), on real
//! sockets: a rig the config does not name (CMU's Character Creator rig as BVH text, HDM05's as
//! ASF text) is segmented with no file and no joint map on the engine's side; the same skeleton
//! again changes nothing; a skeleton the model cannot read, or text that is no skeleton, is a
//! counted rejection and the performer keeps the skeleton it had. An ASF named in the config
//! works as a BVH file does.

mod common;

use std::net::UdpSocket;
use std::path::Path;

use common::engine::{Running, of, rejected, replay, start};
use motif::codec::osc::encode_skeleton;
use serde_json::Value;

const CMU_WALK: &str = "replay/cmu/007_01.bvh.gz";

/// An engine whose performers `names` run the shipped actions model; everyone else the default
/// model, on the Bandai skeleton of the config's defaults. A performer with a skeleton file has
/// it in its config entry.
fn engine_with_actions_performers(names: &[(&str, Option<&Path>)]) -> Running {
    let model = common::repo().join("models/actions.motif");
    let performers: String = names
        .iter()
        .map(|(n, skeleton)| {
            let skeleton = skeleton.map_or(String::new(), |s| format!("skeleton = {s:?}\n"));
            format!("[[performers]]\nname = {n:?}\nmodel = {model:?}\n{skeleton}")
        })
        .collect();
    start(&performers)
}

fn send(port: u16, datagram: &[u8]) {
    let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
    socket.send_to(datagram, ("127.0.0.1", port)).unwrap();
}

/// (action, start_frame, end_frame) of each segment.
fn spans(segments: &[&Value]) -> Vec<(String, u64, u64)> {
    segments
        .iter()
        .map(|s| {
            (
                s["action"].as_str().unwrap().to_string(),
                s["start_frame"].as_u64().unwrap(),
                s["end_frame"].as_u64().unwrap(),
            )
        })
        .collect()
}

#[test]
fn a_cmu_rig_sent_over_the_wire_is_segmented_and_a_refused_one_keeps_the_old() {
    let engine = engine_with_actions_performers(&[("cmu", None)]);
    let walk = common::repo().join(CMU_WALK);
    let fast = ["--speed", "4", "--performer"];
    // Without its skeleton every frame has the wrong channel count for the Bandai default.
    replay(engine.port, &walk, &[&fast[..], &["cmu"]].concat());
    // With it: the first pipeline is finished and a new one reads the CMU rig; a second replay
    // sends the same skeleton again, which changes nothing.
    for _ in 0..2 {
        replay(
            engine.port,
            &walk,
            &[&fast[..], &["cmu", "--send-skeleton"]].concat(),
        );
    }
    // The default model refuses the CMU rig's Euler channels: the skeleton is not taken.
    replay(
        engine.port,
        &walk,
        &[&fast[..], &["bob", "--send-skeleton"]].concat(),
    );
    send(
        engine.port,
        &encode_skeleton("bob", "HIERARCHY\nROOT Hips\n{\n"),
    );
    let not_text = rosc::encoder::encode(&rosc::OscPacket::Message(rosc::OscMessage {
        addr: "/motif/skeleton".into(),
        args: vec![rosc::OscType::String("bob".into()), rosc::OscType::Int(3)],
    }))
    .unwrap();
    send(engine.port, &not_text);
    let events = engine.stop();

    // 157 frames at 60 fps, sent at 120.
    let frames = 313;
    let counters = of(&events, "counters", "cmu");
    let read = |c: &Value| (c["received"].as_u64(), c["wrong_channels"].as_u64());
    assert_eq!(counters.len(), 2, "{counters:?}");
    assert_eq!(read(counters[0]), (Some(frames), Some(frames)));
    assert_eq!(read(counters[1]), (Some(2 * frames), Some(0)));
    let segments = of(&events, "segment", "cmu");
    let spans = spans(&segments);
    assert_eq!(spans.len(), 2, "{spans:?}");
    for (action, start, end) in &spans {
        assert_eq!(action, "walk");
        assert!(*start <= 8 && *end + 8 >= frames - 1, "{spans:?}");
    }
    assert!(segments.iter().all(|s| s["style"].is_null()));

    let bob = of(&events, "counters", "bob");
    assert_eq!(bob.len(), 1);
    assert_eq!(read(bob[0]), (Some(frames), Some(frames)));
    // Once a second while 313 frames at 120 fps play: at frames 0, 120 and 240.
    assert_eq!(rejected(&events, "skeleton_refused"), 3);
    assert_eq!(rejected(&events, "skeleton_unreadable"), 1);
    assert_eq!(rejected(&events, "bad_skeleton_message"), 1);
    let source = events.iter().find(|e| e["event"] == "source").unwrap();
    assert_eq!(source["skeletons"], 1, "{source}");
}

/// HDM05's ASF as text, then AMC clips' frames: the live segments are the offline ones of the
/// same files. The last performer has the ASF named in the config instead.
#[test]
fn an_asf_sent_over_the_wire_or_named_in_the_config_segments_amc_frames_as_offline() {
    let Some(shared) = common::shared_data() else {
        return;
    };
    let dir = shared.join("hdm05-cut-clips/dg");
    let asf_file = dir.join("HDM_dg.asf.gz");
    let clips = [
        ("hop", "HDM_dg_hopBothLegs1hops_022_120.amc.gz"),
        ("kick", "HDM_dg_kickLFront1Reps_013_120.amc.gz"),
        ("jog", "HDM_dg_jogLeftCircle4StepsRstart_008_120.amc.gz"),
        ("squat", "HDM_dg_squat1Reps_025_120.amc.gz"),
    ];
    let wire = &clips[..3];
    let performers: Vec<(&str, Option<&Path>)> = clips
        .iter()
        .map(|(name, _)| (*name, (*name == "squat").then_some(asf_file.as_path())))
        .collect();
    let engine = engine_with_actions_performers(&performers);
    let asf = gunzip(&asf_file);
    for (name, clip) in clips {
        if wire.iter().any(|(n, _)| *n == name) {
            send(engine.port, &encode_skeleton(name, &asf));
        }
        let path = dir.join(clip);
        replay(engine.port, &path, &["--speed", "4", "--performer", name]);
    }
    let events = engine.stop();
    for (name, clip) in clips {
        let path = dir.join(clip);
        let offline = common::motif_json_lines(&[
            "segment",
            "--model",
            "models/actions.motif",
            path.to_str().unwrap(),
            "--json",
        ]);
        let offline: Vec<&Value> = offline.iter().filter(|e| e["event"] == "segment").collect();
        let (live, offline) = (spans(&of(&events, "segment", name)), spans(&offline));
        println!("{clip}: live {live:?}, offline {offline:?}");
        assert!(!live.is_empty(), "{clip}: no live segment");
        assert_eq!(live.len(), offline.len(), "{clip}: {live:?} {offline:?}");
        // The live segment open at the stream's end is settled at the last frame scored, 4
        // input frames (one frame at the model's 30 fps) before the file's last, as for any replay.
        for (l, o) in live.iter().zip(&offline) {
            assert_eq!(l.0, o.0, "{clip}");
            assert!(
                l.1.abs_diff(o.1) <= 1 && l.2.abs_diff(o.2) <= 4,
                "{clip}: {l:?} {o:?}"
            );
        }
        let c = of(&events, "counters", name);
        assert_eq!(c.last().unwrap()["wrong_channels"], 0, "{c:?}");
    }
    let source = events.iter().find(|e| e["event"] == "source").unwrap();
    assert_eq!(source["skeletons"], 3, "{source}");
}

/// A performer on a wire skeleton is recorded on that skeleton, and its recording replayed with
/// `--send-skeleton` into an engine that does not know the rig gives the same decisions.
#[test]
fn a_wire_skeleton_is_recorded_and_its_recording_replays_with_it() {
    let rec = tempfile::tempdir().unwrap();
    let model = common::repo().join("models/actions.motif");
    let declared = format!("[[performers]]\nname = \"cmu\"\nmodel = {model:?}\n");
    let engine = start(&format!("{declared}[record]\ndir = {:?}\n", rec.path()));
    let walk = common::repo().join(CMU_WALK);
    let args = ["--speed", "4", "--performer", "cmu", "--send-skeleton"];
    replay(engine.port, &walk, &args);
    let live = engine.stop();
    // The declared performer's first pipeline (on the config's skeleton, no frames) recorded
    // to `cmu.bvh`; the one on the wire skeleton to `cmu-2.bvh`.
    let recording = rec.path().join("cmu-2.bvh");
    let clip = motif::clip::Clip::read(&recording).unwrap();
    assert_eq!(clip.skeleton.channel_count(), 306);
    assert_eq!(clip.motion.len(), 313);
    let replayed = engine_with_actions_performers(&[("cmu", None)]);
    replay(replayed.port, &recording, &args);
    let replayed = replayed.stop();
    let decisions = |events: &[Value]| -> Vec<Value> {
        let mut out: Vec<Value> = of(events, "segment", "cmu")
            .into_iter()
            .chain(of(events, "onset", "cmu"))
            .cloned()
            .collect();
        // Latencies and decision times are the run's own.
        for e in &mut out {
            e.as_object_mut().unwrap().remove("latency_s");
        }
        out
    };
    let (a, b) = (decisions(&live), decisions(&replayed));
    assert!(!a.is_empty(), "{live:?}");
    assert_eq!(a, b);
}

/// A third-party sender: `examples/python/send_bvh.py` (python-osc) sends the CMU clip's
/// hierarchy and frames; every frame is read on that skeleton and the walk is found.
#[test]
fn the_python_example_sends_a_rig_of_its_own() {
    let Some(python) = common::reference_python() else {
        return;
    };
    let model = common::repo().join("models/actions.motif");
    // Plain messages carry no capture times: the rate is declared.
    let engine = start(&format!(
        "[[performers]]\nname = \"py\"\nmodel = {model:?}\nfps = 60\n"
    ));
    let out = std::process::Command::new(python)
        .arg(common::repo().join("examples/python/send_bvh.py"))
        .arg(common::repo().join(CMU_WALK))
        .args(["--performer", "py", "--speed", "4", "--port"])
        .arg(engine.port.to_string())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let sent: u64 = String::from_utf8_lossy(&out.stdout).trim().parse().unwrap();
    assert_eq!(sent, 157);
    let events = engine.stop();
    let c = of(&events, "counters", "py");
    let last = c.last().unwrap();
    assert_eq!(
        (last["received"].as_u64(), last["wrong_channels"].as_u64()),
        (Some(sent), Some(0)),
        "{c:?}"
    );
    let segments = spans(&of(&events, "segment", "py"));
    assert_eq!(segments.len(), 1, "{segments:?}");
    assert_eq!(segments[0].0, "walk");
    let source = events.iter().find(|e| e["event"] == "source").unwrap();
    assert_eq!(source["skeletons"], 1, "{source}");
}

fn gunzip(path: &Path) -> String {
    let mut text = String::new();
    let file = std::fs::File::open(path).unwrap();
    std::io::Read::read_to_string(&mut flate2::read::GzDecoder::new(file), &mut text).unwrap();
    text
}
