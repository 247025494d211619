//! Hidden Markov models in log space (METHOD.md §2, thesis §4.3).
//!
//! Written here: no published crate has log-space scoring with forbidden transitions, several
//! emission kinds, an allocation-free incremental forward step and hmmlearn-equivalent
//! Baum-Welch. [`Hmm`] holds `ln` start and transition probabilities (`-inf` = forbidden, as
//! in a left-right model) and an [`Emission`]. Sequences are flat `T × dim` slices.
//!
//! - forward: `α_t(j) = ln Σ_i exp(α_{t−1}(i) + ln A_ij) + ln b_j(o_t)`, `ln P(O) = ln Σ_j exp α_T(j)`;
//! - backward: `β_t(i) = ln Σ_j exp(ln A_ij + ln b_j(o_{t+1}) + β_{t+1}(j))`;
//! - posteriors `γ_t(i) = exp(α_t(i) + β_t(i) − ln P(O))`; Viterbi with max for sum.
//!
//! [`OnlineForward`] is the live form: one frame in, the running `ln P(o_1..o_t)` out, in
//! O(N²) and no allocation.

mod columns;
pub mod emission;
mod outlier;
pub mod train;

pub use columns::Columns;
pub use emission::Emission;

use crate::model::logmath::{ln, log_sum_exp};

/// Why HMM parameters were refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HmmError {
    /// A table has the wrong number of entries.
    #[error("{what} has {found} entries, expected {expected}")]
    Shape {
        /// Which table.
        what: &'static str,
        /// Entries present.
        found: usize,
        /// Entries needed.
        expected: usize,
    },
    /// A probability row does not sum to 1 or has a negative or non-finite entry.
    #[error("{what} row {row} is not a probability distribution (sum {sum})")]
    NotStochastic {
        /// Which table.
        what: &'static str,
        /// The row.
        row: usize,
        /// Its sum.
        sum: f64,
    },
    /// A Gaussian variance is not positive and finite.
    #[error("state {state} has a variance that is not positive and finite")]
    Variance {
        /// The state.
        state: usize,
    },
    /// A variance to add is negative or not finite.
    #[error("a variance to add is negative or not finite")]
    AddedVariance,
    /// Baum-Welch settings that cannot be fitted with, every problem listed.
    #[error("Baum-Welch settings: {}", .0.join("; "))]
    Settings(Vec<String>),
    /// A training sequence is not a whole number of observations.
    #[error("training sequence {sequence} has {values} values, not a multiple of {dim}")]
    Ragged {
        /// Its index.
        sequence: usize,
        /// Its values.
        values: usize,
        /// Values per observation.
        dim: usize,
    },
}

/// An HMM with `states` hidden states.
#[derive(Debug, Clone, PartialEq)]
pub struct Hmm {
    states: usize,
    log_start: Vec<f64>,
    log_trans: Vec<f64>,
    /// `log_trans` by column, for the live steps (rebuilt wherever `log_trans` changes).
    columns: Columns,
    /// What each state emits.
    pub emission: Emission,
}

fn check_rows(what: &'static str, values: &[f64], width: usize) -> Result<(), HmmError> {
    for (row, r) in values.chunks_exact(width).enumerate() {
        let sum: f64 = r.iter().sum();
        if r.iter().any(|p| !(*p >= 0.0 && p.is_finite())) || (sum - 1.0).abs() > 1e-6 {
            return Err(HmmError::NotStochastic { what, row, sum });
        }
    }
    Ok(())
}

