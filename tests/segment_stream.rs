//! Online segmentation on composed streams of held-out Bandai clips: distractor, action,
//! distractor, action, distractor (10 streams), joined with the root path continued. A hit
//! needs the right label and must cover at least half of the true piece; the test prints
//! start and end errors, extra segments and decision latency. The same streams changed (at
//! 120 fps, jittered) are `tests/segment_compare.rs`; the events beside the segments,
//! `tests/segment_events.rs`.

mod common;

use motif::clip::Clip;
use motif::eval::streams;
use motif::recognizer::Recognizer;
use motif::segment::{Event, Segment, Segmenter, SegmenterConfig};
use motif::skeleton::canonical::CanonicalMaps;

use common::held_out::{held_out_streams, segment};
use common::median;

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

/// What a set of streams gave.
struct Tally {
    found: usize,
    total: usize,
    starts: Vec<f64>,
    ends: Vec<f64>,
    extra: usize,
    latencies: Vec<f64>,
}

/// Segments 10 streams of held-out clips; `offset` (0 or 1) picks which clips.
fn run_streams(offset: usize) -> Option<Tally> {
    let model = Recognizer::load(&common::repo().join("models/default.motif")).unwrap();
    let (mut found, mut total, mut extra) = (0, 0, 0);
    let (mut starts, mut ends, mut latencies) = (Vec::new(), Vec::new(), Vec::new());
    for (i, (names, template, stream)) in held_out_streams(&model, offset)?.into_iter().enumerate()
    {
        let segments = segment(&model, &template, &stream.motion);
        for (piece, name) in [(1, &names[1]), (3, &names[3])] {
            total += 1;
            let (first, last) = stream.pieces[piece];
            let truth = if name.contains("_walk_") {
                "walk"
            } else {
                "run"
            };
            let overlap =
                |s: &Segment| (s.end_frame.min(last) + 1).saturating_sub(s.start_frame.max(first));
            let hit = segments
                .iter()
                .filter(|(s, a)| a == truth && 2 * overlap(s) > last - first)
                .max_by_key(|(s, _)| overlap(s));
            if let Some((s, _)) = hit {
                found += 1;
                starts.push((s.start_frame as f64 - first as f64).abs());
                ends.push((s.end_frame as f64 - last as f64).abs());
                latencies.push((s.decided_frame as f64 - s.end_frame as f64) / 30.0);
            }
        }
        extra += segments.len().saturating_sub(2);
        let got: Vec<_> = segments
            .iter()
            .map(|(s, a)| (a.clone(), s.start_frame, s.end_frame))
            .collect();
        println!(
            "stream {i}: {got:?}; truth {:?} {:?}",
            (&names[1], stream.pieces[1]),
            (&names[3], stream.pieces[3])
        );
    }
    Some(Tally {
        found,
        total,
        starts,
        ends,
        extra,
        latencies,
    })
}

/// Streams of held-out clips, each set's row of `docs/RESULTS.md` ("Streams of the held-out
/// clips"): detected and extra segments exactly, mean errors within 0.005 frames (the page's
/// rounding), medians and the median latency as written. Both are below issue 5's (the thesis
/// HMM's) 1.97 / 1.61 frames.
#[test]
fn streams_of_held_out_clips_are_segmented_at_the_documented_frames() {
    // Set 0 chose the default penalties; set 1 (other held-out clips) is the check.
    for (offset, label, start, end) in [
        (0, "tuning set", "0.40", "0.25"),
        (1, "check set", "0.75", "0.00"),
    ] {
        let Some(Tally {
            found,
            total,
            mut starts,
            mut ends,
            extra,
            mut latencies,
        }) = run_streams(offset)
        else {
            return;
        };
        println!(
            "{label}: detected {found}/{total}; start error mean {:.2} / median {:.1} frames; end error mean {:.2} / \
             median {:.1}; {extra} extra segments; median latency {:.2} s",
            mean(&starts),
            median(&mut starts),
            mean(&ends),
            median(&mut ends),
            median(&mut latencies)
        );
        let what = format!("held-out streams, {label}");
        common::figures::share(&format!("{what}, detected"), found, total, "20/20");
        common::figures::value(&format!("{what}, start error"), mean(&starts), start, 0.005);
        common::figures::value(&format!("{what}, end error"), mean(&ends), end, 0.005);
        assert_eq!(median(&mut starts), 0.0, "{what}: median start error");
        assert_eq!(median(&mut ends), 0.0, "{what}: median end error");
        assert_eq!(extra, 0, "{what}: extra segments");
        let latency = median(&mut latencies);
        assert!(
            (latency - 0.30).abs() <= 0.005,
            "{what}: median latency {latency}"
        );
    }
}

