//! Decisions read scores run online over the segment's frames: the same segments, scores and
//! styles to the bit as scoring each segment at once, with the work off the deciding frame.

use motif::clip::Clip;
use motif::recognizer::Recognizer;
use motif::segment::{Event, Segmenter, SegmenterConfig};
use motif::skeleton::canonical::CanonicalMaps;
use motif::transforms::resample;

/// Every event of `segmenter` over `frames`, with each segment's action and style scores.
fn run(segmenter: &mut Segmenter, frames: &[Vec<f64>]) -> Vec<(Event, Vec<f64>, Vec<f64>)> {
    let mut out = Vec::new();
    for frame in frames {
        segmenter.process(frame, |s, e| {
            let (scores, styles) = match e {
                Event::Segment(seg) => (
                    s.segment_scores().to_vec(),
                    s.style_scores(seg.action).to_vec(),
                ),
                _ => (Vec::new(), Vec::new()),
            };
            out.push((e, scores, styles));
        });
    }
    segmenter.flush(|s, e| {
        if let Event::Segment(seg) = e {
            let styles = s.style_scores(seg.action).to_vec();
            out.push((e, s.segment_scores().to_vec(), styles));
        }
    });
    out
}

#[test]
fn online_decisions_give_the_same_segments_and_scores_as_scoring_at_once() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let clip = Clip::read(root.join("replay/sessions/walk-run-dash-walk.bvh.gz")).unwrap();
    let model = Recognizer::load(&root.join("models/default.motif")).unwrap();
    let motion = resample::resample(&clip.skeleton, &clip.motion, model.preprocess.fps).unwrap();
    // The session three times over, so later decisions follow earlier ones on one stream.
    let frames: Vec<Vec<f64>> = (0..3)
        .flat_map(|_| motion.frames().map(<[f64]>::to_vec))
        .collect();
    let maps = CanonicalMaps::builtin();
    let config = SegmenterConfig::default();
    let mut online = Segmenter::new(&model, &clip.skeleton, &maps, config).unwrap();
    let mut at_once = Segmenter::new(&model, &clip.skeleton, &maps, config)
        .unwrap()
        .scoring_at_once();
    let a = run(&mut online, &frames);
    let b = run(&mut at_once, &frames);
    let segments = a
        .iter()
        .filter(|(e, ..)| matches!(e, Event::Segment(_)))
        .count();
    // Walk, run, walk each time; a walk that ends one session runs on into the next.
    assert!(segments >= 7, "{segments} segments in three sessions");
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.0, y.0);
        // Bit for bit (`==` on f64 would let -0.0 and 0.0 pass as one).
        let bits = |v: &[f64]| v.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&x.1), bits(&y.1), "action scores at {:?}", x.0);
        assert_eq!(bits(&x.2), bits(&y.2), "style scores at {:?}", x.0);
    }
    // Every decision of the session read the online scores; none scored at once.
    assert_eq!(online.decisions(), (segments as u64, 0));
    assert_eq!(at_once.decisions(), (0, segments as u64));
}

#[test]
fn decisions_are_the_same_when_the_online_scores_run_in_spare_time() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let clip = Clip::read(root.join("replay/sessions/walk-run-dash-walk.bvh.gz")).unwrap();
    let model = Recognizer::load(&root.join("models/default.motif")).unwrap();
    let motion = resample::resample(&clip.skeleton, &clip.motion, model.preprocess.fps).unwrap();
    let frames: Vec<Vec<f64>> = (0..2)
        .flat_map(|_| motion.frames().map(<[f64]>::to_vec))
        .collect();
    let maps = CanonicalMaps::builtin();
    let config = SegmenterConfig::default();
    let mut plain = Segmenter::new(&model, &clip.skeleton, &maps, config).unwrap();
    let expected = run(&mut plain, &frames);
    // As a 120 fps stream into the 30 fps model calls it: three spare frames after each one.
    let mut spared = Segmenter::new(&model, &clip.skeleton, &maps, config).unwrap();
    let mut got = Vec::new();
    for frame in &frames {
        spared.process(frame, |s, e| {
            let scores = match e {
                Event::Segment(seg) => (
                    s.segment_scores().to_vec(),
                    s.style_scores(seg.action).to_vec(),
                ),
                _ => (Vec::new(), Vec::new()),
            };
            got.push((e, scores.0, scores.1));
        });
        (0..3).for_each(|_| spared.spare());
    }
    spared.flush(|s, e| {
        if let Event::Segment(seg) = e {
            let styles = s.style_scores(seg.action).to_vec();
            got.push((e, s.segment_scores().to_vec(), styles));
        }
    });
    let bits = |v: &[f64]| v.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
    assert_eq!(got.len(), expected.len());
    for (x, y) in got.iter().zip(&expected) {
        assert_eq!(x.0, y.0);
        assert_eq!(bits(&x.1), bits(&y.1), "action scores at {:?}", x.0);
        assert_eq!(bits(&x.2), bits(&y.2), "style scores at {:?}", x.0);
    }
    let segments = got
        .iter()
        .filter(|(e, ..)| matches!(e, Event::Segment(_)))
        .count() as u64;
    assert!(segments >= 5, "{segments} segments in two sessions");
    assert_eq!(spared.decisions(), (segments, 0));
}
