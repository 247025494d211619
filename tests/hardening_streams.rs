//! Streams that misbehave over time, on the running engine over loopback (issue 24): frame
//! numbering that restarts or jumps (OSC numbers, OSC timetags, Vicon numbers) and a stale
//! frame before a stream whose rate `auto` must find. Each failed on the engine before its fix
//! (a performer silenced for good, or the wrong rate); `docs/RELIABILITY.md` lists them.

mod common;

use std::net::UdpSocket;
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use common::engine::{WALK, of, replay, start};
use motif::clip::Clip;
use motif::codec::osc::encode_frame;
use serde_json::Value;

fn count(c: &Value, key: &str) -> u64 {
    c[key].as_u64().unwrap_or_else(|| panic!("no {key} in {c}"))
}

/// Sends frame `t` of `clip` numbered `number` (with a capture time, if given), then waits a
/// little so the engine's socket buffer never overflows.
fn send(socket: &UdpSocket, port: u16, clip: &Clip, t: usize, number: u64, time: Option<f64>) {
    let bytes = encode_frame("p", number, clip.motion.frame(t), time);
    socket.send_to(&bytes, ("127.0.0.1", port)).unwrap();
    std::thread::sleep(Duration::from_micros(500));
}

/// The segments of performer `p`: each a walk, and the last one reaching the end of its part.
fn walks(events: &[Value]) -> Vec<&Value> {
    let segments = of(events, "segment", "p");
    for s in &segments {
        assert_eq!(s["action"], "walk", "{s}");
    }
    segments
}

/// `motif replay` run twice into one engine: the second run's numbers start again at 0. Before,
/// every frame of the second run was dropped as late (`out_of_order`) and gave no event; now it
/// starts a new stream, counted, and gives its own walk.
#[test]
fn a_sender_that_restarts_its_numbering_starts_a_new_stream() {
    let engine = start("[[performers]]\nname = \"p\"\n");
    let walk = common::repo().join(WALK);
    for _ in 0..2 {
        replay(engine.port, &walk, &["--performer", "p", "--speed", "4"]);
    }
    let events = engine.stop();
    let c = of(&events, "counters", "p")[0];
    assert_eq!(count(c, "restarts"), 1, "{c}");
    assert_eq!(count(c, "out_of_order"), 0, "{c}");
    let segments = walks(&events);
    assert_eq!(segments.len(), 2, "one walk from each run: {segments:?}");
    assert_eq!(c["fps"], 120.0, "{c}");
}

/// One frame numbered 2³¹ − 1 in the middle of a walk: before, every later frame was late for
/// good (857 of 857 dropped); now the wild frame starts a stream of its own and the walk's next
/// frame another, so the rest of the walk is still found. Frames late by less than the reorder
/// window are still dropped as late, not taken for a restart.
#[test]
fn one_frame_numbered_far_ahead_does_not_silence_the_performer() {
    let clip = Clip::read(common::repo().join(WALK)).unwrap();
    let n = clip.motion.len();
    let engine = start("[[performers]]\nname = \"p\"\nfps = 30\n");
    let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
    let half = n / 2;
    for t in 0..half {
        send(&socket, engine.port, &clip, t, t as u64, None);
    }
    // Two frames late by a frame (reordering), then the wild one.
    send(&socket, engine.port, &clip, half - 3, half as u64 - 3, None);
    send(&socket, engine.port, &clip, half - 2, half as u64 - 2, None);
    send(&socket, engine.port, &clip, half, (1 << 31) - 1, None);
    for t in half..n {
        send(&socket, engine.port, &clip, t, t as u64, None);
    }
    let events = engine.stop();
    let c = of(&events, "counters", "p")[0];
    assert_eq!(count(c, "restarts"), 2, "{c}");
    assert_eq!(count(c, "out_of_order"), 2, "{c}");
    assert_eq!(count(c, "received"), n as u64 + 3, "{c}");
    let segments = walks(&events);
    let last = segments.last().expect("a walk after the wild frame");
    assert!(
        count(last, "start_frame") >= half as u64 && count(last, "end_frame") > (n as u64 * 3) / 4,
        "the walk after the wild frame: {last}"
    );
}

