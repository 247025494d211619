//! Arithmetic on log-probabilities, with impossible events handled explicitly.
//!
//! `-inf` stands for probability 0 in transition and start tables (a left-right model forbids
//! backward moves); [`log_sum_exp`] of all-`-inf` terms is `-inf`, never `NaN`
//! (`-inf - -inf` is never computed). Emission scores are floored at [`LOG_FLOOR`] so a frame
//! no model has seen cannot zero a whole sequence.

/// The lowest emission log-probability used: `ln(f64::MIN_POSITIVE)`, about −708.4.
pub const LOG_FLOOR: f64 = -708.396_418_532_264_1;

/// The softmax share of `scores[winner]` among `scores` (log-domain scores).
pub fn softmax_share(scores: &[f64], winner: usize) -> f64 {
    (scores[winner] - log_sum_exp(scores)).exp()
}

/// Below this, `exp` is exactly 0 (it rounds to 0 below `ln(2⁻¹⁰⁷⁵)`, about −745.13).
const EXP_IS_ZERO: f64 = -746.0;

/// `ln Σ exp(x_i)`, stable; `-inf` when every term is `-inf` (or there are none).
///
/// Terms more than 746 below the largest are not passed to `exp`: it would give exactly 0,
/// and adding 0 changes no sum, so the result is the plain sum's to the bit (in an HMM's
/// forward pass most terms are that far below, and `exp` is most of the pass's cost).
#[inline]
pub fn log_sum_exp(values: &[f64]) -> f64 {
    let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if max == f64::NEG_INFINITY {
        return f64::NEG_INFINITY;
    }
    let mut sum = -0.0;
    for v in values {
        let d = v - max;
        // A NaN still goes to `exp`, so it still makes the result NaN.
        if d >= EXP_IS_ZERO || d.is_nan() {
            sum += d.exp();
        }
    }
    max + sum.ln()
}

/// `ln(exp(a) + exp(b))`, stable, `-inf` only when both are.
#[inline]
pub fn log_add(a: f64, b: f64) -> f64 {
    let (hi, lo) = if a > b { (a, b) } else { (b, a) };
    if hi == f64::NEG_INFINITY {
        return f64::NEG_INFINITY;
    }
    hi + (lo - hi).exp().ln_1p()
}

/// Natural log of a probability, with 0 → `-inf`.
#[inline]
pub fn ln(p: f64) -> f64 {
    if p > 0.0 { p.ln() } else { f64::NEG_INFINITY }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn impossible_terms_never_make_nan() {
        let inf = f64::NEG_INFINITY;
        assert_eq!(log_sum_exp(&[inf, inf]), inf);
        assert_eq!(log_sum_exp(&[]), inf);
        assert!((log_sum_exp(&[0.0, 0.0]) - 2f64.ln()).abs() < 1e-15);
        assert!((log_sum_exp(&[-1000.0, -1000.0]) - (-1000.0 + 2f64.ln())).abs() < 1e-12);
        assert_eq!(log_add(inf, inf), inf);
        assert_eq!(log_add(inf, -3.0), -3.0);
        assert!((log_add(-1.0, -2.0) - ((-1f64).exp() + (-2f64).exp()).ln()).abs() < 1e-15);
        assert_eq!(ln(0.0), inf);
        assert!(LOG_FLOOR.exp() > 0.0);
        assert_eq!((EXP_IS_ZERO - 1e-9).exp(), 0.0);
    }

    /// The plain sum of every term's `exp`, as `log_sum_exp` was written before it skipped
    /// the terms whose `exp` is 0.
    fn plain(values: &[f64]) -> f64 {
        let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if max == f64::NEG_INFINITY {
            return f64::NEG_INFINITY;
        }
        max + values.iter().map(|v| (v - max).exp()).sum::<f64>().ln()
    }

    proptest::proptest! {
        #[test]
        fn skipping_zero_terms_gives_the_plain_sum_to_the_bit(
            values in proptest::collection::vec(
                proptest::prop_oneof![
                    -800.0..0.0f64,
                    -1e4..1e4f64,
                    -750.0..-740.0f64,
                    proptest::strategy::Just(f64::NEG_INFINITY),
                    proptest::strategy::Just(f64::INFINITY),
                    proptest::strategy::Just(f64::NAN),
                    proptest::num::f64::ANY,
                ],
                0..12,
            ),
        ) {
            let (ours, theirs) = (log_sum_exp(&values), plain(&values));
            proptest::prop_assert!(
                ours.to_bits() == theirs.to_bits() || (ours.is_nan() && theirs.is_nan()),
                "{values:?}: {ours} against {theirs}"
            );
        }
    }
}
