//! Band-limited resampling of whole clips: a Kaiser-windowed sinc kernel evaluated at each
//! output frame's exact time, with the clip's ends extended by odd reflection.
//!
//! [`crate::transforms::resample::resample`] uses it going down in rate, as the anti-alias
//! filter and the decimation in one: the cutoff is at the target's Nyquist frequency, flat to
//! 90% of it (13.5 Hz for 30 fps), half gain at it and −80 dB from 110% of it, so what a
//! 30 fps model sees of a 120 fps capture is that capture's band below 15 Hz, nearly
//! untouched. Going up it is the textbook interpolator (cutoff at the source's Nyquist
//! frequency): it makes a faithful 120 fps version of a 30 fps clip, which linear
//! interpolation does not (it damps 10 Hz to 68%); the engine's own upsampler stays linear
//! (slerp for rotations), which reproduces real 120 fps captures from their 30 fps versions as
//! well at the ends of short clips (`docs/RESULTS.md`, "30 and 120 fps").
//!
//! Written here rather than taken from an audio resampler (rubato and its kind), which
//! processes chunked streams with a start-up delay and zero-padded edges: motion needs output
//! frames that fall on source frames aligned with them exactly (so 30 → 120 → 30 fps lands on
//! the same frames), clip ends that do not ring (a root 300 cm from the origin padded with
//! zeros would), and rotation channels unwrapped in time first so a turn through ±180° is not
//! filtered as a 360° jump. The whole clip is at hand, so the kernel is applied directly: an
//! output frame costs `2 · half_width + 1` source frames (257 for 120 → 30 fps).
//! `tests/reference/resample_reference.py` checks it against SciPy's `resample_poly`.

use crate::frame::{Motion, nominal_fps};
use crate::skeleton::Skeleton;
use crate::skeleton::euler::nearest_turn;
use crate::transforms::filter::FilterError;

/// A rate that cannot be resampled to (by this resampler or [`crate::transforms::resample`]'s).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ResampleError {
    /// The target rate is not a positive finite number.
    #[error("target rate must be a positive number of frames per second, got {0}")]
    Rate(f64),
    /// A band-limited resampler's cutoff is not in (0, 2] × the lower Nyquist frequency.
    #[error("resampling cutoff must be in (0, 2] times the lower Nyquist frequency, got {0}")]
    Cutoff(f64),
    /// Interpolation overflowed (inputs near the limits of `f64`).
    #[error("resampling overflowed: the input has values too large to interpolate")]
    Overflow,
    /// The anti-alias filter could not be designed (should not happen for valid rates).
    #[error(transparent)]
    Filter(#[from] FilterError),
}

/// Kaiser window shape parameter: stop band near −80 dB.
pub const BETA: f64 = 8.0;

/// Half the kernel's length, in periods of the lower of the two rates.
pub const HALF_WIDTH_PERIODS: f64 = 32.0;

/// `motion` at `target_fps` through a windowed sinc whose cutoff is `cutoff` × the lower
/// of the two Nyquist frequencies (1.0 is the textbook band-limited resampler). Same span as
/// [`crate::transforms::resample::resample`]: the last output frame is at or before the last
/// source frame. Rotation channels come out unwrapped (continuous), as the filters leave them.
pub fn resample(
    skeleton: &Skeleton,
    motion: &Motion,
    target_fps: f64,
    cutoff: f64,
) -> Result<Motion, ResampleError> {
    if !(target_fps > 0.0 && target_fps.is_finite()) {
        return Err(ResampleError::Rate(target_fps));
    }
    if !(cutoff > 0.0 && cutoff <= 2.0) {
        return Err(ResampleError::Cutoff(cutoff));
    }
    let source_fps = nominal_fps(motion.fps());
    let channels = motion.channels();
    if motion.len() < 2 || (source_fps - target_fps).abs() <= 1e-9 * target_fps {
        return Ok(
            Motion::new(1.0 / target_fps, channels, motion.values().to_vec())
                .expect("same values, valid frame time"),
        );
    }
    let ratio = source_fps / target_fps;
    // Cycles per source frame.
    let fc = 0.5 * cutoff * ratio.recip().min(1.0);
    let half_width = HALF_WIDTH_PERIODS * ratio.max(1.0);
    let pad = half_width.ceil() as usize + 1;
    let source = odd_extended(&unwrapped(skeleton, motion), channels, pad);
    let last = (motion.len() - 1) as f64;
    let count = (last / ratio + 1e-9).floor() as usize + 1;
    let norm = bessel_i0(BETA);
    let mut values = vec![0.0; count * channels];
    let mut weights = Vec::new();
    for (j, out) in values.chunks_exact_mut(channels).enumerate() {
        // In the padded clip's frames.
        let t = j as f64 * ratio + pad as f64;
        let first = (t - half_width).ceil() as usize;
        let end = (t + half_width).floor() as usize;
        weights.clear();
        weights.extend((first..=end).map(|n| {
            let x = t - n as f64;
            let r = x / half_width;
            bessel_i0(BETA * (1.0 - r * r).max(0.0).sqrt()) / norm * sinc(2.0 * fc * x)
        }));
        // Each output's weights sum to one, so a constant passes exactly.
        let total: f64 = weights.iter().sum();
        for (n, w) in (first..=end).zip(&weights) {
            let frame = &source[n * channels..(n + 1) * channels];
            for (o, v) in out.iter_mut().zip(frame) {
                *o += w / total * v;
            }
        }
    }
    Motion::new(1.0 / target_fps, channels, values).map_err(|_| ResampleError::Overflow)
}

