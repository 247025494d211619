//! Per-frame cost of the signal stage on the shipped Bandai clip (22 joints, 132 channels):
//! filter + features, in frames per second. The baseline measured in the same run is one
//! forward-kinematics solve of the whole skeleton per frame (`fk_solve`), the least any
//! position-based stage must do, so figures can be quoted as ratios to it.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use motif::clip::Clip;
use motif::skeleton::canonical::CanonicalMaps;
use motif::skeleton::kinematics::ForwardKinematics;
use motif::transforms::features::{FeatureConfig, FeatureExtractor, FeatureKind, JointSelection};
use motif::transforms::filter::FilterConfig;

fn stage(c: &mut Criterion) {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let clip = Clip::read(root.join("replay/bandai/dataset-2_walk_masculine_002.bvh.gz")).unwrap();
    let map = CanonicalMaps::builtin().resolve(&clip.skeleton).unwrap();
    let frames = clip.motion.len() as u64;
    let mut group = c.benchmark_group("signal_stage/bandai_22j");
    group.throughput(Throughput::Elements(frames));

    let fk = ForwardKinematics::new(&clip.skeleton);
    let mut pose = fk.new_pose();
    group.bench_function("fk_solve", |b| {
        b.iter(|| {
            for frame in clip.motion.frames() {
                fk.solve(black_box(frame), &mut pose);
            }
        })
    });

    // The filter alone: the live resampler's anti-alias filter (Butterworth-4 on every
    // channel at the sender's rate) is this loop.
    let mut f = "butter4:6"
        .parse::<FilterConfig>()
        .unwrap()
        .build(&clip.skeleton, 30.0)
        .unwrap();
    let mut filtered = vec![0.0; clip.skeleton.channel_count()];
    group.bench_function("butter4_alone", |b| {
        b.iter(|| {
            for frame in clip.motion.frames() {
                f.process(black_box(frame), &mut filtered);
            }
            black_box(&filtered);
        })
    });

    let cases = [
        (
            "butter4+thesis_lower7",
            "butter4:6",
            FeatureKind::Thesis,
            JointSelection::Lower7,
        ),
        (
            "oneeuro+thesis_lower7",
            "oneeuro:1,0.007",
            FeatureKind::Thesis,
            JointSelection::Lower7,
        ),
        (
            "butter4+rotvec_all",
            "butter4:6",
            FeatureKind::Rotvec,
            JointSelection::All,
        ),
        (
            "butter4+position_all",
            "butter4:6",
            FeatureKind::Position,
            JointSelection::All,
        ),
    ];
    for (name, filter, kind, joints) in cases {
        let filter: FilterConfig = filter.parse().unwrap();
        let mut f = filter.build(&clip.skeleton, 30.0).unwrap();
        let config = FeatureConfig {
            kind,
            joints,
            root: true,
            body: true,
            heading: Default::default(),
        };
        let mut extractor = FeatureExtractor::new(&config, &clip.skeleton, &map, 30.0).unwrap();
        let mut filtered = vec![0.0; clip.skeleton.channel_count()];
        let mut row = vec![0.0; extractor.columns().len()];
        group.bench_function(name, |b| {
            b.iter(|| {
                for frame in clip.motion.frames() {
                    f.process(black_box(frame), &mut filtered);
                    extractor.process(&filtered, &mut row);
                }
                black_box(&row);
            })
        });
    }
    group.finish();
}

/// Offline resampling down in rate, per source frame, on the shipped CMU/CC clip (60 fps, 306
/// channels) to 30 fps: the band-limited resampler that `resample` runs against, as the
/// baseline measured in the same run, the zero-phase Butterworth-4 at 12 Hz that was the
/// anti-alias filter before it (filtering alone, without the decimation).
fn resample_down(c: &mut Criterion) {
    use motif::transforms::{band_limited, filter};
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let clip = Clip::read(root.join("replay/cmu/007_01.bvh.gz")).unwrap();
    let mut group = c.benchmark_group("resample/cmu_60_to_30");
    group.throughput(Throughput::Elements(clip.motion.len() as u64));
    let butter: FilterConfig = "butter4:12".parse().unwrap();
    group.bench_function("zero_phase_butter4", |b| {
        b.iter(|| filter::zero_phase(&butter, &clip.skeleton, black_box(&clip.motion)).unwrap())
    });
    group.bench_function("band_limited", |b| {
        b.iter(|| {
            band_limited::resample(&clip.skeleton, black_box(&clip.motion), 30.0, 1.0).unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, stage, resample_down);
criterion_main!(benches);
