//! The HMM each training run starts from (see the [module doc](super)): a uniform
//! segmentation of the sequences into the states.

use super::config::{self, EmissionConfig, Topology};
use crate::model::hmm::{Emission, Hmm};

/// Initial HMM from a uniform segmentation of the sequences (see the module doc).
pub(super) fn initial_hmm(
    config: &config::ModelConfig,
    sequences: &[Vec<f64>],
    dim: usize,
    symbols: usize,
) -> Hmm {
    let n = config.states;
    let mut assigned: Vec<Vec<&[f64]>> = vec![Vec::new(); n];
    for seq in sequences {
        let frames: Vec<&[f64]> = seq.chunks_exact(dim).collect();
        let len = frames.len().max(1);
        for (t, frame) in frames.into_iter().enumerate() {
            assigned[(t * n / len).min(n - 1)].push(frame);
        }
    }
    let (start, trans) = transitions(config.topology, n);
    let all: Vec<&[f64]> = assigned.iter().flatten().copied().collect();
    let emission = emission(config, &assigned, &all, dim, symbols);
    // The tables above are stochastic by construction.
    Hmm::new(&start, &trans, emission).expect("initial HMM is valid")
}

/// Start and transition probabilities of `n` states: 0.9 for staying, the rest spread evenly
/// (ergodic) or to the next state (left-right, starting in the first).
fn transitions(topology: Topology, n: usize) -> (Vec<f64>, Vec<f64>) {
    match topology {
        Topology::Ergodic => {
            let off = if n > 1 { 0.1 / (n - 1) as f64 } else { 0.0 };
            let trans = (0..n * n)
                .map(|k| {
                    if k / n == k % n {
                        if n > 1 { 0.9 } else { 1.0 }
                    } else {
                        off
                    }
                })
                .collect();
            (vec![1.0 / n as f64; n], trans)
        }
        Topology::LeftRight => {
            let mut trans = vec![0.0; n * n];
            for i in 0..n {
                if i + 1 < n {
                    trans[i * n + i] = 0.9;
                    trans[i * n + i + 1] = 0.1;
                } else {
                    trans[i * n + i] = 1.0;
                }
            }
            let mut start = vec![0.0; n];
            start[0] = 1.0;
            (start, trans)
        }
    }
}

/// Each state's emission from the frames `assigned` to it (`all`: every frame, for a state
/// with fewer than two): mean and variance, or symbol counts plus the pseudo-count.
fn emission(
    config: &config::ModelConfig,
    assigned: &[Vec<&[f64]>],
    all: &[&[f64]],
    dim: usize,
    symbols: usize,
) -> Emission {
    let n = assigned.len();
    match config.emission {
        EmissionConfig::Gaussian { variance_floor } => {
            let moments = |frames: &[&[f64]]| {
                let count = frames.len().max(1) as f64;
                let mean: Vec<f64> = (0..dim)
                    .map(|d| frames.iter().map(|f| f[d]).sum::<f64>() / count)
                    .collect();
                let var: Vec<f64> = (0..dim)
                    .map(|d| {
                        (frames.iter().map(|f| (f[d] - mean[d]).powi(2)).sum::<f64>() / count)
                            .max(variance_floor)
                    })
                    .collect();
                (mean, var)
            };
            let global = moments(all);
            let (mut means, mut vars) = (Vec::new(), Vec::new());
            for frames in assigned {
                let (m, v) = if frames.len() >= 2 {
                    moments(frames)
                } else {
                    global.clone()
                };
                means.extend(m);
                vars.extend(v);
            }
            Emission::gaussian(dim, means, vars)
        }
        EmissionConfig::Codebook { pseudo_count, .. }
        | EmissionConfig::Bins { pseudo_count, .. } => {
            let dims = if matches!(config.emission, EmissionConfig::Codebook { .. }) {
                1
            } else {
                dim
            };
            let mut log_probs = Vec::with_capacity(n * dims * symbols);
            for frames in assigned {
                for d in 0..dims {
                    let mut counts = vec![pseudo_count.max(1e-3); symbols];
                    for f in frames {
                        let s = f[d] as usize;
                        if s < symbols {
                            counts[s] += 1.0;
                        }
                    }
                    let total: f64 = counts.iter().sum();
                    log_probs.extend(counts.iter().map(|c| (c / total).ln()));
                }
            }
            if dims == 1 {
                Emission::Categorical { symbols, log_probs }
            } else {
                Emission::PerDimension {
                    dims,
                    symbols,
                    log_probs,
                }
            }
        }
    }
}
