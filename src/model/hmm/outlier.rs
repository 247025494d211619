//! The outlier state ([`Hmm::with_outlier_state`]): one more state that explains frames unlike
//! any the model was trained on, used by the background model so that noise and glitches stay
//! out of the action models.

use super::emission::Emission;
use super::{Hmm, HmmError};

impl Hmm {
    /// This HMM with one more state, an *outlier* state that explains frames unlike any the
    /// model was trained on (tracking glitches, noise): it emits a broad Gaussian of
    /// `variances` around `means` (one value per dimension), or a uniform categorical for
    /// discrete emissions (`means` and `variances` unused). Every state moves to it with
    /// probability `enter` (its other transitions scaled by `1 − enter`); it stays with
    /// probability ½ and otherwise returns as the model starts. The start probability of the
    /// new state is `enter` too.
    pub fn with_outlier_state(
        &self,
        means: &[f64],
        variances: &[f64],
        enter: f64,
    ) -> Result<Hmm, HmmError> {
        let n = self.states;
        let start = self.start_probs();
        let trans = self.trans_probs();
        let mut new_start: Vec<f64> = start.iter().map(|p| p * (1.0 - enter)).collect();
        new_start.push(enter);
        let mut new_trans = Vec::with_capacity((n + 1) * (n + 1));
        for row in trans.chunks_exact(n.max(1)) {
            new_trans.extend(row.iter().map(|p| p * (1.0 - enter)));
            new_trans.push(enter);
        }
        new_trans.extend(start.iter().map(|p| 0.5 * p));
        new_trans.push(0.5);
        let emission = match &self.emission {
            Emission::Gaussian {
                dim,
                means: m,
                variances: v,
                ..
            } => {
                if means.len() != *dim || variances.len() != *dim {
                    return Err(HmmError::Shape {
                        what: "outlier state",
                        found: means.len().min(variances.len()),
                        expected: *dim,
                    });
                }
                Emission::gaussian(
                    *dim,
                    [m.as_slice(), means].concat(),
                    [v.as_slice(), variances].concat(),
                )
            }
            Emission::Categorical { symbols, log_probs } => Emission::Categorical {
                symbols: *symbols,
                log_probs: [
                    log_probs.as_slice(),
                    &vec![-(*symbols as f64).ln(); *symbols],
                ]
                .concat(),
            },
            Emission::PerDimension {
                dims,
                symbols,
                log_probs,
            } => Emission::PerDimension {
                dims: *dims,
                symbols: *symbols,
                log_probs: [
                    log_probs.as_slice(),
                    &vec![-(*symbols as f64).ln(); dims * symbols],
                ]
                .concat(),
            },
        };
        Hmm::new(&new_start, &new_trans, emission)
    }

    /// [`Self::with_outlier_state`] around the mean of `sequences` (flat, `dim` values a frame),
    /// `spread` times their standard deviation per dimension (Gaussian emissions; discrete ones
    /// get a uniform state).
    pub fn with_outlier_from(
        &self,
        sequences: &[Vec<f64>],
        dim: usize,
        spread: f64,
        enter: f64,
    ) -> Result<Hmm, HmmError> {
        let (mut means, mut variances) = (vec![0.0; dim], vec![0.0; dim]);
        if matches!(self.emission, Emission::Gaussian { .. }) {
            let mut n = 0.0;
            for row in sequences.iter().flat_map(|s| s.chunks_exact(dim.max(1))) {
                n += 1.0;
                for (d, x) in row.iter().enumerate() {
                    let delta = x - means[d];
                    means[d] += delta / n;
                    variances[d] += delta * (x - means[d]);
                }
            }
            let scale = spread * spread / f64::max(n, 1.0);
            variances
                .iter_mut()
                .for_each(|v| *v = (*v * scale).max(spread * spread * 1e-6));
        }
        self.with_outlier_state(&means, &variances, enter)
    }
}