/// Bundle timetags that jump back an hour while the numbers run on (the sender's clock was
/// reset): a new stream, as for numbers; the walk after it is found.
#[test]
fn a_timetag_that_jumps_back_starts_a_new_stream() {
    let clip = Clip::read(common::repo().join(WALK)).unwrap();
    let n = clip.motion.len();
    let engine = start("[[performers]]\nname = \"p\"\nfps = 30\n");
    let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
    let start = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .unwrap()
        .as_secs_f64();
    let half = n / 2;
    for t in 0..n {
        let clock = if t < half { start } else { start - 3_600.0 };
        let time = clock + t as f64 / 30.0;
        send(&socket, engine.port, &clip, t, t as u64, Some(time));
    }
    let events = engine.stop();
    let c = of(&events, "counters", "p")[0];
    assert_eq!(count(c, "restarts"), 1, "{c}");
    assert_eq!(count(c, "received"), n as u64, "{c}");
    let last = *walks(&events).last().expect("a walk after the jump");
    assert!(count(last, "start_frame") >= half as u64, "{last}");
}

/// The same for the Vicon Tracker port, where frame numbers are 32-bit: one packet numbered
/// `u32::MAX` mid-walk no longer silences the performer.
#[test]
fn one_vicon_packet_numbered_u32_max_does_not_silence_the_performer() {
    let engine = start(
        "[vicon]\nbind = \"127.0.0.1:0\"\nperformer = \"p\"\n\n\
         [[performers]]\nname = \"p\"\nfps = 30\n",
    );
    let port = engine.vicon.expect("the engine reports its Vicon port");
    let mut walk = common::engine::ViconWalk::new();
    let n = walk.clip.motion.len();
    let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
    let half = n / 2;
    let numbers = (0..half)
        .map(|t| (t, t as u32))
        .chain([(half, u32::MAX)])
        .chain((half..n).map(|t| (t, t as u32)));
    for (t, number) in numbers {
        socket
            .send_to(&walk.packet(t, number), ("127.0.0.1", port))
            .unwrap();
        std::thread::sleep(Duration::from_millis(1));
    }
    let events = engine.stop();
    let c = of(&events, "counters", "p")[0];
    assert_eq!(count(c, "restarts"), 2, "{c}");
    let last = *walks(&events).last().expect("a walk after the wild packet");
    assert!(count(last, "end_frame") > (n as u64 * 3) / 4, "{last}");
}

/// `fps = "auto"` with one stale frame numbered 5000 before a 120 fps stream: before, the
/// engine took 30 fps and gave 5 wrong segments; now the stale frame is a stream of its own
/// and the stream after it is measured at 120 fps and gives its one walk.
#[test]
fn a_stale_frame_before_the_stream_does_not_fool_the_rate() {
    let clip = Clip::read(common::repo().join(WALK)).unwrap();
    let engine = start("[[performers]]\nname = \"p\"\n");
    let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
    let now = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .unwrap()
        .as_secs_f64();
    send(&socket, engine.port, &clip, 0, 5_000, Some(now));
    let walk = common::repo().join(WALK);
    replay(engine.port, &walk, &["--performer", "p", "--speed", "4"]);
    let events = engine.stop();
    let c = of(&events, "counters", "p")[0];
    assert_eq!(c["fps"], 120.0, "{c}");
    let segments = walks(&events);
    assert_eq!(segments.len(), 1, "{segments:?}");
    assert_eq!(segments[0]["style"], "masculine");
}

/// Six loops of the walk at `fps` (resampled from the clip's 30), numbered on, with every
/// channel of frame `spike` (if any) at `value`, sent to performer `p` of an engine at that
/// rate; the events.
fn six_loops(fps: f64, spike: Option<(usize, f64)>) -> Vec<Value> {
    let clip = Clip::read(common::repo().join(WALK)).unwrap();
    let motion = motif::transforms::resample::resample(&clip.skeleton, &clip.motion, fps).unwrap();
    let engine = start(&format!("[[performers]]\nname = \"p\"\nfps = {fps}\n"));
    let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
    let n = motion.len();
    for i in 0..6 * n {
        let mut values = motion.frame(i % n).to_vec();
        if spike.is_some_and(|(at, _)| at == i) {
            values.fill(spike.map_or(0.0, |(_, v)| v));
        }
        let bytes = encode_frame("p", i as u64, &values, None);
        socket.send_to(&bytes, ("127.0.0.1", engine.port)).unwrap();
        std::thread::sleep(Duration::from_micros(if fps > 30.0 { 150 } else { 500 }));
    }
    engine.stop()
}

