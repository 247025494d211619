//! Baum-Welch (EM) training over many sequences of different lengths, in log space.
//!
//! One iteration: the E-step runs forward-backward on every sequence and sums the expected
//! counts (start `γ_0`, transitions `Σ_t ξ_t`, emissions); the M-step normalises them:
//! - start and transitions: `(count + transition_pseudo_count)`, rows normalised; forbidden
//!   entries (`-inf`, e.g. backward moves of a left-right model) stay forbidden;
//! - categorical emissions: `(count + emission_pseudo_count)`, normalised per state (and per
//!   dimension);
//! - Gaussian: `μ = Σγx / Σγ`, then `σ² = (Σγx² − 2μΣγx + μ²Σγ) / Σγ` with the new `μ`,
//!   at least `variance_floor`.
//!
//! A state that no frame visits keeps its parameters. With zero pseudo-counts and an inactive
//! floor this is exactly hmmlearn's update (`CategoricalHMM`, and `GaussianHMM` with
//! `covars_prior = 0`), checked in `tests/hmm_reference.rs`.

use super::{Columns, Emission, Hmm, HmmError};
use crate::model::logmath::LOG_FLOOR;

/// Baum-Welch settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaumWelch {
    /// Most iterations (the thesis: 35).
    pub iterations: usize,
    /// Stop when the total log-likelihood improves by less than this (None: run them all).
    pub tolerance: Option<f64>,
    /// Added to every allowed start and transition count.
    pub transition_pseudo_count: f64,
    /// Added to every categorical emission count (keeps unseen symbols possible).
    pub emission_pseudo_count: f64,
    /// Smallest Gaussian variance.
    pub variance_floor: f64,
}

impl Default for BaumWelch {
    /// 35 iterations, tolerance 1e-4, pseudo-counts 0 (transitions) and 0.01 (emissions),
    /// variance floor 1e-3.
    fn default() -> Self {
        BaumWelch {
            iterations: 35,
            tolerance: Some(1e-4),
            transition_pseudo_count: 0.0,
            emission_pseudo_count: 0.01,
            variance_floor: 1e-3,
        }
    }
}

/// What a fit did.
#[derive(Debug, Clone, PartialEq)]
pub struct FitReport {
    /// Total log-likelihood of the training sequences at the start of each iteration (before
    /// its M-step), as hmmlearn's monitor reports it.
    pub log_likelihoods: Vec<f64>,
    /// Whether the tolerance stopped the fit before the last iteration.
    pub converged: bool,
    /// Sequences skipped because the model gives them probability 0.
    pub skipped: usize,
}

/// Expected counts from one E-step.
struct Stats {
    start: Vec<f64>,
    trans: Vec<f64>,
    /// Categorical counts, or Gaussian `Σγx`.
    emit: Vec<f64>,
    /// Gaussian `Σγx²`.
    emit2: Vec<f64>,
    /// `Σγ` per state.
    post: Vec<f64>,
}

fn normalise_row(counts: &[f64], allowed: &[f64], pseudo: f64, out: &mut [f64]) {
    let total: f64 = counts
        .iter()
        .zip(allowed)
        .filter(|(_, a)| **a > f64::NEG_INFINITY)
        .map(|(c, _)| c + pseudo)
        .sum();
    if total.is_nan() || total <= 0.0 {
        return; // no evidence: keep the row
    }
    for ((o, c), a) in out.iter_mut().zip(counts).zip(allowed) {
        *o = if *a > f64::NEG_INFINITY {
            ((c + pseudo) / total).ln()
        } else {
            f64::NEG_INFINITY
        };
    }
}

