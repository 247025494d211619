//! The One Euro filter (Casiez, Roussel, Vogel, CHI 2012): an adaptive first-order low-pass
//! whose cutoff rises with speed, so slow movement is smoothed and fast movement keeps up.
//!
//! Per sample at rate `f` (`Te = 1/f`), with `α(fc) = 1 / (1 + τ/Te)`, `τ = 1/(2π·fc)`:
//! - `dx = (x − x̂_prev) · f` (0 on the first sample), `dx̂ = α(d_cutoff)·dx + (1−α)·dx̂_prev`;
//! - `fc = min_cutoff + beta·|dx̂|`;
//! - `x̂ = α(fc)·x + (1−α(fc))·x̂_prev` (`x̂ = x` on the first sample).
//!
//! This is the reference implementation's arithmetic (PyPI `OneEuroFilter` 0.2), checked
//! against it in `tests/filter_reference.rs`.

/// Settings of a One Euro filter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OneEuroParams {
    /// Cutoff at rest, in Hz (> 0). Lower removes more jitter and adds more lag.
    pub min_cutoff: f64,
    /// How fast the cutoff rises with speed (≥ 0), per unit of the signal per second.
    pub beta: f64,
    /// Cutoff for the speed estimate, in Hz (> 0); 1 Hz in the reference.
    pub d_cutoff: f64,
}

/// The smoothing factor of a first-order low-pass with cutoff `cutoff` at `rate`.
pub fn alpha(cutoff: f64, rate: f64) -> f64 {
    let te = 1.0 / rate;
    let tau = 1.0 / (2.0 * std::f64::consts::PI * cutoff);
    1.0 / (1.0 + tau / te)
}

/// One channel's filter state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OneEuro {
    params: OneEuroParams,
    rate: f64,
    alpha_d: f64,
    /// `(x̂_prev, dx̂_prev)` once a sample has been seen.
    last: Option<(f64, f64)>,
}

impl OneEuro {
    /// A filter for a stream at `rate` Hz. Parameters are checked by the caller's config.
    pub fn new(params: OneEuroParams, rate: f64) -> OneEuro {
        OneEuro {
            params,
            rate,
            alpha_d: alpha(params.d_cutoff, rate),
            last: None,
        }
    }

    /// Forgets the past: the next sample passes unchanged.
    pub fn reset(&mut self) {
        self.last = None;
    }

    /// Filters one sample.
    #[inline]
    pub fn tick(&mut self, x: f64) -> f64 {
        let Some((prev, dprev)) = self.last else {
            self.last = Some((x, 0.0));
            return x;
        };
        let dx = (x - prev) * self.rate;
        let edx = self.alpha_d * dx + (1.0 - self.alpha_d) * dprev;
        let cutoff = self.params.min_cutoff + self.params.beta * edx.abs();
        let a = alpha(cutoff, self.rate);
        let y = a * x + (1.0 - a) * prev;
        self.last = Some((y, edx));
        y
    }

    /// Group delay at rest (speed 0, cutoff = `min_cutoff`), in samples: `(1 − α)/α`.
    /// Moving faster raises the cutoff and lowers the delay.
    pub fn rest_delay_frames(params: &OneEuroParams, rate: f64) -> f64 {
        let a = alpha(params.min_cutoff, rate);
        (1.0 - a) / a
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn passes_constants_and_follows_fast_motion_more_closely_with_beta() {
        let slow = OneEuroParams {
            min_cutoff: 1.0,
            beta: 0.0,
            d_cutoff: 1.0,
        };
        let fast = OneEuroParams { beta: 0.5, ..slow };
        let mut a = OneEuro::new(slow, 120.0);
        let mut b = OneEuro::new(fast, 120.0);
        assert_eq!(a.tick(5.0), 5.0);
        assert_eq!(a.tick(5.0), 5.0);
        a.reset();
        let (mut lag_a, mut lag_b) = (0.0, 0.0);
        for i in 0..120 {
            let x = i as f64 * 2.0;
            lag_a = x - a.tick(x);
            lag_b = x - b.tick(x);
        }
        assert!(lag_b < lag_a / 5.0, "{lag_a} {lag_b}");
        assert!(OneEuro::rest_delay_frames(&slow, 120.0) > 10.0);
    }
}
