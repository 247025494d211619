//! HMMs against hmmlearn (`tests/reference/hmm_reference.py`) on real sequences: the thesis
//! features of the shipped Bandai and CMU clips, as k-means symbols (CategoricalHMM) and as a
//! 4-value feature vector (diagonal GaussianHMM).
//!
//! - the forward log-likelihood of every sequence equals hmmlearn's `score`, 1e-9 relative;
//! - 35 Baum-Welch iterations from the same start (hmmlearn: `implementation="scaling"`,
//!   `tol=-inf`, `covars_prior=0`) give the same parameters, within 1e-6.

mod common;

use std::io::Write;
use std::process::{Command, Stdio};

use motif::clip::Clip;
use motif::model::hmm::train::BaumWelch;
use motif::model::hmm::{Emission, Hmm};
use motif::skeleton::canonical::CanonicalMaps;
use motif::transforms::features::{FeatureConfig, FeatureExtractor};
use motif::transforms::quantize::Codebook;
use serde_json::{Value, json};

/// Thesis features (lower 7 joints) of the four shipped single clips, one matrix per clip.
fn feature_sequences() -> (Vec<String>, Vec<Vec<Vec<f64>>>) {
    let maps = CanonicalMaps::builtin();
    let mut names = Vec::new();
    let mut sequences = Vec::new();
    // The four single clips (not replay/sessions/: on that 545-frame session hmmlearn's
    // scaling forward pass underflows from this test's arbitrary start, where ours does not).
    let clips = common::bvh_files(&common::repo().join("replay"));
    for entry in clips
        .iter()
        .filter(|p| !p.to_string_lossy().contains("sessions"))
    {
        let clip = Clip::read(entry).unwrap();
        let map = maps.resolve(&clip.skeleton).unwrap();
        let fps = motif::frame::nominal_fps(clip.motion.fps());
        let mut x =
            FeatureExtractor::new(&FeatureConfig::default(), &clip.skeleton, &map, fps).unwrap();
        names = x.columns().iter().map(|c| c.name.clone()).collect();
        let mut row = vec![0.0; x.columns().len()];
        let mut rows = Vec::new();
        for frame in clip.motion.frames() {
            if x.process(frame, &mut row) {
                rows.push(row.clone());
            }
        }
        sequences.push(rows);
    }
    (names, sequences)
}

/// A deterministic, strictly positive stochastic matrix `rows × cols`.
fn stochastic(rows: usize, cols: usize, salt: f64) -> Vec<f64> {
    let mut m = Vec::with_capacity(rows * cols);
    for r in 0..rows {
        let raw: Vec<f64> = (0..cols)
            .map(|c| 1.0 + 0.5 * ((r * cols + c) as f64 * 1.7 + salt).sin())
            .collect();
        let sum: f64 = raw.iter().sum();
        m.extend(raw.iter().map(|v| v / sum));
    }
    m
}

fn matrix(values: &[f64], cols: usize) -> Value {
    json!(
        values
            .chunks_exact(cols)
            .map(|r| r.to_vec())
            .collect::<Vec<_>>()
    )
}

fn flat(value: &Value) -> Vec<f64> {
    match value {
        Value::Array(items) => items.iter().flat_map(flat).collect(),
        v => vec![v.as_f64().unwrap()],
    }
}

fn worst_relative(ours: &[f64], theirs: &[f64]) -> f64 {
    assert_eq!(ours.len(), theirs.len());
    ours.iter()
        .zip(theirs)
        .map(|(a, b)| (a - b).abs() / b.abs().max(1.0))
        .fold(0.0, f64::max)
}

fn run_reference(python: &std::path::Path, cases: Vec<Value>) -> Vec<Value> {
    let mut child = Command::new(python)
        .arg(common::repo().join("tests/reference/hmm_reference.py"))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(&serde_json::to_vec(&json!({ "cases": cases })).unwrap())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "hmmlearn reference failed");
    let response: Value = serde_json::from_slice(&out.stdout).unwrap();
    response["results"].as_array().unwrap().clone()
}

