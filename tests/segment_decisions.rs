//! Decisions read scores run online over the segment's frames: the same segments, scores and
//! styles to the bit as scoring each segment at once, with the work off the deciding frame.

use motif::clip::Clip;
use motif::recognizer::Recognizer;
use motif::segment::{Event, Segmenter, SegmenterConfig};
use motif::skeleton::canonical::CanonicalMaps;
use motif::transforms::resample;

/// Every event of `segmenter` over `frames`, with each segment's action and style scores;
/// `spares` calls of [`Segmenter::spare`] after each frame (3: as a 120 fps stream into a 30
/// fps model calls it).
fn run(segmenter: &mut Segmenter, frames: &[Vec<f64>], spares: usize) -> Outcome {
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
        (0..spares).for_each(|_| segmenter.spare());
    }
    segmenter.flush(|s, e| {
        if let Event::Segment(seg) = e {
            let styles = s.style_scores(seg.action).to_vec();
            out.push((e, s.segment_scores().to_vec(), styles));
        }
    });
    out
}

/// The default model, the shipped session's clip, and its frames `times` over at the model's
/// rate.
fn session(times: usize) -> (Recognizer, Clip, Vec<Vec<f64>>) {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let clip = Clip::read(root.join("replay/sessions/walk-run-dash-walk.bvh.gz")).unwrap();
    let model = Recognizer::load(&root.join("models/default.motif")).unwrap();
    let motion = resample::resample(&clip.skeleton, &clip.motion, model.preprocess.fps).unwrap();
    let frames = (0..times)
        .flat_map(|_| motion.frames().map(<[f64]>::to_vec))
        .collect();
    (model, clip, frames)
}

fn segmenter(model: &Recognizer, clip: &Clip) -> Segmenter {
    let maps = CanonicalMaps::builtin();
    Segmenter::new(model, &clip.skeleton, &maps, SegmenterConfig::default()).unwrap()
}

type Outcome = Vec<(Event, Vec<f64>, Vec<f64>)>;

/// The same events, and each segment's scores bit for bit (`==` on f64 would let -0.0 and
/// 0.0 pass as one); returns the number of segments.
fn assert_same(a: &Outcome, b: &Outcome) -> u64 {
    assert_eq!(a.len(), b.len());
    let bits = |v: &[f64]| v.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
    for (x, y) in a.iter().zip(b) {
        assert_eq!(x.0, y.0);
        assert_eq!(bits(&x.1), bits(&y.1), "action scores at {:?}", x.0);
        assert_eq!(bits(&x.2), bits(&y.2), "style scores at {:?}", x.0);
    }
    a.iter()
        .filter(|(e, ..)| matches!(e, Event::Segment(_)))
        .count() as u64
}

#[test]
fn online_decisions_give_the_same_segments_and_scores_as_scoring_at_once() {
    // The session three times over, so later decisions follow earlier ones on one stream.
    let (model, clip, frames) = session(3);
    let mut online = segmenter(&model, &clip);
    let mut at_once = segmenter(&model, &clip).scoring_at_once();
    let a = run(&mut online, &frames, 0);
    let b = run(&mut at_once, &frames, 0);
    let segments = assert_same(&a, &b);
    // Walk, run, walk each time; a walk that ends one session runs on into the next.
    assert!(segments >= 7, "{segments} segments in three sessions");
    // Every decision of the session read the online scores; none scored at once.
    assert_eq!(online.decisions(), (segments, 0));
    assert_eq!(at_once.decisions(), (0, segments));
}

#[test]
fn decisions_are_the_same_when_the_online_scores_run_in_spare_time() {
    let (model, clip, frames) = session(2);
    let expected = run(&mut segmenter(&model, &clip), &frames, 0);
    let mut spared = segmenter(&model, &clip);
    let got = run(&mut spared, &frames, 3);
    let segments = assert_same(&got, &expected);
    assert!(segments >= 5, "{segments} segments in two sessions");
    assert_eq!(spared.decisions(), (segments, 0));
}
