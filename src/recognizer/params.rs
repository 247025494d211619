//! The stored form of HMMs and observation encoders: plain probabilities and numbers, the
//! JSON schema `motif model export --json` writes.
//!
//! An HMM is `{"start": [p…], "transitions": [[p…]…], "emission": E}` where `E` is one of
//! - `{"type": "categorical", "probs": [[p per symbol] per state]}`;
//! - `{"type": "per_dimension", "dims": D, "symbols": K, "probs": [[[p per symbol] per dim] per state]}`;
//! - `{"type": "gaussian", "means": [[μ per dim] per state], "variances": [[σ² …] …]}`.
//!
//! Probabilities, not logs: a forbidden transition is `0`.

use serde::{Deserialize, Serialize};

use crate::model::hmm::{Emission, Hmm, HmmError};
use crate::transforms::features::Unit;
use crate::transforms::quantize::{Codebook, FixedBins};

/// A stored emission distribution.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum EmissionParams {
    /// One categorical per state.
    Categorical {
        /// `[state][symbol]` probabilities.
        probs: Vec<Vec<f64>>,
    },
    /// Independent categoricals per dimension.
    PerDimension {
        /// Dimensions per frame.
        dims: usize,
        /// Symbols per dimension.
        symbols: usize,
        /// `[state][dim][symbol]` probabilities.
        probs: Vec<Vec<Vec<f64>>>,
    },
    /// Diagonal Gaussian per state.
    Gaussian {
        /// `[state][dim]` means.
        means: Vec<Vec<f64>>,
        /// `[state][dim]` variances.
        variances: Vec<Vec<f64>>,
    },
}

/// A stored HMM.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HmmParams {
    /// Start probabilities per state.
    pub start: Vec<f64>,
    /// `[from][to]` transition probabilities.
    pub transitions: Vec<Vec<f64>>,
    /// What each state emits.
    pub emission: EmissionParams,
}

fn exp_rows(values: &[f64], width: usize) -> Vec<Vec<f64>> {
    values
        .chunks_exact(width.max(1))
        .map(|r| r.iter().map(|l| l.exp()).collect())
        .collect()
}

impl HmmParams {
    /// The stored form of `hmm`.
    pub fn from_hmm(hmm: &Hmm) -> HmmParams {
        let n = hmm.states();
        let emission = match &hmm.emission {
            Emission::Categorical { symbols, log_probs } => EmissionParams::Categorical {
                probs: exp_rows(log_probs, *symbols),
            },
            Emission::PerDimension {
                dims,
                symbols,
                log_probs,
            } => EmissionParams::PerDimension {
                dims: *dims,
                symbols: *symbols,
                probs: log_probs
                    .chunks_exact((dims * symbols).max(1))
                    .map(|state| exp_rows(state, *symbols))
                    .collect(),
            },
            Emission::Gaussian {
                dim,
                means,
                variances,
                ..
            } => EmissionParams::Gaussian {
                means: means
                    .chunks_exact((*dim).max(1))
                    .map(<[f64]>::to_vec)
                    .collect(),
                variances: variances
                    .chunks_exact((*dim).max(1))
                    .map(<[f64]>::to_vec)
                    .collect(),
            },
        };
        HmmParams {
            start: hmm.start_probs(),
            transitions: exp_rows(hmm.log_trans(), n),
            emission,
        }
    }

    /// The runtime HMM, checking every table's shape and that rows are distributions.
    pub fn to_hmm(&self) -> Result<Hmm, HmmError> {
        let n = self.start.len();
        let ragged = |what, rows: &[Vec<f64>], width: usize| {
            rows.iter()
                .find(|r| r.len() != width)
                .map(|r| HmmError::Shape {
                    what,
                    found: r.len(),
                    expected: width,
                })
        };
        if let Some(e) = ragged("transition row", &self.transitions, n) {
            return Err(e);
        }
        let trans: Vec<f64> = self.transitions.concat();
        let ln = |p: &f64| if *p > 0.0 { p.ln() } else { f64::NEG_INFINITY };
        let emission = match &self.emission {
            EmissionParams::Categorical { probs } => {
                let symbols = probs.first().map_or(0, Vec::len);
                if let Some(e) = ragged("emission row", probs, symbols) {
                    return Err(e);
                }
                Emission::Categorical {
                    symbols,
                    log_probs: probs.concat().iter().map(ln).collect(),
                }
            }
            EmissionParams::PerDimension {
                dims,
                symbols,
                probs,
            } => {
                for state in probs {
                    if state.len() != *dims {
                        return Err(HmmError::Shape {
                            what: "emission dimensions",
                            found: state.len(),
                            expected: *dims,
                        });
                    }
                    if let Some(e) = ragged("emission row", state, *symbols) {
                        return Err(e);
                    }
                }
                let flat: Vec<f64> = probs.iter().flatten().flatten().map(ln).collect();
                Emission::PerDimension {
                    dims: *dims,
                    symbols: *symbols,
                    log_probs: flat,
                }
            }
            EmissionParams::Gaussian { means, variances } => {
                let dim = means.first().map_or(0, Vec::len);
                if let Some(e) = ragged("means row", means, dim)
                    .or_else(|| ragged("variances row", variances, dim))
                {
                    return Err(e);
                }
                Emission::gaussian(dim, means.concat(), variances.concat())
            }
        };
        Hmm::new(&self.start, &trans, emission)
    }
}

