//! The classifiers side by side on one clip (the shipped walk, 857 frames at 120 fps, 213
//! feature rows at the model's 30 fps) with the shipped default model: the time to classify
//! its feature rows with each method, and the forest's per-frame cost (all 16 networks on one
//! frame, and one network on one frame).
//!
//! Baseline in the same run: the HMM hierarchy on the same rows. `cargo bench --bench
//! classifiers`.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use motif::clip::Clip;
use motif::recognizer::Recognizer;
use motif::skeleton::canonical::CanonicalMaps;
use nalgebra::DMatrix;

fn classifiers(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let recognizer = Recognizer::load(&root.join("models/default.motif")).unwrap();
    let clip = Clip::read(root.join("replay/bandai/dataset-2_walk_masculine_002.bvh.gz")).unwrap();
    let maps = CanonicalMaps::builtin();
    let rows = recognizer.feature_rows(&clip, &maps).unwrap();
    let columns = recognizer.columns.len();
    println!("{} feature rows of {columns} columns", rows.len() / columns);
    let mut group = c.benchmark_group("classify_clip");
    for method in recognizer.methods() {
        group.bench_function(method.name(), |b| {
            b.iter(|| recognizer.classify_rows(method, black_box(&rows)).unwrap())
        });
    }
    group.finish();
    let Some(forest) = &recognizer.forest else {
        return;
    };
    let frame = DMatrix::from_row_slice(1, columns, &forest.standardise(&rows[..columns]));
    let nets: Vec<_> = forest
        .actions
        .iter()
        .chain(forest.styles.values().flatten())
        .collect();
    let mut group = c.benchmark_group("forest_frame");
    group.bench_function("one network", |b| {
        b.iter(|| nets[0].mlp.forward(black_box(&frame)))
    });
    group.bench_function(format!("all {} networks", nets.len()), |b| {
        b.iter(|| {
            for n in &nets {
                black_box(n.mlp.forward(black_box(&frame)));
            }
        })
    });
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(20)
        .measurement_time(std::time::Duration::from_secs(3))
        .warm_up_time(std::time::Duration::from_secs(1));
    targets = classifiers
}
criterion_main!(benches);
