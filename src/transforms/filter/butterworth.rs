//! Butterworth low-pass filters as cascaded biquads, causal (online) and zero-phase (offline).
//!
//! Written here rather than taken from the `biquad` crate because the pipeline needs what that
//! crate does not expose: starting each section in its steady state for the first sample (so
//! a stream that starts at 90° does not ramp up from 0°), and the exact padding and initial
//! conditions of SciPy's `sosfiltfilt`, which the zero-phase path reproduces to 1e-9.
//!
//! Design: an even-order Butterworth is a cascade of `order / 2` second-order sections, the
//! bilinear transform of the analog prototype with the cutoff prewarped
//! (`K = tan(π·fc/fs)`), section k having `Q_k = 1 / (2·cos((2k+1)·π / (2·order)))`:
//! `b = K²/D · [1, 2, 1]`, `a = [1, 2(K²−1)/D, (1 − K/Q + K²)/D]`, `D = 1 + K/Q + K²`.
//! This is the same transfer function as `scipy.signal.butter(order, fc, fs=fs, output="sos")`.
//! Each section runs in transposed direct form II, as `sosfilt` does.

/// One second-order section `(b0, b1, b2, a1, a2)` with `a0 = 1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Section {
    /// Feed-forward coefficients.
    pub b: [f64; 3],
    /// Feedback coefficients `a1, a2`.
    pub a: [f64; 2],
}

impl Section {
    /// The section's state when its input has been `x` forever (unit DC gain: output `x`).
    pub(super) fn steady_state(&self, x: f64) -> [f64; 2] {
        [x * (1.0 - self.b[0]), x * (self.b[2] - self.a[1])]
    }

    /// One sample through the section, updating `state` (transposed direct form II).
    #[inline]
    pub(super) fn tick(&self, x: f64, state: &mut [f64; 2]) -> f64 {
        let y = self.b[0] * x + state[0];
        state[0] = self.b[1] * x - self.a[0] * y + state[1];
        state[1] = self.b[2] * x - self.a[1] * y;
        y
    }

    /// Group delay at DC, in samples: `Σk·b_k/Σb_k − Σk·a_k/Σa_k`.
    fn dc_group_delay(&self) -> f64 {
        let b_sum: f64 = self.b.iter().sum();
        let a_sum = 1.0 + self.a[0] + self.a[1];
        (self.b[1] + 2.0 * self.b[2]) / b_sum - (self.a[0] + 2.0 * self.a[1]) / a_sum
    }
}

/// Why a Butterworth design was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DesignError {
    /// Only even orders from 2 to 8 are built.
    #[error("Butterworth order must be 2, 4, 6 or 8, got {0}")]
    Order(usize),
    /// The cutoff must lie strictly between 0 and the Nyquist frequency.
    #[error("cutoff {cutoff} Hz must be above 0 and below the Nyquist frequency {nyquist} Hz")]
    Cutoff {
        /// The cutoff asked for.
        cutoff: f64,
        /// Half the sample rate.
        nyquist: f64,
    },
}

/// A designed Butterworth low-pass: its sections and settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Butterworth {
    /// The sections, applied in order.
    pub sections: Vec<Section>,
    /// Order of the filter.
    pub order: usize,
    /// Cutoff (−3 dB) in Hz.
    pub cutoff_hz: f64,
    /// Sample rate in Hz.
    pub sample_rate: f64,
}

impl Butterworth {
    /// Designs an order-`order` low-pass with a −3 dB cutoff at `cutoff_hz` for `sample_rate`.
    pub fn new(order: usize, cutoff_hz: f64, sample_rate: f64) -> Result<Butterworth, DesignError> {
        if !matches!(order, 2 | 4 | 6 | 8) {
            return Err(DesignError::Order(order));
        }
        let nyquist = sample_rate / 2.0;
        // Written so NaN fails.
        if !(cutoff_hz > 0.0 && cutoff_hz < nyquist) {
            return Err(DesignError::Cutoff {
                cutoff: cutoff_hz,
                nyquist,
            });
        }
        let k = (std::f64::consts::PI * cutoff_hz / sample_rate).tan();
        let sections = (0..order / 2)
            .map(|i| {
                let angle = (2 * i + 1) as f64 * std::f64::consts::PI / (2 * order) as f64;
                let q = 1.0 / (2.0 * angle.cos());
                let d = 1.0 + k / q + k * k;
                let b0 = k * k / d;
                Section {
                    b: [b0, 2.0 * b0, b0],
                    a: [2.0 * (k * k - 1.0) / d, (1.0 - k / q + k * k) / d],
                }
            })
            .collect();
        Ok(Butterworth {
            sections,
            order,
            cutoff_hz,
            sample_rate,
        })
    }

    /// Group delay at low frequency, in samples (the delay a slow movement sees online).
    pub fn group_delay_frames(&self) -> f64 {
        self.sections.iter().map(Section::dc_group_delay).sum()
    }

    /// The padding `sosfiltfilt` uses by default: `3 · (2·sections + 1)` samples.
    pub fn default_padding(&self) -> usize {
        3 * (2 * self.sections.len() + 1)
    }