/// NaN, infinite, short and frozen frames: no panic, no NaN score, and each is counted.
#[test]
fn bad_frames_are_dropped_or_kept_and_counted() {
    let root = common::repo();
    let model = Recognizer::load(&root.join("models/default.motif")).unwrap();
    let clip = Clip::read(root.join("replay/bandai/dataset-2_walk_masculine_002.bvh.gz")).unwrap();
    let maps = CanonicalMaps::builtin();
    let mut segmenter =
        Segmenter::new(&model, &clip.skeleton, &maps, SegmenterConfig::default()).unwrap();
    let mut segments = Vec::new();
    let mut on_event = |_: &Segmenter, e: Event| {
        if let Event::Segment(s) = e {
            segments.push(s);
        }
    };
    for (t, frame) in clip.motion.frames().enumerate() {
        let mut bad = frame.to_vec();
        match t % 50 {
            10 => bad[7] = f64::NAN,
            20 => bad[3] = f64::INFINITY,
            30 => bad.truncate(5),
            _ => {}
        }
        segmenter.process(&bad, &mut on_event);
        if t % 50 == 40 {
            segmenter.process(frame, &mut on_event); // a frozen (repeated) frame
        }
    }
    segmenter.flush(&mut on_event);
    let counts = segmenter.input_counts();
    let per = clip.motion.len().div_ceil(50) as u64;
    assert!(
        counts.non_finite >= 2 * per - 2
            && counts.wrong_length >= per - 1
            && counts.repeated >= per - 1,
        "{counts:?}"
    );
    assert!(!segments.is_empty(), "the walk is still found");
    for s in &segments {
        assert!(s.confidence.is_finite() && s.style_confidence.is_none_or(f64::is_finite));
    }
    assert!(
        segmenter.segment_scores()[1..]
            .iter()
            .all(|v| v.is_finite())
    );
}

/// Runs the default model over numbered frames; returns (action, start, end) and the counts.
fn numbered(
    clip: &Clip,
    frames: impl IntoIterator<Item = u64>,
) -> (Vec<(String, u64, u64)>, motif::segment::InputCounts) {
    let model = Recognizer::load(&common::repo().join("models/default.motif")).unwrap();
    let maps = CanonicalMaps::builtin();
    let mut segmenter =
        Segmenter::new(&model, &clip.skeleton, &maps, SegmenterConfig::default()).unwrap();
    let mut segments = Vec::new();
    let mut on_event = |s: &Segmenter, e: Event| {
        if let Event::Segment(g) = e {
            segments.push((
                s.action_name(g.action).to_string(),
                g.start_frame,
                g.end_frame,
            ));
        }
    };
    for n in frames {
        segmenter.process_numbered(n, clip.motion.frame(n as usize), &mut on_event);
    }
    segmenter.flush(&mut on_event);
    (segments, segmenter.input_counts())
}

