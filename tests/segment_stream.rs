//! Online segmentation on composed streams of held-out Bandai clips: distractor, action,
//! distractor, action, distractor (10 streams), joined with the root path continued. A hit
//! needs the right label and must cover at least half of the true piece; the test prints
//! start and end errors, extra segments and decision latency.

mod common;

use std::path::PathBuf;

use motif::clip::Clip;
use motif::eval::streams;
use motif::frame::Motion;
use motif::recognizer::{Recognizer, UNFAMILIAR};
use motif::segment::{Event, Segment, Segmenter, SegmenterConfig};
use motif::skeleton::canonical::CanonicalMaps;
use motif::transforms::resample;

fn find(data: &std::path::Path, name: &str) -> PathBuf {
    let path = data
        .join("Bandai-Namco-Research-Motiondataset-2/data")
        .join(name);
    if path.is_file() {
        path
    } else {
        data.join("Bandai-Namco-Research-Motiondataset-1/data")
            .join(name)
    }
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
}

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

/// 10 streams of held-out clips (distractor, action, distractor, action, distractor), with
/// their clip names and skeleton; `offset` (0 or 1) picks which clips.
fn held_out_streams(
    model: &Recognizer,
    offset: usize,
) -> Option<Vec<([String; 5], Clip, streams::Stream)>> {
    let data = common::shared_data()?;
    let data = data.join("bandai-namco-research-motiondataset/dataset");
    let maps = CanonicalMaps::builtin();
    let held = |list: &[String]| {
        list.iter()
            .filter(|f| f.starts_with("dataset-2_"))
            .cloned()
            .collect::<Vec<_>>()
    };
    let (actions, distractors) = (
        held(&model.info.validation_files),
        held(&model.info.validation_distractors),
    );
    assert!(actions.len() >= 20 && distractors.len() >= 30);
    let mut out = Vec::new();
    for i in 0..10 {
        // 20 action clips spread evenly over the sorted held-out list (every style, both actions).
        let pick = |k: usize| {
            &actions[(k * actions.len() / 20 + offset * actions.len() / 40) % actions.len()]
        };
        let a = [pick(2 * i), pick(2 * i + 1)];
        let d = |k: usize| &distractors[(3 * i + k + 30 * offset) % distractors.len()];
        let names = [d(0), a[0], d(1), a[1], d(2)].map(|n| n.to_string());
        let clips: Vec<Clip> = names
            .iter()
            .map(|n| Clip::read(find(&data, n)).unwrap())
            .collect();
        let refs: Vec<&Clip> = clips.iter().collect();
        let map = maps.resolve(&clips[0].skeleton).unwrap();
        let stream = streams::join(&refs, &map);
        out.push((names, clips[0].clone(), stream));
    }
    Some(out)
}