/// The clip's values with every rotation channel moved by whole turns next to its previous
/// frame, so the channels are continuous in time.
fn unwrapped(skeleton: &Skeleton, motion: &Motion) -> Vec<f64> {
    let channels = motion.channels();
    let mut values = motion.values().to_vec();
    let rotations: Vec<usize> = skeleton
        .joints()
        .iter()
        .flat_map(|j| j.rotation_channels().into_iter().map(|(_, c)| c))
        .collect();
    for i in 1..motion.len() {
        for &c in &rotations {
            values[i * channels + c] =
                nearest_turn(values[i * channels + c], values[(i - 1) * channels + c]);
        }
    }
    values
}

/// `values` (frames of `channels`, at least two) with `pad` frames added at each end by odd
/// reflection about the end frame, `x[-k] = 2 x[0] - x[k]`, which continues the end's
/// position and slope so the kernel sees no step there (SciPy's `filtfilt` pads the same way).
/// A clip shorter than the pad is reflected again, as often as needed.
fn odd_extended(values: &[f64], channels: usize, pad: usize) -> Vec<f64> {
    let last = (values.len() / channels) as isize - 1;
    // Frame i of the signal reflected about both ends: about 0, x(i) = 2 x(0) - x(-i); about
    // the last frame L, x(i) = 2 x(L) - x(2L - i).
    fn at(values: &[f64], channels: usize, last: isize, i: isize, c: usize) -> f64 {
        if i < 0 {
            2.0 * values[c] - at(values, channels, last, -i, c)
        } else if i > last {
            let end = values[last as usize * channels + c];
            2.0 * end - at(values, channels, last, 2 * last - i, c)
        } else {
            values[i as usize * channels + c]
        }
    }
    let mut out = Vec::with_capacity(values.len() + 2 * pad * channels);
    for i in -(pad as isize)..=last + pad as isize {
        for c in 0..channels {
            out.push(at(values, channels, last, i, c));
        }
    }
    out
}

fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-12 {
        1.0
    } else {
        let px = std::f64::consts::PI * x;
        px.sin() / px
    }
}