impl Hmm {
    /// An HMM from probabilities: `start` (N), `trans` (N × N, row = from state) and an
    /// emission for N states. Rows must sum to 1 (within 1e-6).
    pub fn new(start: &[f64], trans: &[f64], emission: Emission) -> Result<Hmm, HmmError> {
        let n = start.len();
        if trans.len() != n * n {
            return Err(HmmError::Shape {
                what: "transition table",
                found: trans.len(),
                expected: n * n,
            });
        }
        check_rows("start", start, n.max(1))?;
        check_rows("transition", trans, n.max(1))?;
        let expected = match &emission {
            Emission::Categorical { symbols, log_probs } => (log_probs.len(), n * symbols),
            Emission::PerDimension {
                dims,
                symbols,
                log_probs,
            } => (log_probs.len(), n * dims * symbols),
            Emission::Gaussian {
                dim,
                means,
                variances,
                ..
            } => {
                if let Some(i) = variances.iter().position(|v| !(*v > 0.0 && v.is_finite())) {
                    return Err(HmmError::Variance {
                        state: i / dim.max(&1),
                    });
                }
                if means.len() != variances.len() {
                    return Err(HmmError::Shape {
                        what: "variances",
                        found: variances.len(),
                        expected: means.len(),
                    });
                }
                (means.len(), n * dim)
            }
        };
        if expected.0 != expected.1 {
            return Err(HmmError::Shape {
                what: "emission table",
                found: expected.0,
                expected: expected.1,
            });
        }
        if let Emission::Categorical { symbols, log_probs } = &emission {
            let probs: Vec<f64> = log_probs.iter().map(|l| l.exp()).collect();
            check_rows("emission", &probs, (*symbols).max(1))?;
        }
        let log_trans: Vec<f64> = trans.iter().map(|&p| ln(p)).collect();
        Ok(Hmm {
            states: n,
            log_start: start.iter().map(|&p| ln(p)).collect(),
            columns: Columns::new(n, &log_trans),
            log_trans,
            emission,
        })
    }

    /// Number of hidden states.
    pub fn states(&self) -> usize {
        self.states
    }

    /// Adds `extra[d]` to every state's variance in dimension `d` (Gaussian emissions; other
    /// emissions are left as they are): each state's Gaussian convolved with independent
    /// zero-mean noise of those variances, so frames carrying that noise score as the clean
    /// ones would have on average. `extra` must be `dim` long, each value finite and ≥ 0.
    pub fn add_variance(&mut self, extra: &[f64]) -> Result<(), HmmError> {
        if let Emission::Gaussian { dim, variances, .. } = &mut self.emission {
            if extra.len() != *dim {
                return Err(HmmError::Shape {
                    what: "added variances",
                    found: extra.len(),
                    expected: *dim,
                });
            }
            if extra.iter().any(|e| !(*e >= 0.0 && e.is_finite())) {
                return Err(HmmError::AddedVariance);
            }
            for row in variances.chunks_exact_mut((*dim).max(1)) {
                row.iter_mut().zip(extra).for_each(|(v, e)| *v += e);
            }
            self.emission.refresh();
        }
        Ok(())
    }

    /// `ln` start probabilities.
    pub fn log_start(&self) -> &[f64] {
        &self.log_start
    }

    /// `ln` transition probabilities, `N × N`, row = from state.
    pub fn log_trans(&self) -> &[f64] {
        &self.log_trans
    }

    /// The transitions by column, for live steps.
    pub fn columns(&self) -> &Columns {
        &self.columns
    }

    /// Start probabilities.
    pub fn start_probs(&self) -> Vec<f64> {
        self.log_start.iter().map(|l| l.exp()).collect()
    }

    /// Transition probabilities, `N × N`.
    pub fn trans_probs(&self) -> Vec<f64> {
        self.log_trans.iter().map(|l| l.exp()).collect()
    }

    /// Number of frames in a flat sequence.
    fn frames(&self, seq: &[f64]) -> usize {
        seq.len() / self.emission.dim().max(1)
    }

    /// `ln b_j(o_t)` for every frame and state, `T × N`.
    pub fn emission_table(&self, seq: &[f64]) -> Vec<f64> {
        let dim = self.emission.dim().max(1);
        let n = self.states;
        let mut table = Vec::with_capacity(self.frames(seq) * n);
        for obs in seq.chunks_exact(dim) {
            table.extend((0..n).map(|j| self.emission.log_prob(j, obs)));
        }
        table
    }

