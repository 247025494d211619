//! HMM emission distributions: what a hidden state says about one frame's observation.
//!
//! Every observation is one frame as `&[f64]`: a symbol index for the single categorical
//! (`[s]`), one symbol per dimension for the per-dimension categorical, or the values for the
//! diagonal Gaussian. Categorical log-probabilities below [`LOG_FLOOR`] (zeros, unseen or
//! out-of-range symbols) are raised to it, so no score is ever `-inf` or `NaN`. Gaussian
//! densities are never zero and are not floored (a far-off frame keeps its finite score, so
//! models still rank); only a NaN observation scores the floor.

use crate::model::logmath::LOG_FLOOR;

const LN_2PI: f64 = 1.837_877_066_409_345_5;

/// An emission distribution for every state of one HMM.
#[derive(Debug, Clone, PartialEq)]
pub enum Emission {
    /// One categorical over `symbols` per state; an observation is `[symbol]`.
    Categorical {
        /// Alphabet size.
        symbols: usize,
        /// `ln P(symbol | state)`, `states × symbols`, row-major.
        log_probs: Vec<f64>,
    },
    /// Independent categoricals per dimension (the thesis's quantised velocities): an
    /// observation is `[s_0, …, s_{dims−1}]`, each below `symbols`.
    PerDimension {
        /// Dimensions per frame.
        dims: usize,
        /// Alphabet size of every dimension.
        symbols: usize,
        /// `ln P(s_d = k | state)`, `states × dims × symbols`, row-major.
        log_probs: Vec<f64>,
    },
    /// A Gaussian with diagonal covariance per state.
    Gaussian {
        /// Dimensions per frame.
        dim: usize,
        /// Means, `states × dim`.
        means: Vec<f64>,
        /// Variances, `states × dim`.
        variances: Vec<f64>,
        /// `−½ Σ_d ln(2π σ²_d)` per state, kept in step with `variances`.
        log_norm: Vec<f64>,
        /// `1 / σ²`, `states × dim`, kept in step with `variances` (a multiply per value
        /// instead of a divide when scoring).
        precisions: Vec<f64>,
    },
}

/// `Σ_d (x_d − μ_d)² · p_d`, summed in four interleaved lanes so the compiler can use SIMD
/// (the order of the additions differs from a plain left-to-right sum by rounding only).
///
/// Built twice, for plain x86-64 (two lanes a register) and with AVX (the four in one), and the
/// AVX build taken where the CPU has it (`multiversion` checks once): the same operations on
/// the same lanes in the same order, so the same bits (`tests/replay_golden.rs` passes byte
/// for byte with either), for fewer instructions. FMA is left out: a fused multiply-add rounds
/// once where this rounds twice.
#[multiversion::multiversion(targets("x86_64+avx"))]
fn weighted_squares(x: &[f64], mean: &[f64], precision: &[f64]) -> f64 {
    let mut lanes = [0.0; 4];
    let (xs, ms, ps) = (
        x.chunks_exact(4),
        mean.chunks_exact(4),
        precision.chunks_exact(4),
    );
    let (x_rest, m_rest, p_rest) = (xs.remainder(), ms.remainder(), ps.remainder());
    for ((x, m), p) in xs.zip(ms).zip(ps) {
        for k in 0..4 {
            let d = x[k] - m[k];
            lanes[k] += d * d * p[k];
        }
    }
    let mut rest = 0.0;
    for ((x, m), p) in x_rest.iter().zip(m_rest).zip(p_rest) {
        let d = x - m;
        rest += d * d * p;
    }
    // The lanes leave the loop as they are (`black_box` returns its argument unchanged).
    // Without it the compiler plans the final pairing (0 with 1, 2 with 3) into the loop and
    // shuffles the lanes across registers at every step: 23 instructions per four values
    // instead of 17, for the same sums.
    let lanes = std::hint::black_box(lanes);
    (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]) + rest
}

/// One state's diagonal-Gaussian `ln` density of `x` (its mean, precisions and normalising
/// term given). A density is never zero: far-off frames keep their (very negative) finite
/// score, so models still rank; only a NaN observation falls to the floor.
#[inline]
fn gaussian_score(log_norm: f64, x: &[f64], mean: &[f64], precision: &[f64]) -> f64 {
    let score = log_norm - 0.5 * weighted_squares(x, mean, precision);
    if score.is_nan() { LOG_FLOOR } else { score }
}

/// A symbol index from an observation value (`None` when not a valid index below `limit`).
#[inline]
pub fn symbol(value: f64, limit: usize) -> Option<usize> {
    (value >= 0.0 && value < limit as f64 && value.fract() == 0.0).then_some(value as usize)
}

