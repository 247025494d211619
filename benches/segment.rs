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
    // The cost of a style part: the default model as its own part, so every frame's features
    // are computed twice and each decision's styles are scored on the part's ring.
    let mut two_parts = model.clone();
    two_parts.style_part = Some(Box::new(model.clone()));
    let mut with_part = Segmenter::new(
        &two_parts,
        &clip.skeleton,
        &maps,
        SegmenterConfig::default(),
    )
    .unwrap();
    group.bench_function("online_segmenter_with_style_part", |b| {
        b.iter(|| {
            for frame in clip.motion.frames() {
                with_part.process(black_box(frame), |_, _| events += 1);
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

/// One frame that decides a segment against one that does not, from the same stream: the
/// shipped session (walk, run, dash, walk) at the model's rate, the segmenter's state just
/// before each frame cloned for every run (untimed). The ordinary frame, 60 frames (2 s)
/// before the decision, inside the walk, is the baseline. Each twice: as the engine runs
/// (`online`: the decision's scores run over the segment's frames as they come) and with
/// every decision scoring its segment at once (`at_once`, as before).
fn decision(c: &mut Criterion) {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let session = Clip::read(root.join("replay/sessions/walk-run-dash-walk.bvh.gz")).unwrap();
    let model = Recognizer::load(&root.join("models/default.motif")).unwrap();
    let maps = CanonicalMaps::builtin();
    let fresh =
        || Segmenter::new(&model, &session.skeleton, &maps, SegmenterConfig::default()).unwrap();
    let mut segmenter = fresh();
    let decided = session
        .motion
        .frames()
        .position(|frame| {
            let mut segment = false;
            segmenter.process(frame, |_, e| {
                segment |= matches!(e, motif::segment::Event::Segment(_));
            });
            segment
        })
        .expect("the session decides a segment");
    let mut group = c.benchmark_group("segment/decision_bandai_22j");
    for (kind, start) in [("online", fresh()), ("at_once", fresh().scoring_at_once())] {
        // The states before the deciding frame and before an ordinary one 60 frames earlier.
        let mut before = start;
        let mut ordinary = None;
        for (t, frame) in session.motion.frames().take(decided).enumerate() {
            if t + 60 == decided {
                ordinary = Some(before.clone());
            }
            before.process(frame, |_, _| {});
        }
        let ordinary = ordinary.unwrap();
        for (name, state, t) in [
            ("ordinary_frame", &ordinary, decided - 60),
            ("deciding_frame", &before, decided),
        ] {
            let frame = session.motion.frame(t);
            group.bench_function(format!("{kind}/{name}"), |b| {
                b.iter_batched(
                    || state.clone(),
                    |mut s| {
                        s.process(black_box(frame), |_, e| {
                            black_box(e);
                        });
                        s
                    },
                    criterion::BatchSize::SmallInput,
                )
            });
        }
    }
    group.finish();
}

criterion_group!(benches, segment, decision);
criterion_main!(benches);
