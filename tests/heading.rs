//! A performer may walk in any direction: with hips features in the hips' heading frame
//! (`heading = "hips"`, the default model's setting), turning a whole clip about the vertical
//! changes no feature row and no classification. With world-frame hips features (the thesis's)
//! the rows do change, which shows the check can fail.

mod common;

use motif::clip::Clip;
use motif::eval::streams;
use motif::recognizer::Recognizer;
use motif::skeleton::canonical::CanonicalMaps;
use motif::transforms::features::{
    FeatureConfig, FeatureExtractor, FeatureKind, HeadingFrame, JointSelection,
};

fn rows(clip: &Clip, heading: HeadingFrame) -> Vec<f64> {
    let maps = CanonicalMaps::builtin();
    let map = maps.resolve(&clip.skeleton).unwrap();
    let config = FeatureConfig {
        kind: FeatureKind::Thesis,
        joints: JointSelection::All,
        root: true,
        body: true,
        heading,
    };
    let mut extractor = FeatureExtractor::new(&config, &clip.skeleton, &map, 30.0).unwrap();
    let mut row = vec![0.0; extractor.columns().len()];
    let mut all = Vec::new();
    for frame in clip.motion.frames() {
        if extractor.process(frame, &mut row) {
            all.extend_from_slice(&row);
        }
    }
    all
}

fn turned(clip: &Clip, degrees: f64) -> Clip {
    let map = CanonicalMaps::builtin().resolve(&clip.skeleton).unwrap();
    Clip {
        motion: streams::turn(clip, &map, degrees.to_radians()).expect("Bandai hips turn"),
        ..clip.clone()
    }
}

fn replay(name: &str) -> Clip {
    Clip::read(common::repo().join("replay/bandai").join(name)).unwrap()
}

#[test]
fn hips_frame_features_do_not_change_when_the_performer_turns() {
    for name in [
        "dataset-2_walk_masculine_002.bvh.gz",
        "dataset-2_run_feminine_002.bvh.gz",
    ] {
        let clip = replay(name);
        let base = rows(&clip, HeadingFrame::Hips);
        let world = rows(&clip, HeadingFrame::World);
        for degrees in [37.0, 90.0, -135.0, 180.0] {
            let other = turned(&clip, degrees);
            let worst = rows(&other, HeadingFrame::Hips)
                .iter()
                .zip(&base)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(
                worst < 1e-6,
                "{name} turned {degrees}°: a row moved by {worst}"
            );
            let moved = rows(&other, HeadingFrame::World)
                .iter()
                .zip(&world)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(
                moved > 1.0,
                "{name} turned {degrees}°: world rows should change"
            );
        }
    }
}

#[test]
fn the_default_model_gives_the_same_answer_whichever_way_the_performer_faces() {
    let recognizer = Recognizer::load(&common::repo().join("models/default.motif")).unwrap();
    let maps = CanonicalMaps::builtin();
    for name in [
        "dataset-2_walk_masculine_002.bvh.gz",
        "dataset-2_run_feminine_002.bvh.gz",
    ] {
        let clip = replay(name);
        let base = recognizer.classify(&clip, &maps).unwrap();
        for degrees in [30.0, 90.0, -120.0] {
            let c = recognizer.classify(&turned(&clip, degrees), &maps).unwrap();
            assert_eq!(
                (&c.action, &c.style),
                (&base.action, &base.style),
                "{name} {degrees}°"
            );
        }
    }
}

/// On every held-out clip of the default model (dataset-2), turned by 30°, 90° and 180°: the
/// same action and style as unturned, clip for clip.
#[test]
fn held_out_clips_classify_the_same_when_turned() {
    let Some(data) = common::shared_data() else {
        return;
    };
    let recognizer = Recognizer::load(&common::repo().join("models/default.motif")).unwrap();
    let maps = CanonicalMaps::builtin();
    let dir = data.join(
        "bandai-namco-research-motiondataset/dataset/Bandai-Namco-Research-Motiondataset-2/data",
    );
    let files: Vec<_> = recognizer
        .info
        .validation_files
        .iter()
        .map(|f| dir.join(f))
        .filter(|p| p.is_file())
        .collect();
    // docs/RESULTS.md: 79 held-out dataset-2 clips, each classified the same at 30°, 90°, 180°.
    assert_eq!(files.len(), 79, "held-out dataset-2 clips");
    let changed: Vec<String> = common::parallel_map(&files, |path| {
        let clip = Clip::read(path).unwrap();
        let base = recognizer.classify(&clip, &maps).unwrap();
        [30.0, 90.0, 180.0]
            .iter()
            .filter_map(|&d| {
                let c = recognizer.classify(&turned(&clip, d), &maps).unwrap();
                ((&c.action, &c.style) != (&base.action, &base.style))
                    .then(|| format!("{} at {d}°", path.display()))
            })
            .collect::<Vec<_>>()
    })
    .into_iter()
    .flatten()
    .collect();
    println!(
        "{} clips × 3 turns: {} answers changed",
        files.len(),
        changed.len()
    );
    assert!(changed.is_empty(), "{changed:?}");
}
