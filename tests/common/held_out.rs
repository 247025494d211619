//! The default model's held-out Bandai clips joined into test streams (distractor, action,
//! distractor, action, distractor), and the online stage run over a stream.

use std::path::PathBuf;

use motif::clip::Clip;
use motif::eval::streams;
use motif::frame::Motion;
use motif::recognizer::Recognizer;
use motif::segment::{Event, Segment, Segmenter, SegmenterConfig};
use motif::skeleton::canonical::CanonicalMaps;

/// A Bandai clip by name, in dataset-2 or else dataset-1 (`data`: the dataset folder).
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

/// 10 streams of held-out clips (distractor, action, distractor, action, distractor), with
/// their clip names and skeleton; `offset` (0 or 1) picks which clips.
pub fn held_out_streams(
    model: &Recognizer,
    offset: usize,
) -> Option<Vec<([String; 5], Clip, streams::Stream)>> {
    let data = super::shared_data()?;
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
pub fn segment(model: &Recognizer, template: &Clip, motion: &Motion) -> Vec<(Segment, String)> {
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