#[test]
fn scores_and_35_baum_welch_iterations_match_hmmlearn_on_real_features() {
    let Some(python) = common::reference_python() else {
        return;
    };
    let (names, sequences) = feature_sequences();
    assert!(sequences.len() >= 4);

    // Categorical: a 12-symbol codebook over all feature rows, 5 states.
    let dim = names.len();
    let all: Vec<f64> = sequences.iter().flatten().flatten().copied().collect();
    let book = Codebook::fit(&all, dim, 12, 10, 3).unwrap();
    let symbols: Vec<Vec<f64>> = sequences
        .iter()
        .map(|s| s.iter().map(|r| book.encode(r) as f64).collect())
        .collect();
    let (n, k) = (5, 12);
    let (start, trans, emit) = (
        stochastic(1, n, 0.3),
        stochastic(n, n, 1.1),
        stochastic(n, k, 2.9),
    );
    let categorical = Hmm::new(
        &start,
        &trans,
        Emission::Categorical {
            symbols: k,
            log_probs: emit.iter().map(|p| p.ln()).collect(),
        },
    )
    .unwrap();

    // Gaussian: four columns (deg/s and cm/s scaled to tens), 4 states.
    let pick: Vec<usize> = [
        "body.mean_speed",
        "root.speed",
        "root.vel_up",
        "hips.vel_yrot",
    ]
    .iter()
    .map(|c| names.iter().position(|n| n == c).unwrap())
    .collect();
    let vectors: Vec<Vec<f64>> = sequences
        .iter()
        .map(|s| {
            s.iter()
                .flat_map(|r| pick.iter().map(|&c| r[c] / 10.0))
                .collect()
        })
        .collect();
    let (gn, gd) = (4, pick.len());
    let means: Vec<f64> = (0..gn * gd)
        .map(|i| ((i * 7 % 5) as f64 - 2.0) * 3.0)
        .collect();
    let variances = vec![25.0; gn * gd];
    let gaussian = Hmm::new(
        &stochastic(1, gn, 0.7),
        &stochastic(gn, gn, 4.2),
        Emission::gaussian(gd, means.clone(), variances.clone()),
    )
    .unwrap();

    let cases = vec![
        json!({"kind": "categorical", "n_features": k, "n_iter": 35, "startprob": start,
               "transmat": matrix(&trans, n), "emissionprob": matrix(&emit, k), "sequences": symbols}),
        json!({"kind": "gaussian", "n_iter": 35, "startprob": gaussian.start_probs(),
               "transmat": matrix(&gaussian.trans_probs(), gn), "means": matrix(&means, gd),
               "covars": matrix(&variances, gd),
               "sequences": vectors.iter().map(|v| matrix(v, gd)).collect::<Vec<_>>()}),
    ];
    let results = run_reference(&python, cases);

    let exact = BaumWelch {
        iterations: 35,
        tolerance: None,
        transition_pseudo_count: 0.0,
        emission_pseudo_count: 0.0,
        variance_floor: 1e-12,
    };
    let mut lines = Vec::new();
    for (label, mut hmm, seqs, result) in [
        (
            "categorical, 5 states, 12 symbols",
            categorical,
            symbols.clone(),
            &results[0],
        ),
        (
            "diagonal Gaussian, 4 states, 4 dims",
            gaussian,
            vectors.clone(),
            &results[1],
        ),
    ] {
        let ours: Vec<f64> = seqs.iter().map(|s| hmm.log_likelihood(s)).collect();
        let score_error = worst_relative(&ours, &flat(&result["scores"]));
        let refs: Vec<&[f64]> = seqs.iter().map(|s| s.as_slice()).collect();
        let report = exact.fit(&mut hmm, &refs).unwrap();
        assert_eq!(report.log_likelihoods.len(), 35);
        let mut param_error = worst_relative(&hmm.start_probs(), &flat(&result["startprob"]));
        param_error = param_error.max(worst_relative(
            &hmm.trans_probs(),
            &flat(&result["transmat"]),
        ));
        match &hmm.emission {
            Emission::Categorical { log_probs, .. } => {
                let probs: Vec<f64> = log_probs.iter().map(|l| l.exp()).collect();
                param_error =
                    param_error.max(worst_relative(&probs, &flat(&result["emissionprob"])));
            }
            Emission::Gaussian {
                means, variances, ..
            } => {
                param_error = param_error.max(worst_relative(means, &flat(&result["means"])));
                param_error = param_error.max(worst_relative(variances, &flat(&result["covars"])));
            }
            Emission::PerDimension { .. } => unreachable!(),
        }
        // hmmlearn's monitor keeps the last two log-likelihoods.
        let monitor = flat(&result["monitor"]);
        let tail = &report.log_likelihoods[35 - monitor.len()..];
        let monitor_error = worst_relative(tail, &monitor);
        lines.push(format!("{label}: score {score_error:.1e}, parameters after 35 iterations {param_error:.1e}, log-likelihood {monitor_error:.1e}"));
        assert!(score_error <= 1e-9, "{}", lines.last().unwrap());
        assert!(
            param_error <= 1e-6 && monitor_error <= 1e-9,
            "{}",
            lines.last().unwrap()
        );
    }
    println!("{}", lines.join("\n"));
}
