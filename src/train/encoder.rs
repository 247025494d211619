//! The encoder between feature rows and the HMMs' observations, fitted on every training row:
//! the standardisation (mean and standard deviation per column), then, for discrete models, a
//! k-means codebook or fixed bins.

use super::config::EmissionConfig;
use super::config::ModelConfig;
use super::data::Rows;
use super::error::TrainError;
use crate::recognizer::params::Encoder;
use crate::transforms::quantize::{Codebook, FixedBins};

/// Each column's mean and standard deviation over the training rows (1 where a column is
/// constant).
#[derive(Debug, Clone)]
pub(super) struct Standardisation {
    pub mean: Vec<f64>,
    pub std: Vec<f64>,
}

impl Standardisation {
    pub(super) fn of(rows: &[Rows], columns: usize) -> Standardisation {
        let count = rows
            .iter()
            .map(|r| r.1.len() / columns)
            .sum::<usize>()
            .max(1) as f64;
        let mut mean = vec![0.0; columns];
        for (_, r, _) in rows {
            for row in r.chunks_exact(columns) {
                mean.iter_mut().zip(row).for_each(|(m, x)| *m += x / count);
            }
        }
        let mut var = vec![0.0; columns];
        for (_, r, _) in rows {
            for row in r.chunks_exact(columns) {
                var.iter_mut()
                    .zip(row)
                    .zip(&mean)
                    .for_each(|((v, x), m)| *v += (x - m).powi(2) / count);
            }
        }
        let std = var
            .iter()
            .map(|v| if *v > 1e-12 { v.sqrt() } else { 1.0 })
            .collect();
        Standardisation { mean, std }
    }

    /// `rows` (row after row), standardised.
    pub(super) fn apply(&self, rows: &[f64]) -> Vec<f64> {
        rows.chunks_exact(self.mean.len())
            .flat_map(|row| {
                row.iter()
                    .zip(&self.mean)
                    .zip(&self.std)
                    .map(|((x, m), s)| (x - m) / s)
            })
            .collect()
    }
}

/// The encoder `model.emission` asks for, and its symbol count (0 for Gaussian models);
/// `angular` says which columns are angular velocities (for fixed bins).
pub(super) fn fit(
    model: &ModelConfig,
    rows: &[Rows],
    columns: usize,
    z: &Standardisation,
    angular: Vec<bool>,
) -> Result<(Encoder, usize), TrainError> {
    let (mean, std) = (z.mean.clone(), z.std.clone());
    Ok(match model.emission {
        EmissionConfig::Gaussian { .. } => (Encoder::Standardize { mean, std }, 0),
        EmissionConfig::Codebook { symbols, .. } => {
            // k-means on standardised rows (every 4th row keeps it quick on large sets).
            let mut sample = Vec::new();
            for (_, r, _) in rows {
                for row in r.chunks_exact(columns).step_by(4) {
                    sample.extend(
                        row.iter()
                            .zip(&mean)
                            .zip(&std)
                            .map(|((x, m), s)| (x - m) / s),
                    );
                }
            }
            let codebook = Codebook::fit(&sample, columns, symbols, 25, model.seed)
                .ok_or_else(|| TrainError::Empty("the codebook".into()))?;
            (
                Encoder::Codebook {
                    mean,
                    std,
                    codebook,
                },
                symbols,
            )
        }
        EmissionConfig::Bins { step, max_bin, .. } => (
            Encoder::Bins {
                bins: FixedBins {
                    angular_step: step,
                    linear_step: step,
                    max_bin,
                },
                angular,
            },
            (2 * max_bin + 1) as usize,
        ),
    })
}