/// Runs the online stage over `motion` (at the model's rate): its segments and action names.
fn segment(model: &Recognizer, template: &Clip, motion: &Motion) -> Vec<(Segment, String)> {
    let maps = CanonicalMaps::builtin();
    let mut segmenter =
        Segmenter::new(model, &template.skeleton, &maps, SegmenterConfig::default()).unwrap();
    let mut segments: Vec<(Segment, String)> = Vec::new();
    let mut on_event = |s: &Segmenter, e: Event| {
        if let Event::Segment(seg) = e {
            segments.push((seg, s.action_name(seg.action).to_string()));
        }
    };
    for frame in motion.frames() {
        segmenter.process(frame, &mut on_event);
    }
    segmenter.flush(&mut on_event);
    segments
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

/// How the segments of the 20 streams compare with those of the same streams changed (made
/// 120 fps and brought back down, or jittered).
struct Comparison {
    streams: usize,
    same_count: usize,
    boundaries: usize,
    within: usize,
    moves: Vec<u64>,
    /// Segments of the changed streams, and how many of them have a style familiarity below
    /// the line.
    changed_segments: usize,
    unfamiliar_styles: usize,
}

/// The 20 held-out streams of `held_out_streams` (both offsets), or `None` without the data.
fn all_held_out_streams(model: &Recognizer) -> Option<Vec<([String; 5], Clip, streams::Stream)>> {
    let mut list = held_out_streams(model, 0)?;
    list.extend(held_out_streams(model, 1)?);
    Some(list)
}

/// The streams at 30 fps against the same streams made 120 fps by `up` and brought back down by
/// `motif segment`'s resampler.
fn compare_rates(
    model: &Recognizer,
    list: &[([String; 5], Clip, streams::Stream)],
    up: impl Fn(&Clip, &Motion) -> Motion,
) -> Comparison {
    compare(model, list, |_, clip, motion| {
        resample::resample(&clip.skeleton, &up(clip, motion), 30.0).unwrap()
    })
}

/// The streams against the same streams changed by `change` (given the stream's index), by the
/// segments the online stage finds in each.
fn compare(
    model: &Recognizer,
    list: &[([String; 5], Clip, streams::Stream)],
    change: impl Fn(usize, &Clip, &Motion) -> Motion,
) -> Comparison {
    let mut c = Comparison {
        streams: 0,
        same_count: 0,
        boundaries: 0,
        within: 0,
        moves: Vec::new(),
        changed_segments: 0,
        unfamiliar_styles: 0,
    };
    let span = |v: Vec<(Segment, String)>| -> Vec<(String, u64, u64)> {
        v.into_iter()
            .map(|(s, n)| (n, s.start_frame, s.end_frame))
            .collect()
    };
    for (i, (names, template, stream)) in list.iter().enumerate() {
        let changed = change(i, template, &stream.motion);
        let a = span(segment(model, template, &stream.motion));
        let found = segment(model, template, &changed);
        c.changed_segments += found.len();
        c.unfamiliar_styles += found
            .iter()
            .filter(|(s, _)| s.style_familiarity.is_some_and(|f| f < UNFAMILIAR))
            .count();
        let b = span(found);
        c.streams += 1;
        if a.len() != b.len() {
            println!("{names:?}: {a:?} as it is, {b:?} changed");
            continue;
        }
        c.same_count += 1;
        for ((na, sa, ea), (nb, sb, eb)) in a.iter().zip(&b) {
            assert_eq!(na, nb, "{names:?}");
            c.boundaries += 2;
            for m in [sa.abs_diff(*sb), ea.abs_diff(*eb)] {
                if m <= 1 {
                    c.within += 1;
                } else {
                    c.moves.push(m);
                }
            }
        }
    }
    println!(
        "{}/{} streams give as many segments; {}/{} boundaries within one frame; the others \
         move {:?} frames; {} of the changed streams' {} segments have a style unlike its \
         training clips",
        c.same_count,
        c.streams,
        c.within,
        c.boundaries,
        c.moves,
        c.unfamiliar_styles,
        c.changed_segments
    );
    c
}

/// Issue 5: the same clip at 30 fps and resampled to 120 fps gives the same segments, within one
/// frame at 30 fps, on the 20 held-out streams above. The 120 fps version is the band-limited
/// one (the 30 fps clip's own content, nothing damped, nothing added); `motif segment` brings it
/// back down to the model's 30 fps. Made with linear interpolation instead, which damps the
/// 10–15 Hz band the segmenter is sensitive to, three boundaries move 2–11 frames and one run
/// splits in two; that weaker case is guarded too (docs/RESULTS.md, "30 and 120 fps").
#[test]
fn held_out_streams_at_120_fps_give_the_same_segments() {
    let model = Recognizer::load(&common::repo().join("models/default.motif")).unwrap();
    let Some(list) = all_held_out_streams(&model) else {
        return;
    };
    let band_limited = compare_rates(&model, &list, |clip, motion| {
        motif::transforms::band_limited::resample(&clip.skeleton, motion, 120.0, 1.0).unwrap()
    });
    assert_eq!(band_limited.same_count, band_limited.streams);
    assert_eq!(band_limited.within, band_limited.boundaries);
    let linear = compare_rates(&model, &list, |clip, motion| {
        resample::resample(&clip.skeleton, motion, 120.0).unwrap()
    });
    // docs/RESULTS.md: the shipped model, linear (slerp): 19/20 streams, 74/76 boundaries.
    let what = "linear 120 fps streams";
    common::figures::share(what, linear.same_count, linear.streams, "19/20");
    common::figures::share(what, linear.within, linear.boundaries, "74/76");
}

/// The same, live: each held-out stream band-limited to 120 fps and sent frame by frame
/// through a performer's pipeline (the causal resampler, then the segmenter) gives as many
/// segments as at 30 fps, in the input's 120 fps frame numbers corrected for the anti-alias
/// filter's delay. Measured: 78 of 80 boundaries within one frame at 30 fps, two runs' boundaries
/// 2 frames early (the causal filter's phase is not linear; docs/RESULTS.md, "30 and 120 fps").
#[test]
fn held_out_streams_at_120_fps_through_the_live_pipeline_give_the_same_segments() {
    use motif::pipeline::input::Rate;
    use motif::pipeline::{Output, Pipeline, event::Event, input::Input};
    let model = std::sync::Arc::new(
        Recognizer::load(&common::repo().join("models/default.motif")).unwrap(),
    );
    let Some(list) = all_held_out_streams(&model) else {
        return;
    };
    let (mut boundaries, mut within, mut moves) = (0, 0, Vec::new());
    for (names, template, stream) in &list {
        let at120 = motif::transforms::band_limited::resample(
            &template.skeleton,
            &stream.motion,
            120.0,
            1.0,
        )
        .unwrap();
        let mut pipeline = Pipeline::new(
            "p",
            model.clone(),
            template.skeleton.clone(),
            Rate::Fixed(120.0),
            SegmenterConfig::default(),
            CanonicalMaps::builtin(),
        )
        .unwrap();
        let mut live = Vec::new();
        let mut outputs = Vec::new();
        let mut keep = |outputs: &mut Vec<Output>| {
            for output in outputs.drain(..) {
                if let Output::Event(Event::Segment(s)) = output {
                    let action = s.classes.actions[s.action].to_string();
                    live.push((action, s.start_frame, s.end_frame));
                }
            }
        };
        for (i, frame) in at120.frames().enumerate() {
            let input = Input {
                number: i as u64,
                values: frame.to_vec(),
                capture_time: None,
                arrival: i as f64 / 120.0,
            };
            pipeline.process(&input, &mut outputs);
            keep(&mut outputs);
        }
        pipeline.finish(0, &mut outputs);
        keep(&mut outputs);
        let at30: Vec<(String, u64, u64)> = segment(&model, template, &stream.motion)
            .into_iter()
            .map(|(s, n)| (n, s.start_frame, s.end_frame))
            .collect();
        assert_eq!(
            at30.len(),
            live.len(),
            "{names:?}: {at30:?} at 30 fps, {live:?} live"
        );
        for ((na, sa, ea), (nb, sb, eb)) in at30.iter().zip(&live) {
            assert_eq!(na, nb, "{names:?}");
            boundaries += 2;
            // In 30 fps frames: |120 fps frame / 4 - 30 fps frame|.
            for m in [
                (*sb as f64 / 4.0 - *sa as f64).abs(),
                (*eb as f64 / 4.0 - *ea as f64).abs(),
            ] {
                if m <= 1.0 {
                    within += 1;
                } else {
                    moves.push((
                        names[1].clone(),
                        names[3].clone(),
                        na.clone(),
                        *sa,
                        *ea,
                        *sb,
                        *eb,
                    ));
                }
            }
        }
    }
    println!(
        "live at 120 fps: {within}/{boundaries} boundaries within one frame at 30 fps; others {moves:?}"
    );
    common::figures::share(
        "live 120 fps streams, boundaries",
        within,
        boundaries,
        "78/80",
    );
}

/// Three takes of the shipped tired run joined: three run segments, each at its piece's frames.
/// Once a segment is decided the decoder is held to it (`Decoder::commit`); before, the best path
/// later switched to one running straight through the first decided end, and the second and
/// third runs were never reported.
#[test]
fn the_same_action_three_times_in_a_row_gives_three_segments() {
    let model = Recognizer::load(&common::repo().join("models/default.motif")).unwrap();
    let clip =
        Clip::read(common::repo().join("replay/bandai/dataset-1_run_tired_001.bvh.gz")).unwrap();
    let maps = CanonicalMaps::builtin();
    let map = maps.resolve(&clip.skeleton).unwrap();
    let stream = streams::join(&[&clip, &clip, &clip], &map);
    let segments = segment(&model, &clip, &stream.motion);
    let got: Vec<(String, u64, u64)> = segments
        .iter()
        .map(|(s, n)| (n.clone(), s.start_frame, s.end_frame))
        .collect();
    assert_eq!(got.len(), 3, "{got:?}; pieces {:?}", stream.pieces);
    for ((action, start, end), (first, last)) in got.iter().zip(&stream.pieces) {
        assert_eq!(action, "run");
        assert!(
            start.abs_diff(*first) <= 1 && end.abs_diff(*last) <= 1,
            "{got:?}; pieces {:?}",
            stream.pieces
        );
    }
}

/// Capture jitter: the 20 held-out streams with 0.2° (and 0.2 cm on the hips) of white jitter
/// on every moving channel give the same segments as the clean streams, within one frame, and
/// none of their 40 styles is flagged unfamiliar; with 0.4 of jitter, 69/80 boundaries and
/// 12 unfamiliar (each figure as `docs/RESULTS.md` states it). The
/// default model widens its Gaussians by that jitter's velocity variance (`model.jitter`);
/// trained without it, the same jitter left 16 of the 20 streams with no segment (a few columns
/// vary by only 2–4 deg/s over the cleaned training takes, while 0.2° of jitter gives a velocity
/// column 8.5 deg/s; docs/RESULTS.md, "Capture jitter").
#[test]
fn held_out_streams_with_capture_jitter_give_the_same_segments() {
    let model = Recognizer::load(&common::repo().join("models/default.motif")).unwrap();
    let Some(list) = all_held_out_streams(&model) else {
        return;
    };
    // docs/RESULTS.md, "Capture jitter": streams with as many segments, boundaries within a
    // frame, styles flagged unfamiliar, at each jitter.
    for (sigma, within, unfamiliar) in [(0.1, "79/80", 0), (0.2, "78/80", 0), (0.4, "69/80", 12)] {
        println!("jitter {sigma}:");
        let c = compare(&model, &list, |i, _, motion| {
            common::jittered(motion, sigma, i as u64)
        });
        let what = format!("jitter {sigma}");
        common::figures::share(&what, c.same_count, c.streams, "20/20");
        common::figures::share(&what, c.within, c.boundaries, within);
        assert_eq!(c.unfamiliar_styles, unfamiliar, "{what}: unfamiliar styles");
        if sigma <= 0.2 {
            assert_eq!(c.same_count, c.streams, "jitter {sigma}");
            // The jitter the model is built for does not make the styles look unfamiliar (its
            // training scores are measured through it; docs/RESULTS.md, "Familiarity").
            assert!(
                c.unfamiliar_styles * 20 <= c.changed_segments,
                "jitter {sigma}: {} of {} styles unfamiliar",
                c.unfamiliar_styles,
                c.changed_segments
            );
            assert!(
                c.within * 100 >= c.boundaries * 95,
                "jitter {sigma}: {}/{}",
                c.within,
                c.boundaries
            );
        }
    }
}

/// `motif eval segment` on the shared data: the Table 7.3 layout, and the default model's row of
/// `docs/RESULTS.md` ("`motif eval segment`"): 82/82 detected, start / end errors 0.52 / 0.55
/// frames (within 0.005, the page's rounding), median latency 0.30 s, 0 false segments in 23.4
/// min of distractors, 0 extra segments, every clip's onset announced a median 0.33 s after
/// its start and 2 false onsets. These meet issue 5's targets (detection ≥ 95%, errors below the
/// thesis's 1.97 / 1.61, latency < 0.5 s, ≤ 1 false segment per 5 min).
#[test]
fn eval_segment_prints_the_table_and_its_figures_are_as_documented() {
    let Some(data) = common::shared_data() else {
        return;
    };
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_motif"))
        .args([
            "eval",
            "segment",
            "--model",
            "models/default.motif",
            "--json",
            "--data",
        ])
        .arg(data.join("bandai-namco-research-motiondataset"))
        .current_dir(common::repo())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let trials = report["trials"].as_array().unwrap();
    let hits: Vec<&serde_json::Value> = trials.iter().filter(|t| t["detected"] == true).collect();
    common::figures::share("eval segment, detected", hits.len(), trials.len(), "82/82");
    let minutes = report["distractor_minutes"].as_f64().unwrap();
    common::figures::value("eval segment, distractor minutes", minutes, "23.4", 0.05);
    let count = |key: &str| report[key].as_u64().unwrap();
    assert_eq!(count("false_segments"), 0, "false segments");
    let figures = common::figures::segmentation(&report);
    assert_eq!(figures.extra, 0, "extra segments in the padded streams");
    common::figures::value(
        "eval segment, start error",
        figures.start_error,
        "0.52",
        0.005,
    );
    common::figures::value("eval segment, end error", figures.end_error, "0.55", 0.005);
    let mut latencies: Vec<f64> = hits
        .iter()
        .map(|t| t["latency_s"].as_f64().unwrap())
        .collect();
    common::figures::value(
        "eval segment, median latency (s)",
        median(&mut latencies),
        "0.30",
        0.005,
    );
    // Onsets: announced for every clip, soon after it starts, and rarely among distractors.
    let mut onsets: Vec<f64> = trials
        .iter()
        .filter_map(|t| t["onset_latency_s"].as_f64())
        .collect();
    assert_eq!(onsets.len(), trials.len(), "clips with an onset");
    common::figures::value(
        "eval segment, median onset latency (s)",
        median(&mut onsets),
        "0.33",
        0.005,
    );
    assert_eq!(
        count("false_onsets"),
        2,
        "false onsets among the distractors"
    );
    common::figures::stated_phrase("the distractor-only streams get 2 onsets in 23.4 min");
    let text = std::process::Command::new(env!("CARGO_BIN_EXE_motif"))
        .args([
            "eval",
            "segment",
            "--model",
            "models/default.motif",
            "--data",
        ])
        .arg(data.join("bandai-namco-research-motiondataset"))
        .current_dir(common::repo())
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&text.stdout);
    println!("{text}");
    assert!(text.contains("start") && text.contains("walk") && text.contains("run"));
}