/// How a feature row becomes an HMM observation, fitted on the training data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum EncoderParams {
    /// `(x − mean) / std` per column (Gaussian emissions).
    Standardize {
        /// Column means.
        mean: Vec<f64>,
        /// Column standard deviations (> 0).
        std: Vec<f64>,
    },
    /// Standardise, then the nearest k-means centroid (categorical emissions).
    Codebook {
        /// Column means.
        mean: Vec<f64>,
        /// Column standard deviations.
        std: Vec<f64>,
        /// `[symbol][dim]` centroids in standardised units.
        centroids: Vec<Vec<f64>>,
    },
    /// The thesis's fixed bins per column (per-dimension categorical emissions).
    Bins {
        /// Bin width for deg/s columns.
        angular_step: f64,
        /// Bin width for other columns.
        linear_step: f64,
        /// Bins are clamped to ±max_bin.
        max_bin: i32,
        /// Whether each column is angular.
        angular: Vec<bool>,
    },
}

/// A ready encoder.
#[derive(Debug, Clone)]
pub enum Encoder {
    /// See [`EncoderParams::Standardize`].
    Standardize {
        /// Column means.
        mean: Vec<f64>,
        /// Column standard deviations.
        std: Vec<f64>,
    },
    /// See [`EncoderParams::Codebook`].
    Codebook {
        /// Column means.
        mean: Vec<f64>,
        /// Column standard deviations.
        std: Vec<f64>,
        /// The centroids.
        codebook: Codebook,
    },
    /// See [`EncoderParams::Bins`].
    Bins {
        /// The bins.
        bins: FixedBins,
        /// Whether each column is angular.
        angular: Vec<bool>,
    },
}

impl Encoder {
    /// Values per encoded frame.
    pub fn dim(&self, columns: usize) -> usize {
        match self {
            Encoder::Codebook { .. } => 1,
            Encoder::Standardize { .. } | Encoder::Bins { .. } => columns,
        }
    }

    /// Appends the observation for one feature row to `out`.
    pub fn encode(&self, row: &[f64], out: &mut Vec<f64>) {
        match self {
            Encoder::Standardize { mean, std } => {
                out.extend(row.iter().zip(mean).zip(std).map(|((x, m), s)| (x - m) / s));
            }
            Encoder::Codebook {
                mean,
                std,
                codebook,
            } => {
                // Nearest centroid to the standardised row, without a scratch buffer.
                let mut best = (0, f64::INFINITY);
                for (k, c) in codebook
                    .centroids()
                    .chunks_exact(codebook.dim())
                    .enumerate()
                {
                    let d: f64 = row
                        .iter()
                        .zip(mean)
                        .zip(std)
                        .zip(c)
                        .map(|(((x, m), s), c)| ((x - m) / s - c).powi(2))
                        .sum();
                    if d < best.1 {
                        best = (k, d);
                    }
                }
                out.push(best.0 as f64);
            }
            Encoder::Bins { bins, angular } => {
                let unit = |a: bool| crate::transforms::features::Column {
                    name: String::new(),
                    unit: if a { Unit::DegPerSec } else { Unit::CmPerSec },
                };
                out.extend(
                    row.iter()
                        .zip(angular)
                        .map(|(v, a)| bins.symbol(*v, &unit(*a)) as f64),
                );
            }
        }
    }

    /// The stored form.
    pub fn params(&self) -> EncoderParams {
        match self {
            Encoder::Standardize { mean, std } => EncoderParams::Standardize {
                mean: mean.clone(),
                std: std.clone(),
            },
            Encoder::Codebook {
                mean,
                std,
                codebook,
            } => EncoderParams::Codebook {
                mean: mean.clone(),
                std: std.clone(),
                centroids: codebook
                    .centroids()
                    .chunks_exact(codebook.dim())
                    .map(<[f64]>::to_vec)
                    .collect(),
            },
            Encoder::Bins { bins, angular } => EncoderParams::Bins {
                angular_step: bins.angular_step,
                linear_step: bins.linear_step,
                max_bin: bins.max_bin,
                angular: angular.clone(),
            },
        }
    }

    /// The encoder from its stored form (`columns` feature columns), or what is wrong.
    pub fn from_params(params: &EncoderParams, columns: usize) -> Result<Encoder, String> {
        let check = |mean: &Vec<f64>, std: &Vec<f64>| {
            if mean.len() != columns || std.len() != columns {
                Err(format!(
                    "encoder has {} means and {} deviations for {columns} feature columns",
                    mean.len(),
                    std.len()
                ))
            } else if std.iter().any(|s| !(*s > 0.0 && s.is_finite())) {
                Err("encoder has a non-positive standard deviation".to_string())
            } else {
                Ok(())
            }
        };
        Ok(match params {
            EncoderParams::Standardize { mean, std } => {
                check(mean, std)?;
                Encoder::Standardize {
                    mean: mean.clone(),
                    std: std.clone(),
                }
            }
            EncoderParams::Codebook {
                mean,
                std,
                centroids,
            } => {
                check(mean, std)?;
                let codebook = Codebook::from_parts(columns, centroids.concat())
                    .filter(|_| centroids.iter().all(|c| c.len() == columns))
                    .ok_or("codebook centroids do not match the feature columns")?;
                Encoder::Codebook {
                    mean: mean.clone(),
                    std: std.clone(),
                    codebook,
                }
            }
            EncoderParams::Bins {
                angular_step,
                linear_step,
                max_bin,
                angular,
            } => {
                if angular.len() != columns
                    || angular_step.is_nan()
                    || *angular_step <= 0.0
                    || linear_step.is_nan()
                    || *linear_step <= 0.0
                    || *max_bin < 1
                {
                    return Err("bin settings do not match the feature columns".into());
                }
                Encoder::Bins {
                    bins: FixedBins {
                        angular_step: *angular_step,
                        linear_step: *linear_step,
                        max_bin: *max_bin,
                    },
                    angular: angular.clone(),
                }
            }
        })
    }
}