    /// Forward lattice `α` (`T × N`) and `ln P(O)` from an emission table.
    pub fn forward_with(&self, log_b: &[f64]) -> (Vec<f64>, f64) {
        let n = self.states;
        let frames = log_b.len() / n.max(1);
        let mut alpha = vec![f64::NEG_INFINITY; frames * n];
        if frames == 0 {
            return (alpha, 0.0);
        }
        for j in 0..n {
            alpha[j] = self.log_start[j] + log_b[j];
        }
        let mut terms = vec![0.0; n];
        for t in 1..frames {
            let (past, now) = alpha.split_at_mut(t * n);
            let prev = &past[(t - 1) * n..];
            for j in 0..n {
                for i in 0..n {
                    terms[i] = prev[i] + self.log_trans[i * n + j];
                }
                now[j] = log_sum_exp(&terms) + log_b[t * n + j];
            }
        }
        let total = log_sum_exp(&alpha[(frames - 1) * n..]);
        (alpha, total)
    }

    /// Backward lattice `β` (`T × N`) from an emission table.
    pub fn backward_with(&self, log_b: &[f64]) -> Vec<f64> {
        let n = self.states;
        let frames = log_b.len() / n.max(1);
        let mut beta = vec![0.0; frames * n];
        let mut terms = vec![0.0; n];
        for t in (0..frames.saturating_sub(1)).rev() {
            for i in 0..n {
                for j in 0..n {
                    terms[j] =
                        self.log_trans[i * n + j] + log_b[(t + 1) * n + j] + beta[(t + 1) * n + j];
                }
                beta[t * n + i] = log_sum_exp(&terms);
            }
        }
        beta
    }

    /// `ln P(O)` of a flat sequence (0 for an empty one).
    pub fn log_likelihood(&self, seq: &[f64]) -> f64 {
        self.forward_with(&self.emission_table(seq)).1
    }

    /// State posteriors `γ` (`T × N`, each row sums to 1).
    pub fn posteriors(&self, seq: &[f64]) -> Vec<f64> {
        let log_b = self.emission_table(seq);
        let (alpha, total) = self.forward_with(&log_b);
        let beta = self.backward_with(&log_b);
        alpha
            .iter()
            .zip(&beta)
            .map(|(a, b)| (a + b - total).exp())
            .collect()
    }

    /// The most likely state path and its log-probability.
    pub fn viterbi(&self, seq: &[f64]) -> (Vec<usize>, f64) {
        let n = self.states;
        let log_b = self.emission_table(seq);
        let frames = log_b.len() / n.max(1);
        if frames == 0 || n == 0 {
            return (Vec::new(), 0.0);
        }
        let mut delta: Vec<f64> = (0..n).map(|j| self.log_start[j] + log_b[j]).collect();
        let mut next = vec![0.0; n];
        let mut back = vec![0usize; frames * n];
        for t in 1..frames {
            for j in 0..n {
                let (best, score) = (0..n)
                    .map(|i| (i, delta[i] + self.log_trans[i * n + j]))
                    .fold((0, f64::NEG_INFINITY), |b, c| if c.1 > b.1 { c } else { b });
                back[t * n + j] = best;
                next[j] = score + log_b[t * n + j];
            }
            std::mem::swap(&mut delta, &mut next);
        }
        let (mut state, score) = delta
            .iter()
            .copied()
            .enumerate()
            .fold((0, f64::NEG_INFINITY), |b, c| if c.1 > b.1 { c } else { b });
        let mut path = vec![0; frames];
        for t in (0..frames).rev() {
            path[t] = state;
            state = back[t * n + state];
        }
        (path, score)
    }
}