/// `likelihoods` events come at the configured rate, sum to 1, lead with the action under way,
/// and their phase stays in 0..1.
#[test]
fn likelihood_events_come_at_their_rate_and_are_normalised() {
    let root = common::repo();
    let model = Recognizer::load(&root.join("models/default.motif")).unwrap();
    let clip = Clip::read(root.join("replay/bandai/dataset-2_walk_masculine_002.bvh.gz")).unwrap();
    let config = SegmenterConfig {
        likelihood_every: 10,
        ..SegmenterConfig::default()
    };
    let mut segmenter =
        Segmenter::new(&model, &clip.skeleton, &CanonicalMaps::builtin(), config).unwrap();
    let mut seen = Vec::new();
    for frame in clip.motion.frames() {
        segmenter.process(frame, |s, e| {
            if let Event::Likelihoods {
                frame,
                leader,
                phase,
            } = e
            {
                let sum: f64 = s.likelihoods().iter().sum();
                assert!((sum - 1.0).abs() < 1e-9 && (0.0..=1.0).contains(&phase));
                seen.push((frame, s.action_name(leader).to_string()));
            }
        });
    }
    assert_eq!(seen.len(), clip.motion.len() / 10);
    assert!(seen.iter().all(|(f, _)| (f + 1) % 10 == 0));
    let walking = seen.iter().filter(|(_, leader)| leader == "walk").count();
    assert!(walking * 10 >= seen.len() * 8, "{seen:?}");
}