/// One frame with every channel at 1e33 (a valid f32) in the middle of six loops of the walk:
/// before, the performer gave no segment after it (1 walk instead of 6) and `non_finite` stayed
/// 0; now the frame is rejected as out of range, counted, bridged like a missing one, and the
/// six walks are found, at the model's rate and through the resampler.
#[test]
fn one_frame_of_huge_values_is_rejected_and_the_walks_go_on() {
    for fps in [30.0, 120.0] {
        let clean = walks(&six_loops(fps, None)).len();
        let n = (215.0 * fps / 30.0) as usize;
        let events = six_loops(fps, Some((3 * n + n / 2, 1e33)));
        let c = of(&events, "counters", "p")[0];
        assert_eq!(clean, 6, "{fps} fps: one walk a loop");
        assert_eq!(
            walks(&events).len(),
            clean,
            "{fps} fps: as many walks as without it"
        );
        assert_eq!(count(c, "out_of_range"), 1, "{fps} fps: {c}");
        assert_eq!(count(c, "bridged"), 1, "{fps} fps: {c}");
    }
}

/// The segmenter alone, over six loops of the walk with every channel of the frame half-way
/// through at `value` (`limits` its bounds): the walks found (start and end frames), the frame
/// changed, and the counters.
fn six_loops_offline(
    value: f64,
    limits: motif::transforms::bounds::ValueLimits,
) -> (Vec<(u64, u64)>, u64, motif::segment::InputCounts) {
    use motif::segment::{Event, Segmenter, SegmenterConfig};
    let root = common::repo();
    let model = motif::recognizer::Recognizer::load(&root.join("models/default.motif")).unwrap();
    let clip = Clip::read(root.join(WALK)).unwrap();
    let maps = motif::skeleton::canonical::CanonicalMaps::builtin();
    let mut segmenter = Segmenter::new(&model, &clip.skeleton, &maps, SegmenterConfig::default())
        .unwrap()
        .with_value_limits(limits);
    let mut walks = Vec::new();
    let mut on_event = |s: &Segmenter, e: Event| {
        if let Event::Segment(g) = e
            && s.action_name(g.action) == "walk"
        {
            walks.push((g.start_frame, g.end_frame));
        }
    };
    let n = clip.motion.len();
    for i in 0..6 * n {
        let mut frame = clip.motion.frame(i % n).to_vec();
        if i == 3 * n + n / 2 {
            frame.fill(value);
        }
        segmenter.process(&frame, &mut on_event);
    }
    segmenter.flush(&mut on_event);
    (walks, (3 * n + n / 2) as u64, segmenter.input_counts())
}

/// The decoder never stays poisoned: a frame whose features would overflow the emissions (let
/// through by bounds set beyond any body) resets the stage, counted, and the walks after it
/// are found (each loop after the frame's gives one, the last reaching the stream's end);
/// under the default bounds the same frame is dropped as out of range, nothing reset.
#[test]
fn an_observation_the_decoder_cannot_score_resets_it_and_the_walks_go_on() {
    use motif::transforms::bounds::ValueLimits;
    let open = ValueLimits {
        max_angle_deg: f64::MAX,
        max_position: f64::MAX,
    };
    let n = Clip::read(common::repo().join(WALK)).unwrap().motion.len() as u64;
    for (limits, resets, out_of_range) in [(open, 1, 0), (ValueLimits::default(), 0, 1)] {
        let (walks, at, counts) = six_loops_offline(1e300, limits);
        assert_eq!(
            (counts.decoder_resets, counts.out_of_range),
            (resets, out_of_range),
            "{counts:?}"
        );
        let after = walks.iter().filter(|w| w.0 > at).count();
        assert!(after >= 2, "the two loops after the frame's: {walks:?}");
        let last = walks.last().map_or(0, |w| w.1);
        assert!(last + 30 >= 6 * n, "a walk to the end: {walks:?}");
    }
}