/// Missing frame numbers: short gaps are bridged (the same segments as the whole stream, within a
/// frame), late and duplicated frames are dropped, and a long gap ends the open segment and
/// restarts the stage; every count is right and frame numbers stay the input's.
#[test]
fn gaps_in_frame_numbers_are_bridged_or_restart_the_stage() {
    let clip =
        Clip::read(common::repo().join("replay/sessions/walk-run-dash-walk.bvh.gz")).unwrap();
    let n = clip.motion.len() as u64;
    let (clean, counts) = numbered(&clip, 0..n);
    assert_eq!(counts, Default::default());
    assert_eq!(clean.len(), 3, "{clean:?}");
    // Every 9th frame missing, one frame sent twice and one late.
    let mut order: Vec<u64> = (0..n).filter(|t| t % 9 != 4).collect();
    order.insert(100, order[99]);
    order.swap(300, 301);
    let (bridged, counts) = numbered(&clip, order.iter().copied());
    // Taken: each number above all before it; the rest up to the last is interpolated.
    let mut top = None;
    let taken = order
        .iter()
        .filter(|&&t| {
            let new = top.is_none_or(|m| t > m);
            top = top.max(Some(t));
            new
        })
        .count() as u64;
    assert_eq!(counts.out_of_order, 2, "{counts:?}");
    assert_eq!(counts.bridged, top.unwrap() + 1 - taken, "{counts:?}");
    assert_eq!(counts.gaps, 0);
    assert_eq!(bridged.len(), clean.len(), "{bridged:?} vs {clean:?}");
    for ((a, s, e), (b, s2, e2)) in clean.iter().zip(&bridged) {
        assert_eq!(a, b);
        assert!(
            s.abs_diff(*s2) <= 1 && e.abs_diff(*e2) <= 1,
            "{clean:?} vs {bridged:?}"
        );
    }
    // 1.3 s missing in the first walk: two walks, either side of the gap.
    let (cut, counts) = numbered(&clip, (0..n).filter(|t| !(70..110).contains(t)));
    assert_eq!((counts.gaps, counts.bridged), (1, 0), "{counts:?}");
    assert_eq!(cut.len(), 4, "{cut:?}");
    assert_eq!(cut[0].0, "walk");
    assert!(
        cut[0].2 < 70 && cut[1].0 == "walk" && cut[1].1 >= 110,
        "{cut:?}"
    );
    let last = cut.last().unwrap();
    assert!(last.2.abs_diff(clean[2].2) <= 1, "{cut:?}");
}

/// The same motion given at 30 fps and resampled to 120 fps (both as BVH files through
/// `motif segment`) gives the same segments, within one frame at 30 fps (issue 5). The 120 fps
/// file is made by the engine's own linear upsampler; going back down to 30 fps runs the
/// band-limited resampler, which changes the frames slightly.
#[test]
fn the_same_clip_at_30_and_120_fps_gives_the_same_segments() {
    let root = common::repo();
    let dir = tempfile::tempdir().unwrap();
    let maps = CanonicalMaps::builtin();
    let walk = Clip::read(root.join("replay/bandai/dataset-2_walk_masculine_002.bvh.gz")).unwrap();
    let run = Clip::read(root.join("replay/bandai/dataset-2_run_feminine_002.bvh.gz")).unwrap();
    let map = maps.resolve(&walk.skeleton).unwrap();
    let stream = streams::join(&[&walk, &run, &walk], &map);
    let at30 = dir.path().join("at30.bvh");
    let at120 = dir.path().join("at120.bvh");
    let exact = motif::codec::bvh::WriteOptions {
        precision: motif::codec::bvh::Precision::Exact,
    };
    let write = |path: &std::path::Path, motion: &motif::frame::Motion| {
        let text = motif::codec::bvh::to_string(&walk.skeleton, motion, &exact);
        std::fs::write(path, text).unwrap();
    };
    write(&at30, &stream.motion);
    write(
        &at120,
        &motif::transforms::resample::resample(&walk.skeleton, &stream.motion, 120.0).unwrap(),
    );
    let segments = |path: &std::path::Path| -> Vec<(String, f64, f64)> {
        let args = [
            "segment",
            "--model",
            "models/default.motif",
            "--json",
            path.to_str().unwrap(),
        ];
        common::motif_json_lines(&args)
            .into_iter()
            .filter(|v| v["event"] == "segment")
            .map(|v| {
                (
                    v["action"].as_str().unwrap().to_string(),
                    v["start_time"].as_f64().unwrap(),
                    v["end_time"].as_f64().unwrap(),
                )
            })
            .collect()
    };
    let (a, b) = (segments(&at30), segments(&at120));
    println!("30 fps: {a:?}\n120 fps: {b:?}");
    assert_eq!(a.len(), b.len());
    assert!(a.len() >= 3, "walk, run, walk");
    for ((na, sa, ea), (nb, sb, eb)) in a.iter().zip(&b) {
        assert_eq!(na, nb);
        assert!((sa - sb).abs() <= 1.0 / 30.0 + 1e-9, "start {sa} vs {sb}");
        assert!((ea - eb).abs() <= 1.0 / 30.0 + 1e-9, "end {ea} vs {eb}");
    }
}
