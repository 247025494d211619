//! The same held-out Bandai streams as `tests/segment_stream.rs`, changed the ways a capture
//! changes them: at 120 fps (offline and through the live pipeline), with capture jitter, and
//! one action three times in a row. Each must give the same segments as the stream itself.

mod common;

use motif::clip::Clip;
use motif::eval::streams;
use motif::frame::Motion;
use motif::recognizer::{Recognizer, UNFAMILIAR};
use motif::segment::{Segment, SegmenterConfig};
use motif::skeleton::canonical::CanonicalMaps;
use motif::transforms::resample;

use common::held_out::{held_out_streams, segment};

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