/// Checks that every onset in `events` is settled, before the next onset and by the stream's
/// end, by its own segment or by a `cancel` naming it, and that nothing else is cancelled.
/// Returns the number of onsets and of cancels.
fn onsets_are_settled(label: &str, events: &[serde_json::Value]) -> (usize, usize) {
    let mut open: Option<&serde_json::Value> = None;
    let (mut onsets, mut cancels) = (0, 0);
    let key = |e: &serde_json::Value| (e["action"].clone(), e["start_frame"].as_u64().unwrap());
    for e in events {
        match e["event"].as_str().unwrap() {
            "onset" => {
                assert!(open.is_none(), "{label}: {e} while {open:?} is unsettled");
                open = Some(e);
                onsets += 1;
            }
            "cancel" => {
                let onset = open
                    .take()
                    .unwrap_or_else(|| panic!("{label}: {e} of nothing"));
                assert_eq!(key(onset), key(e), "{label}");
                assert!(e["frame"].as_u64() >= onset["frame"].as_u64());
                cancels += 1;
            }
            "segment" => {
                if let Some(onset) = open {
                    let (start, end) = (e["start_frame"].as_u64(), e["end_frame"].as_u64());
                    if e["action"] == onset["action"]
                        && start <= onset["frame"].as_u64()
                        && end >= onset["start_frame"].as_u64()
                    {
                        open = None;
                    } else {
                        assert!(
                            end < onset["start_frame"].as_u64(),
                            "{label}: {e} passes {onset} without settling it"
                        );
                    }
                }
            }
            _ => {}
        }
    }
    assert!(open.is_none(), "{label}: {open:?} is never settled");
    (onsets, cancels)
}