impl Emission {
    /// A diagonal Gaussian emission from means and variances (`states × dim` each).
    pub fn gaussian(dim: usize, means: Vec<f64>, variances: Vec<f64>) -> Emission {
        let log_norm = variances
            .chunks_exact(dim.max(1))
            .map(|v| -0.5 * v.iter().map(|s| LN_2PI + s.ln()).sum::<f64>())
            .collect();
        let precisions = variances.iter().map(|v| 1.0 / v).collect();
        Emission::Gaussian {
            dim,
            means,
            variances,
            log_norm,
            precisions,
        }
    }

    /// Recomputes the Gaussian normalisers after the variances changed.
    pub(super) fn refresh(&mut self) {
        if let Emission::Gaussian {
            dim,
            means,
            variances,
            ..
        } = self
        {
            *self = Emission::gaussian(*dim, std::mem::take(means), std::mem::take(variances));
        }
    }

    /// Values per observation frame.
    pub fn dim(&self) -> usize {
        match self {
            Emission::Categorical { .. } => 1,
            Emission::PerDimension { dims, .. } => *dims,
            Emission::Gaussian { dim, .. } => *dim,
        }
    }

    /// `ln P(observation | state)`, at least [`LOG_FLOOR`].
    #[inline]
    pub fn log_prob(&self, state: usize, obs: &[f64]) -> f64 {
        let raw = match self {
            Emission::Categorical { symbols, log_probs } => match symbol(obs[0], *symbols) {
                Some(s) => log_probs[state * symbols + s],
                None => LOG_FLOOR,
            },
            Emission::PerDimension {
                dims,
                symbols,
                log_probs,
            } => {
                let base = state * dims * symbols;
                obs.iter()
                    .take(*dims)
                    .enumerate()
                    .map(|(d, &v)| match symbol(v, *symbols) {
                        Some(s) => log_probs[base + d * symbols + s].max(LOG_FLOOR),
                        None => LOG_FLOOR,
                    })
                    .sum()
            }
            Emission::Gaussian {
                dim,
                means,
                log_norm,
                precisions,
                ..
            } => {
                let n = (*dim).min(obs.len());
                let m = &means[state * dim..state * dim + n];
                let p = &precisions[state * dim..state * dim + n];
                return gaussian_score(log_norm[state], &obs[..n], m, p);
            }
        };
        // `max` also turns a NaN into the floor.
        raw.max(LOG_FLOOR)
    }

    /// [`Self::log_prob`] of every state, into `out` (one slot a state): the same values, with
    /// the kind matched and the tables sliced once rather than once a state.
    pub fn log_probs(&self, obs: &[f64], out: &mut [f64]) {
        let Emission::Gaussian {
            dim,
            means,
            log_norm,
            precisions,
            ..
        } = self
        else {
            for (state, slot) in out.iter_mut().enumerate() {
                *slot = self.log_prob(state, obs);
            }
            return;
        };
        let (width, n) = ((*dim).max(1), (*dim).min(obs.len()));
        let states = means
            .chunks_exact(width)
            .zip(precisions.chunks_exact(width));
        for (((m, p), norm), slot) in states.zip(log_norm).zip(out) {
            *slot = gaussian_score(*norm, &obs[..n], &m[..n], &p[..n]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_states_log_probs_at_once_are_each_states_log_prob_to_the_bit() {
        let dim = 7; // one chunk of four and a remainder of three
        let means: Vec<f64> = (0..3 * dim).map(|k| (k as f64 * 0.37).sin()).collect();
        let variances: Vec<f64> = (0..3 * dim).map(|k| 0.2 + (k % 5) as f64 * 0.1).collect();
        let gaussian = Emission::gaussian(dim, means, variances);
        let categorical = Emission::Categorical {
            symbols: 2,
            log_probs: vec![-0.1, -2.4, -1.2, -0.4, -0.7, -0.7],
        };
        let frames: [&[f64]; 4] = [
            &[0.3, -1.0, 2.0, 0.5, 0.0, 1.5, -0.2],
            &[1e3, -1.0, 2.0, 0.5, 0.0, 1.5, -0.2],
            &[0.3, f64::NAN, 2.0, 0.5, 0.0, 1.5, -0.2],
            &[1.0, 0.0, 1.0],
        ];
        for emission in [&gaussian, &categorical] {
            for obs in frames {
                let mut all = [0.0; 3];
                emission.log_probs(obs, &mut all);
                for (state, got) in all.iter().enumerate() {
                    let one = emission.log_prob(state, obs);
                    assert_eq!(got.to_bits(), one.to_bits(), "state {state} of {obs:?}");
                }
            }
        }
    }
}
