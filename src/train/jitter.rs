//! `model.jitter`: the variance that a capture's frame-to-frame jitter adds to each feature
//! column, for widening every trained Gaussian state by it
//! ([`crate::model::hmm::Hmm::add_variance`]).
//!
//! Jitter is white noise of standard deviation `j` on every measured angle (degrees) and
//! position (centimetres), frame by frame at the model's rate. What it does to a column depends
//! on the column's quantity: a position in leg lengths gets `(j / L)²` (L the leg length in
//! cm); a velocity, a backward difference times the frame rate, gets `2 (j · fps)²` in its own
//! unit (`/ L²` in leg lengths per second). Whole-body speeds are treated as velocities. In
//! standardised units each is divided by the column's variance.

use crate::transforms::features::{Column, Unit};

/// The variance, in standardised units, that jitter of `jitter` (deg, cm a frame at `fps`)
/// adds to each column of standard deviation `std` (the column's own unit). `leg_cm` is the
/// leg length, in centimetres, that position features were scaled by.
pub fn column_variances(
    columns: &[Column],
    std: &[f64],
    jitter: f64,
    fps: f64,
    leg_cm: f64,
) -> Vec<f64> {
    columns
        .iter()
        .zip(std)
        .map(|(column, s)| {
            let sd = match column.unit {
                Unit::DegPerSec | Unit::CmPerSec => std::f64::consts::SQRT_2 * jitter * fps,
                Unit::LegLengthsPerSec => std::f64::consts::SQRT_2 * jitter * fps / leg_cm,
                Unit::LegLengths => jitter / leg_cm,
            };
            (sd / s).powi(2)
        })
        .collect()
}

/// `observations` (rows of `variances.len()` standardised values) with seeded white Gaussian
/// noise of those variances added: the clips as a capture with that jitter would give them.
/// The noise of a velocity column is drawn independently per frame, where a differenced jitter
/// is correlated between neighbouring frames (−0.5); per frame, the variance is the same.
pub fn with_noise(observations: &[f64], variances: &[f64], seed: u64) -> Vec<f64> {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let width = variances.len().max(1);
    observations
        .iter()
        .enumerate()
        .map(|(k, x)| {
            // Box-Muller.
            let (u1, u2): (f64, f64) = (1.0 - rng.random::<f64>(), rng.random::<f64>());
            let normal = (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
            x + variances[k % width].sqrt() * normal
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn column(unit: Unit) -> Column {
        Column {
            name: "x".into(),
            unit,
        }
    }

    #[test]
    fn each_quantity_gets_the_variance_jitter_gives_it() {
        let columns = [
            column(Unit::DegPerSec),
            column(Unit::CmPerSec),
            column(Unit::LegLengths),
            column(Unit::LegLengthsPerSec),
        ];
        let v = column_variances(&columns, &[2.0, 4.0, 0.01, 0.5], 0.2, 30.0, 80.0);
        // Velocity of white noise: x_t − x_{t−1} has variance 2 j², times fps².
        let velocity = 2.0 * (0.2f64 * 30.0).powi(2);
        assert!((v[0] - velocity / 4.0).abs() < 1e-12);
        assert!((v[1] - velocity / 16.0).abs() < 1e-12);
        assert!((v[2] - (0.2f64 / 80.0 / 0.01).powi(2)).abs() < 1e-12);
        assert!((v[3] - velocity / 80.0f64.powi(2) / 0.25).abs() < 1e-12);
        assert_eq!(
            column_variances(&columns, &[1.0; 4], 0.0, 30.0, 80.0),
            vec![0.0; 4]
        );
    }

    #[test]
    fn noise_has_each_columns_variance_and_is_seeded() {
        let rows = vec![1.0; 2 * 50_000];
        let noisy = with_noise(&rows, &[0.25, 4.0], 9);
        assert_eq!(
            noisy,
            with_noise(&rows, &[0.25, 4.0], 9),
            "same seed, same noise"
        );
        assert_ne!(noisy, with_noise(&rows, &[0.25, 4.0], 10));
        for (c, want) in [(0, 0.25), (1, 4.0)] {
            let column: Vec<f64> = noisy.iter().skip(c).step_by(2).copied().collect();
            let mean = column.iter().sum::<f64>() / column.len() as f64;
            let var = column.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / column.len() as f64;
            assert!((mean - 1.0).abs() < 0.03, "column {c}: mean {mean}");
            assert!(
                (var / want - 1.0).abs() < 0.03,
                "column {c}: variance {var}"
            );
        }
    }

    /// The formula against the real thing: the backward-difference velocity of white jitter
    /// has the variance it says.
    #[test]
    fn a_velocity_of_white_jitter_has_that_variance() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let (j, fps) = (0.3, 120.0);
        let noise: Vec<f64> = (0..200_000)
            .map(|_| {
                let (u1, u2): (f64, f64) = (1.0 - rng.random::<f64>(), rng.random::<f64>());
                j * (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
            })
            .collect();
        let v: Vec<f64> = noise.windows(2).map(|w| (w[1] - w[0]) * fps).collect();
        let var = v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64;
        let predicted = column_variances(&[column(Unit::DegPerSec)], &[1.0], j, fps, 1.0)[0];
        assert!((var / predicted - 1.0).abs() < 0.02, "{var} vs {predicted}");
    }
}
