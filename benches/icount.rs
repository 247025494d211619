//! Instruction counts of the per-frame stages (callgrind), where timings on this shared machine
//! are too noisy to tell 5% apart. Not a criterion bench: it runs one stage over the shipped
//! masculine walk (215 frames) `MOTIF_ICOUNT_PASSES` times and exits; run it under callgrind
//! with 1 and 11 passes, and the difference over 10 is one pass (the set-up, loading the model
//! and skeleton, cancels out):
//!
//! ```sh
//! cargo bench --bench icount --no-run   # prints the binary's path
//! MOTIF_ICOUNT_STAGE=segment MOTIF_ICOUNT_PASSES=11 \
//!   valgrind --tool=callgrind --callgrind-out-file=/dev/null target/release/deps/icount-…
//! ```
//!
//! `MOTIF_ICOUNT_STAGE` is `fk` (one forward-kinematics solve per frame, the baseline),
//! `segment` (the online segmenter, default settings), `rotation` or `euler` (live
//! re-stylisation, masculine → feminine at full weight), or `pipeline` (a performer's whole
//! pipeline as the soak drives it: the shipped session at 120 fps, 2,249 frames a pass). The same file, built against another
//! commit (a worktree with this file and its `[[bench]]` entry added), gives that build's
//! counts; `docs/PERFORMANCE.md` has both.

use std::hint::black_box;

use motif::clip::Clip;
use motif::recognizer::Recognizer;
use motif::restyle::additive::{Space, StyleDelta};
use motif::restyle::live::LiveRestyler;
use motif::segment::{Segmenter, SegmenterConfig};
use motif::skeleton::canonical::CanonicalMaps;
use motif::skeleton::kinematics::ForwardKinematics;

fn main() {
    let (Ok(stage), Ok(passes)) = (
        std::env::var("MOTIF_ICOUNT_STAGE"),
        std::env::var("MOTIF_ICOUNT_PASSES"),
    ) else {
        eprintln!("icount: set MOTIF_ICOUNT_STAGE and MOTIF_ICOUNT_PASSES (see benches/icount.rs)");
        return;
    };
    let passes: usize = passes.parse().expect("MOTIF_ICOUNT_PASSES is a count");
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let clip = Clip::read(root.join("replay/bandai/dataset-2_walk_masculine_002.bvh.gz")).unwrap();
    let model = Recognizer::load(&root.join("models/default.motif")).unwrap();
    let maps = CanonicalMaps::builtin();
    let map = maps.resolve(&clip.skeleton).unwrap();
    let deltas: Vec<StyleDelta> = model
        .restyle
        .iter()
        .filter(|d| d.from == "masculine" && d.to == "feminine")
        .cloned()
        .collect();
    let fk = ForwardKinematics::new(&clip.skeleton);
    let mut pose = fk.new_pose();
    let mut segmenter =
        Segmenter::new(&model, &clip.skeleton, &maps, SegmenterConfig::default()).unwrap();
    let space = match stage.as_str() {
        "euler" => Space::Euler,
        _ => Space::Rotation,
    };
    let mut live = LiveRestyler::new(&clip.skeleton, &map, 30.0, space, 0.25).unwrap();
    live.set_style(&deltas, 1.0).unwrap();
    let mut out = vec![0.0; clip.motion.channels()];
    let mut events = 0usize;
    if stage == "pipeline" {
        return pipeline(root, passes);
    }
    for _ in 0..passes {
        for frame in clip.motion.frames() {
            match stage.as_str() {
                "fk" => fk.solve(black_box(frame), &mut pose),
                "segment" => segmenter.process(black_box(frame), |_, _| events += 1),
                "rotation" | "euler" => {
                    live.observe_action(Some("walk"));
                    live.process(black_box(frame), &mut out);
                }
                other => {
                    panic!("MOTIF_ICOUNT_STAGE {other:?}: fk, segment, rotation, euler or pipeline")
                }
            }
        }
    }
    black_box((&pose, &out, events));
}

/// A performer's whole pipeline as the soak drives it: the shipped session (walk, run, dash,
/// walk) at 120 fps, numbered on from pass to pass.
fn pipeline(root: &std::path::Path, passes: usize) {
    use motif::pipeline::input::{Input, Rate};
    use motif::pipeline::{Output, Pipeline};
    let clip = Clip::read(root.join("replay/sessions/walk-run-dash-walk.bvh.gz")).unwrap();
    let motion =
        motif::transforms::resample::resample(&clip.skeleton, &clip.motion, 120.0).unwrap();
    let model = std::sync::Arc::new(Recognizer::load(&root.join("models/default.motif")).unwrap());
    let mut pipeline = Pipeline::new(
        "p",
        model,
        clip.skeleton.clone(),
        Rate::Fixed(120.0),
        SegmenterConfig::default(),
        CanonicalMaps::builtin(),
    )
    .unwrap();
    let mut outputs: Vec<Output> = Vec::with_capacity(64);
    let mut events = 0usize;
    for pass in 0..passes {
        for (i, frame) in motion.frames().enumerate() {
            let number = (pass * motion.len() + i) as u64;
            let input = Input {
                number,
                values: frame.to_vec(),
                capture_time: None,
                arrival: number as f64 / 120.0,
            };
            pipeline.process(black_box(&input), &mut outputs);
            events += outputs.len();
            outputs.clear();
        }
    }
    black_box(events);
}
