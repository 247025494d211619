//! HMM speed: the incremental forward step per frame (N = 17 states, one model), batch
//! scoring per frame, and training the default model.
//!
//! Baseline in the same run: hmmlearn's `score` on the same model and sequence, timed by
//! `tests/reference/hmm_timing.py` when the reference venv exists (printed as ns per frame
//! beside criterion's figures; skipped with a note otherwise).

use std::hint::black_box;
use std::io::Write;
use std::process::{Command, Stdio};

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use motif::model::hmm::{Emission, Hmm, OnlineForward};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

const STATES: usize = 17;
const DIM: usize = 28;
const FRAMES: usize = 2000;

fn gaussian_model() -> Hmm {
    let n = STATES;
    let trans: Vec<f64> = (0..n * n)
        .map(|k| {
            if k / n == k % n {
                0.9
            } else {
                0.1 / (n - 1) as f64
            }
        })
        .collect();
    let means: Vec<f64> = (0..n * DIM)
        .map(|i| ((i * 37 % 11) as f64 - 5.0) * 0.3)
        .collect();
    let variances: Vec<f64> = (0..n * DIM).map(|i| 0.5 + (i % 5) as f64 * 0.2).collect();
    Hmm::new(
        &vec![1.0 / n as f64; n],
        &trans,
        Emission::gaussian(DIM, means, variances),
    )
    .unwrap()
}

/// hmmlearn's score time per frame on the same model and sequence, if the venv is there.
fn hmmlearn_ns_per_frame(hmm: &Hmm, sequence: &[f64]) -> Option<f64> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let python = std::env::var_os("MOTIF_REFERENCE_PYTHON")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| root.join(".venv-reference/bin/python"));
    if !python.is_file() {
        return None;
    }
    let Emission::Gaussian {
        means, variances, ..
    } = &hmm.emission
    else {
        return None;
    };
    let rows = |v: &[f64], w: usize| v.chunks_exact(w).map(<[f64]>::to_vec).collect::<Vec<_>>();
    let case = serde_json::json!({
        "kind": "gaussian", "startprob": hmm.start_probs(), "transmat": rows(&hmm.trans_probs(), STATES),
        "means": rows(means, DIM), "covars": rows(variances, DIM), "sequence": rows(sequence, DIM),
    });
    let mut child = Command::new(python)
        .arg(root.join("tests/reference/hmm_timing.py"))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .ok()?;
    child
        .stdin
        .take()?
        .write_all(case.to_string().as_bytes())
        .ok()?;
    let out = child.wait_with_output().ok()?;
    let value: serde_json::Value = serde_json::from_slice(&out.stdout).ok()?;
    value["ns_per_frame"].as_f64()
}

fn forward(c: &mut Criterion) {
    let hmm = gaussian_model();
    let (_, sequence) = hmm.sample(FRAMES, &mut ChaCha8Rng::seed_from_u64(3));
    match hmmlearn_ns_per_frame(&hmm, &sequence) {
        Some(ns) => println!(
            "baseline (same run): hmmlearn GaussianHMM.score, N={STATES}, dim {DIM}: {ns:.0} ns per frame"
        ),
        None => println!("baseline skipped: no reference venv (bash tests/reference/setup.sh)"),
    }
    let mut group = c.benchmark_group(format!("hmm/gaussian_n{STATES}_d{DIM}"));
    group.throughput(Throughput::Elements(FRAMES as u64));
    let mut online = OnlineForward::new(&hmm);
    group.bench_function("online_step", |b| {
        b.iter(|| {
            online.reset();
            for frame in sequence.chunks_exact(DIM) {
                online.step(&hmm, black_box(frame));
            }
            online.log_likelihood()
        })
    });
    group.bench_function("batch_log_likelihood", |b| {
        b.iter(|| hmm.log_likelihood(black_box(&sequence)))
    });
    group.finish();
}

fn training(c: &mut Criterion) {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    if !root.join("../shared/data").is_dir() {
        println!("training bench skipped: no ../shared/data");
        return;
    }
    std::env::set_current_dir(root).unwrap();
    let config = motif::train::TrainConfig::read(&root.join("config/train/default.toml")).unwrap();
    let maps = motif::skeleton::canonical::CanonicalMaps::builtin();
    let schemes = motif::dataset::labels::LabelSchemes::builtin();
    let mut group = c.benchmark_group("train");
    group.sample_size(10);
    group.bench_function("default_model", |b| {
        b.iter(|| motif::train::train(&config, &maps, &schemes, &|_, _| {}).unwrap())
    });
    group.finish();
}

criterion_group!(benches, forward, training);
criterion_main!(benches);