/// The modified Bessel function of the first kind, order 0, by its power series.
fn bessel_i0(x: f64) -> f64 {
    let (mut sum, mut term) = (1.0, 1.0);
    let q = x * x / 4.0;
    for k in 1..64 {
        term *= q / (k * k) as f64;
        sum += term;
        if term < 1e-17 * sum {
            break;
        }
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::codec::bvh;

    /// A one-joint clip at `fps` whose x position is `f(t)` and whose z rotation is `g(t)`.
    fn clip(fps: f64, frames: usize, f: impl Fn(f64) -> f64, g: impl Fn(f64) -> f64) -> bvh::Bvh {
        let mut text = format!(
            "HIERARCHY\nROOT r\n{{\nOFFSET 0 0 0\nCHANNELS 2 Xposition Zrotation\n}}\n\
             MOTION\nFrames: {frames}\nFrame Time: {}\n",
            1.0 / fps
        );
        for i in 0..frames {
            let t = i as f64 / fps;
            text += &format!("{} {}\n", f(t), g(t));
        }
        bvh::parse(&text).unwrap()
    }

    #[test]
    fn going_down_keeps_the_band_below_the_target_nyquist_and_removes_what_would_alias() {
        let tau = std::f64::consts::TAU;
        // 120 fps, 10 s: 5 Hz and 12 Hz pass, 40 Hz (would alias to 10 Hz at 30 fps) goes.
        for (hz, gain, tolerance) in [(5.0, 1.0, 1e-4), (12.0, 1.0, 1e-3), (40.0, 0.0, 1e-3)] {
            let c = clip(120.0, 1200, |t| (tau * hz * t).sin(), |_| 0.0);
            let down = resample(&c.skeleton, &c.motion, 30.0, 1.0).unwrap();
            assert_eq!(down.len(), 300);
            assert!((down.frame_time() - 1.0 / 30.0).abs() < 1e-15);
            // Away from the ends, where the reflection is not the sine's own continuation.
            let worst = (40..260)
                .map(|j| (down.frame(j)[0] - gain * (tau * hz * j as f64 / 30.0).sin()).abs())
                .fold(0.0, f64::max);
            assert!(worst < tolerance, "{hz} Hz: off by {worst}");
        }
    }

    #[test]
    fn going_up_copies_source_frames_and_interpolates_a_band_limited_signal() {
        let tau = std::f64::consts::TAU;
        let signal = |t: f64| 3.0 * (tau * 4.0 * t).sin() + 2.0 * (tau * 11.0 * t + 0.3).cos();
        let c = clip(30.0, 300, signal, |_| 0.0);
        let up = resample(&c.skeleton, &c.motion, 120.0, 1.0).unwrap();
        assert_eq!(up.len(), 4 * 299 + 1);
        for (i, frame) in c.motion.frames().enumerate() {
            assert!((up.frame(4 * i)[0] - frame[0]).abs() < 1e-12, "frame {i}");
        }
        // Away from the ends (where the reflection is not the signal's own continuation), the
        // frames in between are the signal itself.
        let worst = (60..up.len() - 60)
            .map(|j| (up.frame(j)[0] - signal(j as f64 / 120.0)).abs())
            .fold(0.0, f64::max);
        assert!(worst < 0.01, "{worst}");
    }

    #[test]
    fn ramps_and_turns_through_180_degrees_stay_what_they_are() {
        // A position ramp and a rotation turning 3° a frame through ±180°, given wrapped.
        let c = clip(
            120.0,
            100,
            |t| 5.0 + 40.0 * t,
            |t| nalgebra::wrap(150.0 + 360.0 * t, -180.0, 180.0),
        );
        let down = resample(&c.skeleton, &c.motion, 30.0, 1.0).unwrap();
        for (j, f) in down.frames().enumerate() {
            let t = j as f64 / 30.0;
            assert!(
                (f[0] - (5.0 + 40.0 * t)).abs() < 1e-9,
                "frame {j}: {}",
                f[0]
            );
            assert!(
                (f[1] - (150.0 + 360.0 * t)).abs() < 1e-9,
                "frame {j}: {}",
                f[1]
            );
        }
    }

    #[test]
    fn odd_reflection_continues_a_line_past_both_ends_of_a_short_clip() {
        // Three frames of one channel on the line 1 + 2 i, padded by 7 (reflected twice).
        let out = odd_extended(&[1.0, 3.0, 5.0], 1, 7);
        let expected: Vec<f64> = (-7..=9).map(|i| 1.0 + 2.0 * i as f64).collect();
        assert_eq!(out, expected);
    }

    #[test]
    fn bad_rates_and_cutoffs_are_refused() {
        let c = clip(120.0, 10, |t| t, |_| 0.0);
        assert!(matches!(
            resample(&c.skeleton, &c.motion, 0.0, 1.0),
            Err(ResampleError::Rate(_))
        ));
        for cutoff in [0.0, -1.0, f64::NAN, 3.0] {
            assert!(matches!(
                resample(&c.skeleton, &c.motion, 30.0, cutoff),
                Err(ResampleError::Cutoff(_))
            ));
        }
    }

    #[test]
    fn bessel_i0_matches_known_values() {
        // Abramowitz & Stegun, Table 9.8: I0(1) = 1.266065878, I0(8) = 427.5641157.
        assert!((bessel_i0(1.0) - 1.266_065_878).abs() < 1e-9);
        assert!((bessel_i0(8.0) / 427.564_115_7 - 1.0).abs() < 1e-9);
    }
}
