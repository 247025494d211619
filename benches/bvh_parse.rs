//! BVH reading and writing speed, in bytes of BVH text per second, on the shipped clips.
//!
//! Each group also measures a baseline in the same run, so figures can be quoted as ratios on
//! a shared, noisy machine: `naive_std` splits the text on whitespace and parses every token
//! with `str::parse::<f64>` (what a minimal reader does, with no structure, positions or
//! checks), and `count_lines` only scans the bytes for newlines (a memory-bandwidth floor).

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use motif::clip::read_maybe_gzipped;
use motif::codec::bvh::{self, Precision, WriteOptions};

fn clips() -> Vec<(&'static str, Vec<u8>)> {
    let repo = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    [
        (
            "bandai_walk_22j",
            "replay/bandai/dataset-2_walk_masculine_002.bvh.gz",
        ),
        ("cc_walk_101j", "replay/cmu/007_01.bvh.gz"),
    ]
    .into_iter()
    .map(|(name, path)| {
        (
            name,
            read_maybe_gzipped(&repo.join(path)).expect("shipped clip"),
        )
    })
    .collect()
}

fn naive_std(text: &str) -> f64 {
    let motion = &text[text.find("Frame Time:").unwrap_or(0)..];
    motion
        .split_ascii_whitespace()
        .filter_map(|t| t.parse::<f64>().ok())
        .sum()
}

fn parse(c: &mut Criterion) {
    for (name, bytes) in clips() {
        let text = std::str::from_utf8(&bytes).expect("ASCII clip");
        let mut group = c.benchmark_group(format!("bvh_parse/{name}"));
        group.throughput(Throughput::Bytes(bytes.len() as u64));
        group.bench_function("motif", |b| {
            b.iter(|| bvh::parse_bytes(black_box(&bytes)).unwrap())
        });
        group.bench_function("naive_std", |b| b.iter(|| naive_std(black_box(text))));
        group.bench_function("count_lines", |b| {
            b.iter(|| black_box(&bytes).iter().filter(|&&c| c == b'\n').count())
        });
        group.finish();
    }
}

fn write(c: &mut Criterion) {
    for (name, bytes) in clips() {
        let clip = bvh::parse_bytes(&bytes).unwrap();
        let mut group = c.benchmark_group(format!("bvh_write/{name}"));
        group.throughput(Throughput::Bytes(bytes.len() as u64));
        for (label, precision) in [
            ("exact", Precision::Exact),
            ("decimals6", Precision::Decimals(6)),
        ] {
            let options = WriteOptions { precision };
            let mut out = Vec::with_capacity(bytes.len() * 2);
            group.bench_function(label, |b| {
                b.iter(|| {
                    out.clear();
                    bvh::write(&mut out, &clip.skeleton, &clip.motion, &options).unwrap();
                    out.len()
                })
            });
        }
        group.finish();
    }
}

criterion_group!(benches, parse, write);
criterion_main!(benches);
