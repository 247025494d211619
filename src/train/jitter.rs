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
