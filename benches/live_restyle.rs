//! Per-frame cost of live re-stylisation on the shipped masculine walk (22 joints, 132
//! channels, 30 fps), masculine → feminine at full weight, in frames per second. Baselines
//! measured in the same run: one forward-kinematics solve of the whole skeleton per frame
//! (`fk_solve`) and the online segmenter on the same frames (`segmenter`), the stage every
//! restyled frame also goes through, so figures can be quoted as ratios to them.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use motif::clip::Clip;
use motif::recognizer::Recognizer;
use motif::restyle::additive::{Space, StyleDelta};
use motif::restyle::live::LiveRestyler;
use motif::segment::{Segmenter, SegmenterConfig};
use motif::skeleton::canonical::CanonicalMaps;
use motif::skeleton::kinematics::ForwardKinematics;

fn stage(c: &mut Criterion) {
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
    let mut group = c.benchmark_group("live_restyle/bandai_22j");
    group.throughput(Throughput::Elements(clip.motion.len() as u64));

    let fk = ForwardKinematics::new(&clip.skeleton);
    let mut pose = fk.new_pose();
    group.bench_function("fk_solve", |b| {
        b.iter(|| {
            for frame in clip.motion.frames() {
                fk.solve(black_box(frame), &mut pose);
            }
        })
    });
    group.bench_function("segmenter", |b| {
        b.iter(|| {
            let mut s =
                Segmenter::new(&model, &clip.skeleton, &maps, SegmenterConfig::default()).unwrap();
            for frame in clip.motion.frames() {
                s.process(black_box(frame), |_, e| {
                    black_box(e);
                });
            }
        })
    });
    for (name, space) in [("rotation", Space::Rotation), ("euler", Space::Euler)] {
        let mut out = vec![0.0; clip.motion.channels()];
        group.bench_function(name, |b| {
            b.iter(|| {
                let mut live = LiveRestyler::new(&clip.skeleton, &map, 30.0, space, 0.25).unwrap();
                live.set_style(&deltas, 1.0).unwrap();
                for frame in clip.motion.frames() {
                    live.observe_action(Some("walk"));
                    live.process(black_box(frame), &mut out);
                }
                black_box(&out);
            })
        });
    }
    group.finish();
}

criterion_group!(benches, stage);
criterion_main!(benches);
