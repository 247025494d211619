//! Per-frame cost of the online segmentation stage with the shipped default model (background +
//! 2 actions + 14 style models; 8 states each) on the shipped Bandai walk, looped, with its
//! style paths on (the default) and off (`online_segmenter_action_paths_only`). Baselines in
//! the same run: one forward-kinematics solve of the skeleton per frame (`fk_solve`), and the
//! thesis's exhaustive window search over the same clip's observations (`exhaustive_search`,
//! per frame of the clip).

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use motif::clip::Clip;
use motif::recognizer::Recognizer;
use motif::segment::{Segmenter, SegmenterConfig};
use motif::skeleton::canonical::CanonicalMaps;
use motif::skeleton::kinematics::ForwardKinematics;

fn segment(c: &mut Criterion) {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let clip = Clip::read(root.join("replay/bandai/dataset-2_walk_masculine_002.bvh.gz")).unwrap();
    let model = Recognizer::load(&root.join("models/default.motif")).unwrap();
    let maps = CanonicalMaps::builtin();
    let mut group = c.benchmark_group("segment/default_model_bandai_22j");
    group.throughput(Throughput::Elements(clip.motion.len() as u64));
    let fk = ForwardKinematics::new(&clip.skeleton);
    let mut pose = fk.new_pose();
    group.bench_function("fk_solve", |b| {
        b.iter(|| {
            clip.motion
                .frames()
                .for_each(|f| fk.solve(black_box(f), &mut pose))
        })
    });
    let mut segmenter =
        Segmenter::new(&model, &clip.skeleton, &maps, SegmenterConfig::default()).unwrap();
    let mut events = 0usize;
    group.bench_function("online_segmenter", |b| {
        b.iter(|| {
            for frame in clip.motion.frames() {
                segmenter.process(black_box(frame), |_, _| events += 1);
            }
        })
    });
    let mut action_only = Segmenter::new(
        &model,
        &clip.skeleton,
        &maps,
        SegmenterConfig {
            style_paths: false,
            ..SegmenterConfig::default()
        },
    )
    .unwrap();
    group.bench_function("online_segmenter_action_paths_only", |b| {
        b.iter(|| {
            for frame in clip.motion.frames() {
                action_only.process(black_box(frame), |_, _| events += 1);
            }
        })
    });
    let background = model.background.as_ref().unwrap();
    let (rows, _) = model.preprocess.feature_rows(&clip, &maps).unwrap();
    let obs = model.encode(&rows);
    let mut models = vec![background.hmm.clone()];
    let (mut min, mut max) = (vec![0u64], vec![0u64]);
    for a in &model.actions {
        models.push(a.hmm.clone());
        let [shortest, _, longest] = model.info.sample_frames[&a.name];
        min.push(shortest as u64);
        max.push(longest as u64);
    }
    group.sample_size(10);
    group.bench_function("exhaustive_search", |b| {
        b.iter(|| motif::segment::exhaustive::thesis_search(&models, black_box(&obs), &min, &max))
    });
    group.finish();
    black_box(events);
}

criterion_group!(benches, segment);
criterion_main!(benches);