/// `cancel`: an onset that the segmenter gives up is cancelled, so a subscriber never waits
/// for a segment that will not come. On the shipped tired run (whose first second the
/// segmenter takes for a run, then a walk, then a run from a later start, before it settles
/// on one run over the whole clip) and, with the data, on every dataset-1 clip.
#[test]
fn every_onset_is_settled_by_its_segment_or_a_cancel() {
    let tired = "replay/bandai/dataset-1_run_tired_001.bvh.gz";
    let events = common::motif_json_lines(&[
        "segment",
        "--model",
        "models/default.motif",
        "--json",
        tired,
    ]);
    let (onsets, cancels) = onsets_are_settled(tired, &events);
    assert_eq!((onsets, cancels), (2, 1), "{events:?}");
    let segments: Vec<_> = events.iter().filter(|e| e["event"] == "segment").collect();
    assert_eq!(segments.len(), 1, "{events:?}");
    assert_eq!(
        (&segments[0]["action"], &segments[0]["start_frame"]),
        (&serde_json::json!("run"), &serde_json::json!(0))
    );
    let Some(data) = common::shared_data() else {
        println!("skipped the dataset-1 clips: ../shared/data is not there");
        return;
    };
    let dir = data.join(
        "bandai-namco-research-motiondataset/dataset/Bandai-Namco-Research-Motiondataset-1/data",
    );
    let (mut onsets, mut cancels, mut files) = (0, 0, 0);
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.to_string_lossy().ends_with(".bvh.gz"))
        .collect();
    paths.sort();
    let model = Recognizer::load(&common::repo().join("models/default.motif")).unwrap();
    let maps = CanonicalMaps::builtin();
    for path in paths {
        let clip = Clip::read(&path).unwrap();
        let events =
            motif::pipeline::naming::clip_events(&model, &clip, &maps, SegmenterConfig::default())
                .unwrap();
        let (o, c) = onsets_are_settled(&path.display().to_string(), &events);
        onsets += o;
        cancels += c;
        files += 1;
    }
    println!("{files} dataset-1 clips: {onsets} onsets, {cancels} cancelled");
    assert_eq!(files, 156, "dataset-1 clips");
    // docs/RESULTS.md, "Onsets that do not become segments".
    assert_eq!(
        (onsets, cancels),
        (97, 27),
        "onsets and cancels over dataset-1"
    );
    common::figures::stated_phrase("97 onsets, of which 27 were cancelled");
}