impl Hmm {
    /// Draws a state path and observations of `frames` frames (for tests and synthetic
    /// streams). Gaussian values use the Box-Muller transform.
    pub fn sample(&self, frames: usize, rng: &mut impl rand::RngExt) -> (Vec<usize>, Vec<f64>) {
        let draw = |weights: &mut dyn Iterator<Item = f64>, rng: &mut dyn FnMut() -> f64| {
            let mut target = rng();
            let mut last = 0;
            for (i, w) in weights.enumerate() {
                last = i;
                target -= w;
                if target < 0.0 {
                    return i;
                }
            }
            last
        };
        let mut uniform = || rng.random::<f64>();
        let n = self.states;
        let mut states = Vec::with_capacity(frames);
        let mut values = Vec::with_capacity(frames * self.emission.dim());
        for t in 0..frames {
            let state = if t == 0 {
                draw(&mut self.log_start.iter().map(|l| l.exp()), &mut uniform)
            } else {
                let from = states[t - 1];
                draw(
                    &mut self.log_trans[from * n..(from + 1) * n]
                        .iter()
                        .map(|l| l.exp()),
                    &mut uniform,
                )
            };
            states.push(state);
            match &self.emission {
                Emission::Categorical { symbols, log_probs } => {
                    let row = &log_probs[state * symbols..(state + 1) * symbols];
                    values.push(draw(&mut row.iter().map(|l| l.exp()), &mut uniform) as f64);
                }
                Emission::PerDimension {
                    dims,
                    symbols,
                    log_probs,
                } => {
                    for d in 0..*dims {
                        let base = (state * dims + d) * symbols;
                        let row = &log_probs[base..base + symbols];
                        values.push(draw(&mut row.iter().map(|l| l.exp()), &mut uniform) as f64);
                    }
                }
                Emission::Gaussian {
                    dim,
                    means,
                    variances,
                    ..
                } => {
                    for d in 0..*dim {
                        let (u1, u2) = (1.0 - uniform(), uniform());
                        let z = (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
                        values.push(means[state * dim + d] + z * variances[state * dim + d].sqrt());
                    }
                }
            }
        }
        (states, values)
    }
}

/// The incremental forward pass for a live stream: normalised `α` plus the accumulated log
/// scale, so it never underflows however long the stream runs.
///
/// It sums over the model's allowed transitions only ([`Columns`]): the same result to the bit.
#[derive(Debug, Clone)]
pub struct OnlineForward {
    alpha: Vec<f64>,
    next: Vec<f64>,
    terms: Vec<f64>,
    log_likelihood: f64,
    frames: usize,
}

impl OnlineForward {
    /// A forward pass for `hmm`, before any frame.
    pub fn new(hmm: &Hmm) -> OnlineForward {
        let n = hmm.states();
        OnlineForward {
            alpha: vec![0.0; n],
            next: vec![0.0; n],
            terms: vec![0.0; n],
            log_likelihood: 0.0,
            frames: 0,
        }
    }

    /// Forgets every frame.
    pub fn reset(&mut self) {
        self.frames = 0;
        self.log_likelihood = 0.0;
    }

    /// Frames seen since the last reset.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// `ln P(o_1 … o_t)` so far.
    pub fn log_likelihood(&self) -> f64 {
        self.log_likelihood
    }

    /// Takes one frame; returns `ln P(o_1 … o_t)`. Allocates nothing.
    pub fn step(&mut self, hmm: &Hmm, obs: &[f64]) -> f64 {
        self.step_by(hmm, |j| hmm.emission.log_prob(j, obs))
    }

    /// [`Self::step`] with the frame's emission log-probabilities already computed (state
    /// order, as `hmm.emission.log_prob` gives them): the same result to the bit.
    pub fn step_emitted(&mut self, hmm: &Hmm, log_probs: &[f64]) -> f64 {
        self.step_by(hmm, |j| log_probs[j])
    }

    fn step_by(&mut self, hmm: &Hmm, emission: impl Fn(usize) -> f64) -> f64 {
        for (j, column) in hmm.columns.allowed().enumerate() {
            let prior = if self.frames == 0 {
                hmm.log_start[j]
            } else {
                let terms = &mut self.terms[..column.len()];
                for (term, &(i, into)) in terms.iter_mut().zip(column) {
                    *term = self.alpha[i] + into;
                }
                log_sum_exp(terms)
            };
            self.next[j] = prior + emission(j);
        }
        let scale = log_sum_exp(&self.next);
        if scale == f64::NEG_INFINITY {
            // Impossible under this model (forbidden transitions only): stay impossible.
            self.log_likelihood = f64::NEG_INFINITY;
            self.alpha.copy_from_slice(&self.next);
        } else {
            for (a, x) in self.alpha.iter_mut().zip(&self.next) {
                *a = x - scale;
            }
            self.log_likelihood += scale;
        }
        self.frames += 1;
        self.log_likelihood
    }
}

#[cfg(test)]
mod tests;