impl BaumWelch {
    /// What is wrong with these settings (nothing: empty).
    pub fn problems(&self) -> Vec<String> {
        let mut p = Vec::new();
        if self.iterations == 0 {
            p.push("iterations must be at least 1".into());
        }
        if self.tolerance.is_some_and(|t| !(t >= 0.0 && t.is_finite())) {
            p.push("tolerance must be a finite number ≥ 0".into());
        }
        for (name, v) in [
            ("transition_pseudo_count", self.transition_pseudo_count),
            ("emission_pseudo_count", self.emission_pseudo_count),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                p.push(format!("{name} must be a finite number ≥ 0"));
            }
        }
        if !(self.variance_floor > 0.0 && self.variance_floor.is_finite()) {
            p.push("variance_floor must be positive and finite".into());
        }
        p
    }

    /// Fits `hmm` to `sequences` (flat, `T × dim` each), in place, once the settings
    /// ([`Self::problems`]) and the sequences' lengths are checked; on an error `hmm` is
    /// unchanged.
    pub fn fit(&self, hmm: &mut Hmm, sequences: &[&[f64]]) -> Result<FitReport, HmmError> {
        let problems = self.problems();
        if !problems.is_empty() {
            return Err(HmmError::Settings(problems));
        }
        let dim = hmm.emission.dim().max(1);
        if let Some((sequence, s)) = sequences
            .iter()
            .enumerate()
            .find(|(_, s)| s.len() % dim != 0)
        {
            return Err(HmmError::Ragged {
                sequence,
                values: s.len(),
                dim,
            });
        }
        let mut report = FitReport {
            log_likelihoods: Vec::new(),
            converged: false,
            skipped: 0,
        };
        for iteration in 0..self.iterations {
            let (stats, total, skipped) = self.expect(hmm, sequences);
            report.skipped = skipped;
            self.maximise(hmm, &stats);
            report.log_likelihoods.push(total);
            tracing::debug!(
                iteration = iteration + 1,
                log_likelihood = total,
                "Baum-Welch"
            );
            if let (Some(tol), Some(prev)) =
                (self.tolerance, report.log_likelihoods.iter().rev().nth(1))
                && iteration + 1 < self.iterations
                && total - prev < tol
            {
                report.converged = true;
                break;
            }
        }
        Ok(report)
    }

    fn expect(&self, hmm: &Hmm, sequences: &[&[f64]]) -> (Stats, f64, usize) {
        let n = hmm.states();
        let emit_len = match &hmm.emission {
            Emission::Categorical { log_probs, .. } | Emission::PerDimension { log_probs, .. } => {
                log_probs.len()
            }
            Emission::Gaussian { means, .. } => means.len(),
        };
        let mut stats = Stats {
            start: vec![0.0; n],
            trans: vec![0.0; n * n],
            emit: vec![0.0; emit_len],
            emit2: vec![0.0; emit_len],
            post: vec![0.0; n],
        };
        let dim = hmm.emission.dim().max(1);
        let (mut total, mut skipped) = (0.0, 0);
        for seq in sequences {
            let log_b = hmm.emission_table(seq);
            let frames = log_b.len() / n.max(1);
            if frames == 0 {
                continue;
            }
            let (alpha, ll) = hmm.forward_with(&log_b);
            if ll == f64::NEG_INFINITY || ll < LOG_FLOOR * frames as f64 {
                skipped += 1;
                continue;
            }
            total += ll;
            let beta = hmm.backward_with(&log_b);
            for t in 0..frames {
                for i in 0..n {
                    let gamma = (alpha[t * n + i] + beta[t * n + i] - ll).exp();
                    if t == 0 {
                        stats.start[i] += gamma;
                    }
                    stats.post[i] += gamma;
                    let obs = &seq[t * dim..(t + 1) * dim];
                    match &hmm.emission {
                        Emission::Categorical { symbols, .. } => {
                            if let Some(s) = super::emission::symbol(obs[0], *symbols) {
                                stats.emit[i * symbols + s] += gamma;
                            }
                        }
                        Emission::PerDimension { dims, symbols, .. } => {
                            for (d, &v) in obs.iter().enumerate().take(*dims) {
                                if let Some(s) = super::emission::symbol(v, *symbols) {
                                    stats.emit[(i * dims + d) * symbols + s] += gamma;
                                }
                            }
                        }
                        Emission::Gaussian { dim, .. } => {
                            for (d, &x) in obs.iter().enumerate().take(*dim) {
                                stats.emit[i * dim + d] += gamma * x;
                                stats.emit2[i * dim + d] += gamma * x * x;
                            }
                        }
                    }
                }
                if t + 1 < frames {
                    for i in 0..n {
                        for j in 0..n {
                            let log_xi = alpha[t * n + i]
                                + hmm.log_trans[i * n + j]
                                + log_b[(t + 1) * n + j]
                                + beta[(t + 1) * n + j]
                                - ll;
                            stats.trans[i * n + j] += log_xi.exp();
                        }
                    }
                }
            }
        }
        (stats, total, skipped)
    }

    fn maximise(&self, hmm: &mut Hmm, stats: &Stats) {
        let n = hmm.states();
        let allowed = hmm.log_start.clone();
        normalise_row(
            &stats.start,
            &allowed,
            self.transition_pseudo_count,
            &mut hmm.log_start,
        );
        for i in 0..n {
            let allowed = hmm.log_trans[i * n..(i + 1) * n].to_vec();
            normalise_row(
                &stats.trans[i * n..(i + 1) * n],
                &allowed,
                self.transition_pseudo_count,
                &mut hmm.log_trans[i * n..(i + 1) * n],
            );
        }
        hmm.columns = Columns::new(n, &hmm.log_trans);
        match &mut hmm.emission {
            Emission::Categorical { symbols, log_probs } => {
                let everything = vec![0.0; *symbols];
                for i in 0..n {
                    let row = i * *symbols..(i + 1) * *symbols;
                    normalise_row(
                        &stats.emit[row.clone()],
                        &everything,
                        self.emission_pseudo_count,
                        &mut log_probs[row],
                    );
                }
            }
            Emission::PerDimension {
                dims,
                symbols,
                log_probs,
            } => {
                let everything = vec![0.0; *symbols];
                for row_index in 0..n * *dims {
                    let row = row_index * *symbols..(row_index + 1) * *symbols;
                    normalise_row(
                        &stats.emit[row.clone()],
                        &everything,
                        self.emission_pseudo_count,
                        &mut log_probs[row],
                    );
                }
            }
            Emission::Gaussian {
                dim,
                means,
                variances,
                ..
            } => {
                let d = *dim;
                for i in 0..n {
                    let post = stats.post[i];
                    if post.is_nan() || post <= 0.0 {
                        continue;
                    }
                    for k in 0..d {
                        let m = stats.emit[i * d + k] / post;
                        let c =
                            stats.emit2[i * d + k] - 2.0 * m * stats.emit[i * d + k] + m * m * post;
                        means[i * d + k] = m;
                        variances[i * d + k] = (c / post).max(self.variance_floor);
                    }
                }
            }
        }
        hmm.emission.refresh();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_iteration_does_not_lower_the_likelihood_and_forbidden_moves_stay_forbidden() {
        let mut hmm = Hmm::new(
            &[1.0, 0.0],
            &[0.5, 0.5, 0.0, 1.0],
            Emission::gaussian(1, vec![0.0, 1.0], vec![1.0, 1.0]),
        )
        .unwrap();
        let a: Vec<f64> = (0..40)
            .map(|t| if t < 20 { -1.0 + 0.01 * t as f64 } else { 3.0 })
            .collect();
        let b: Vec<f64> = (0..25)
            .map(|t| if t < 5 { -0.8 } else { 2.9 + 0.01 * t as f64 })
            .collect();
        let bw = BaumWelch {
            tolerance: None,
            iterations: 20,
            ..Default::default()
        };
        let report = bw.fit(&mut hmm, &[&a, &b]).unwrap();
        assert_eq!(report.log_likelihoods.len(), 20);
        for w in report.log_likelihoods.windows(2) {
            assert!(w[1] >= w[0] - 1e-9, "{w:?}");
        }
        assert_eq!(hmm.log_trans()[2], f64::NEG_INFINITY);
        assert_eq!(hmm.log_start()[1], f64::NEG_INFINITY);
        // The live steps' copy by column follows the re-estimated transitions.
        assert_eq!(hmm.columns(), &Columns::new(2, hmm.log_trans()));
        let Emission::Gaussian { means, .. } = &hmm.emission else {
            unreachable!()
        };
        assert!(
            (means[0] + 0.9).abs() < 0.2 && (means[1] - 3.0).abs() < 0.1,
            "{means:?}"
        );
    }

    /// Settings that cannot be fitted with, and sequences that are not whole observations,
    /// are refused before any iteration, with every problem listed, and the model unchanged.
    #[test]
    fn bad_settings_and_ragged_sequences_are_refused_and_leave_the_model_unchanged() {
        let mut hmm = Hmm::new(
            &[0.5, 0.5],
            &[0.5, 0.5, 0.5, 0.5],
            Emission::gaussian(2, vec![0.0, 0.0, 1.0, 1.0], vec![1.0; 4]),
        )
        .unwrap();
        let before = hmm.clone();
        let data = [0.0, 0.1, 1.0, 0.9];
        let bad = BaumWelch {
            iterations: 0,
            tolerance: Some(f64::NAN),
            variance_floor: 0.0,
            ..Default::default()
        };
        match bad.fit(&mut hmm, &[&data]) {
            Err(HmmError::Settings(p)) => assert_eq!(p.len(), 3, "{p:?}"),
            other => panic!("{other:?}"),
        }
        let ragged = [0.0, 0.1, 1.0];
        match BaumWelch::default().fit(&mut hmm, &[&data, &ragged]) {
            Err(HmmError::Ragged {
                sequence,
                values,
                dim,
            }) => {
                assert_eq!((sequence, values, dim), (1, 3, 2))
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(hmm, before);
        assert!(BaumWelch::default().fit(&mut hmm, &[&data]).is_ok());
    }
}