    /// The state of every section for a signal that has been `x` forever.
    pub fn steady_state(&self, x: f64, state: &mut [[f64; 2]]) {
        for (section, s) in self.sections.iter().zip(state.iter_mut()) {
            *s = section.steady_state(x);
        }
    }

    /// One sample through the cascade.
    #[inline]
    pub fn tick(&self, x: f64, state: &mut [[f64; 2]]) -> f64 {
        self.sections
            .iter()
            .zip(state.iter_mut())
            .fold(x, |v, (section, s)| section.tick(v, s))
    }

    /// Filters a whole signal causally, starting in the steady state of its first sample
    /// (SciPy: `sosfilt(sos, x, zi=sosfilt_zi(sos) * x[0])`).
    pub fn filter(&self, x: &[f64]) -> Vec<f64> {
        let mut state = vec![[0.0; 2]; self.sections.len()];
        if let Some(&first) = x.first() {
            self.steady_state(first, &mut state);
        }
        x.iter().map(|&v| self.tick(v, &mut state)).collect()
    }

    /// Zero-phase filtering (forward, then backward), as SciPy's `sosfiltfilt` with its
    /// defaults: odd extension by [`Self::default_padding`] samples at both ends (fewer when the
    /// signal is shorter: `len − 1`, where SciPy refuses), each pass started in the steady
    /// state of its first sample. Signals of fewer than 2 samples are returned unchanged.
    pub fn filtfilt(&self, x: &[f64]) -> Vec<f64> {
        let n = x.len();
        if n < 2 {
            return x.to_vec();
        }
        let pad = self.default_padding().min(n - 1);
        let mut ext = Vec::with_capacity(n + 2 * pad);
        ext.extend((1..=pad).rev().map(|i| 2.0 * x[0] - x[i]));
        ext.extend_from_slice(x);
        ext.extend((1..=pad).map(|i| 2.0 * x[n - 1] - x[n - 1 - i]));
        let forward = self.filter(&ext);
        let mut backward: Vec<f64> = forward.into_iter().rev().collect();
        backward = self.filter(&backward);
        backward.reverse();
        backward[pad..pad + n].to_vec()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_dc_gain_minus_3db_at_cutoff_and_steady_start() {
        for order in [2, 4, 6, 8] {
            let f = Butterworth::new(order, 6.0, 120.0).unwrap();
            // A constant passes unchanged from the first sample (steady-state start).
            assert!(
                f.filter(&[37.0; 50])
                    .iter()
                    .all(|y| (y - 37.0).abs() < 1e-9)
            );
            // |H(e^{jω})| at the cutoff is 1/√2.
            let w = 2.0 * std::f64::consts::PI * 6.0 / 120.0;
            let z = num_complex_unit(w);
            let mut h = (1.0, 0.0);
            for s in &f.sections {
                let num = poly(&s.b, z);
                let den = poly(&[1.0, s.a[0], s.a[1]], z);
                h = mul(h, div(num, den));
            }
            let gain = (h.0 * h.0 + h.1 * h.1).sqrt();
            assert!(
                (gain - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12,
                "{order}: {gain}"
            );
            assert!(f.group_delay_frames() > 0.0);
        }
        assert!(Butterworth::new(3, 6.0, 120.0).is_err());
        assert!(Butterworth::new(2, 60.0, 120.0).is_err());
        assert!(Butterworth::new(2, f64::NAN, 120.0).is_err());
    }

    fn num_complex_unit(w: f64) -> (f64, f64) {
        // z^{-1} = e^{-jω}
        (w.cos(), -w.sin())
    }
    fn mul(a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
        (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0)
    }
    fn div(a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
        let d = b.0 * b.0 + b.1 * b.1;
        ((a.0 * b.0 + a.1 * b.1) / d, (a.1 * b.0 - a.0 * b.1) / d)
    }
    fn poly(c: &[f64], zinv: (f64, f64)) -> (f64, f64) {
        let mut acc = (0.0, 0.0);
        let mut p = (1.0, 0.0);
        for &k in c {
            acc = (acc.0 + k * p.0, acc.1 + k * p.1);
            p = mul(p, zinv);
        }
        acc
    }

    #[test]
    fn filtfilt_has_no_lag_on_a_ramp_and_handles_short_signals() {
        let f = Butterworth::new(4, 5.0, 100.0).unwrap();
        let ramp: Vec<f64> = (0..200).map(|i| i as f64 * 0.5).collect();
        // Causal: once settled, a ramp (slope 0.5 per sample) lags by the group delay.
        let causal = f.filter(&ramp);
        let lag = (ramp[150] - causal[150]) / 0.5;
        assert!(
            (lag - f.group_delay_frames()).abs() < 0.01 * lag,
            "{lag} vs {}",
            f.group_delay_frames()
        );
        // Zero phase: away from the ends the lag is gone (SciPy leaves the same 1.7e-3 of edge
        // ringing here; the exact comparison is tests/filter_reference.rs).
        let y = f.filtfilt(&ramp);
        let worst = y[40..160]
            .iter()
            .zip(&ramp[40..160])
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(worst < 0.01 && worst < lag * 0.5 / 100.0, "{worst}");
        assert_eq!(f.filtfilt(&[3.0]), vec![3.0]);
        assert_eq!(f.filtfilt(&[1.0, 1.0, 1.0]).len(), 3);
    }
}
