//! Low-pass filtering of every channel of a frame: online (causal) and offline (zero phase).
//!
//! [`FilterConfig`] names a filter (`none`, `butter2:HZ`, `butter4:HZ`, `oneeuro:MIN,BETA`);
//! [`FilterConfig::build`] makes a [`ChannelFilter`] for a skeleton at a frame rate, whose
//! [`ChannelFilter::process`] filters one frame with no allocation. Rotation channels are
//! unwrapped first (a step of more than 180° between frames is taken as the short way round),
//! so a joint turning through ±180° is filtered as the smooth motion it is; the output keeps
//! the unwrapped angles (which BVH readers accept), so it is continuous.
//!
//! [`zero_phase`] filters a whole clip forward and backward (METHOD.md §1: the offline
//! equivalent of the thesis's phase-free smoothing).

pub mod butterworth;
pub mod one_euro;

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::frame::{Motion, nominal_fps};
use crate::skeleton::euler::nearest_turn;
use crate::skeleton::{ChannelKind, Skeleton};
use butterworth::{Butterworth, DesignError};
use one_euro::{OneEuro, OneEuroParams};

/// Which low-pass filter to run on every channel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum FilterConfig {
    /// No filtering.
    #[default]
    None,
    /// Butterworth low-pass (order 2, 4, 6 or 8) with a −3 dB cutoff in Hz.
    Butterworth {
        /// Filter order.
        order: usize,
        /// Cutoff in Hz, below half the stream's rate.
        cutoff_hz: f64,
    },
    /// The One Euro adaptive filter.
    OneEuro {
        /// Cutoff at rest, Hz.
        min_cutoff: f64,
        /// Speed coefficient.
        beta: f64,
        /// Cutoff of the speed estimate, Hz (default 1).
        #[serde(default = "default_d_cutoff")]
        d_cutoff: f64,
    },
}

fn default_d_cutoff() -> f64 {
    1.0
}

/// A filter setting that cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FilterError {
    /// The text is not `none`, `butterN:HZ` or `oneeuro:MIN,BETA[,DCUTOFF]`.
    #[error("filter {0:?} is not none, butter2:HZ, butter4:HZ or oneeuro:MIN,BETA")]
    Syntax(String),
    /// The Butterworth design was refused.
    #[error(transparent)]
    Design(#[from] DesignError),
    /// The filtered values overflowed (inputs near the limits of `f64`).
    #[error("filtering overflowed: the input has values too large to filter")]
    Overflow,
    /// A One Euro parameter is out of range.
    #[error("One Euro needs min_cutoff > 0, beta ≥ 0 and d_cutoff > 0 (finite)")]
    OneEuro,
}

impl FromStr for FilterConfig {
    type Err = FilterError;

    fn from_str(text: &str) -> Result<FilterConfig, FilterError> {
        let syntax = || FilterError::Syntax(text.to_string());
        let number = |s: &str| s.trim().parse::<f64>().map_err(|_| syntax());
        if text.eq_ignore_ascii_case("none") {
            return Ok(FilterConfig::None);
        }
        let (kind, args) = text.split_once(':').ok_or_else(syntax)?;
        if let Some(order) = kind.strip_prefix("butter") {
            let order = order.parse().map_err(|_| syntax())?;
            return Ok(FilterConfig::Butterworth {
                order,
                cutoff_hz: number(args)?,
            });
        }
        if kind == "oneeuro" {
            let parts: Vec<&str> = args.split(',').collect();
            let (min_cutoff, beta, d_cutoff) = match parts.as_slice() {
                [m, b] => (number(m)?, number(b)?, 1.0),
                [m, b, d] => (number(m)?, number(b)?, number(d)?),
                _ => return Err(syntax()),
            };
            return Ok(FilterConfig::OneEuro {
                min_cutoff,
                beta,
                d_cutoff,
            });
        }
        Err(syntax())
    }
}

impl fmt::Display for FilterConfig {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FilterConfig::None => write!(f, "none"),
            FilterConfig::Butterworth { order, cutoff_hz } => {
                write!(f, "butter{order}:{cutoff_hz}")
            }
            FilterConfig::OneEuro {
                min_cutoff,
                beta,
                d_cutoff,
            } => {
                write!(f, "oneeuro:{min_cutoff},{beta},{d_cutoff}")
            }
        }
    }
}

/// The filter's algorithm, designed for one rate.
#[derive(Debug, Clone)]
enum Kind {
    None,
    Butterworth(Butterworth),
    OneEuro(OneEuroParams),
}

impl FilterConfig {
    fn design(&self, rate: f64) -> Result<Kind, FilterError> {
        Ok(match *self {
            FilterConfig::None => Kind::None,
            FilterConfig::Butterworth { order, cutoff_hz } => {
                Kind::Butterworth(Butterworth::new(order, cutoff_hz, rate)?)
            }
            FilterConfig::OneEuro {
                min_cutoff,
                beta,
                d_cutoff,
            } => {
                let ok = min_cutoff > 0.0
                    && min_cutoff.is_finite()
                    && beta >= 0.0
                    && beta.is_finite()
                    && d_cutoff > 0.0
                    && d_cutoff.is_finite();
                if !ok {
                    return Err(FilterError::OneEuro);
                }
                Kind::OneEuro(OneEuroParams {
                    min_cutoff,
                    beta,
                    d_cutoff,
                })
            }
        })
    }

    /// Checks the setting for a stream at `rate` Hz (e.g. a cutoff below Nyquist).
    pub fn validate(&self, rate: f64) -> Result<(), FilterError> {
        self.design(rate).map(|_| ())
    }

    /// The online (causal) group delay at low speed, in frames at `rate`: the Butterworth
    /// delay at DC, or the One Euro delay at rest. 0 for `none`.
    pub fn group_delay_frames(&self, rate: f64) -> Result<f64, FilterError> {
        Ok(match self.design(rate)? {
            Kind::None => 0.0,
            Kind::Butterworth(b) => b.group_delay_frames(),
            Kind::OneEuro(p) => OneEuro::rest_delay_frames(&p, rate),
        })
    }

    /// Builds the per-frame filter for `skeleton`'s channels at `rate` Hz.
    pub fn build(&self, skeleton: &Skeleton, rate: f64) -> Result<ChannelFilter, FilterError> {
        let kind = self.design(rate)?;
        let channels = skeleton.channel_count();
        let is_rotation = rotation_mask(skeleton);
        let sections = match &kind {
            Kind::Butterworth(b) => b.sections.len(),
            _ => 0,
        };
        let one_euro = match &kind {
            Kind::OneEuro(p) => vec![OneEuro::new(*p, rate); channels],
            _ => Vec::new(),
        };
        Ok(ChannelFilter {
            kind,
            is_rotation,
            unwrapped: vec![0.0; channels],
            state: vec![0.0; 2 * channels * sections],
            one_euro,
            started: false,
        })
    }
}

/// The per-frame filter over every channel. Built once; [`Self::process`] allocates nothing.
#[derive(Debug, Clone)]
pub struct ChannelFilter {
    kind: Kind,
    is_rotation: Vec<bool>,
    /// Last unwrapped value of each channel.
    unwrapped: Vec<f64>,
    /// Butterworth section states by section: every channel's first state value, then every
    /// channel's second, for the first section, then the next section's.
    state: Vec<f64>,
    one_euro: Vec<OneEuro>,
    started: bool,
}

impl ChannelFilter {
    /// Number of channels per frame.
    pub fn channels(&self) -> usize {
        self.is_rotation.len()
    }

    /// Forgets the past (after a gap in the stream): the next frame starts the filter afresh.
    pub fn reset(&mut self) {
        self.started = false;
        self.one_euro.iter_mut().for_each(OneEuro::reset);
    }

    /// Filters one frame into `out` (both of [`Self::channels`] values).
    pub fn process(&mut self, frame: &[f64], out: &mut [f64]) {
        let n = self.channels();
        let first = !self.started;
        let (frame, out) = (&frame[..n], &mut out[..n]);
        // Rotations unwrapped next to the last frame's, so no step exceeds 180°.
        for ((u, &raw), &rotation) in self.unwrapped.iter_mut().zip(frame).zip(&self.is_rotation) {
            *u = if rotation && !first {
                nearest_turn(raw, *u)
            } else {
                raw
            };
        }
        let x = &self.unwrapped;
        match &self.kind {
            Kind::None => out.copy_from_slice(x),
            Kind::Butterworth(b) => {
                // Section by section over every channel (each channel's arithmetic is that of
                // `Butterworth::tick`, in the same order): the channels are independent, so
                // the loop runs them side by side instead of one dependent chain at a time.
                out.copy_from_slice(x);
                for (section, state) in b.sections.iter().zip(self.state.chunks_exact_mut(2 * n)) {
                    let (s0, s1) = state.split_at_mut(n);
                    if first {
                        for ((v, s0), s1) in x.iter().zip(s0.iter_mut()).zip(s1.iter_mut()) {
                            // Every section of a unit-DC-gain cascade sees the input's value.
                            [*s0, *s1] = section.steady_state(*v);
                        }
                    }
                    for ((v, s0), s1) in out.iter_mut().zip(s0.iter_mut()).zip(s1.iter_mut()) {
                        let mut pair = [*s0, *s1];
                        *v = section.tick(*v, &mut pair);
                        [*s0, *s1] = pair;
                    }
                }
            }
            Kind::OneEuro(_) => {
                for ((y, f), &x) in out.iter_mut().zip(&mut self.one_euro).zip(x) {
                    *y = f.tick(x);
                }
            }
        }
        self.started = true;
    }
}

/// For each channel of a frame, whether it is a rotation (filtered unwrapped).
fn rotation_mask(skeleton: &Skeleton) -> Vec<bool> {
    skeleton
        .channel_kinds()
        .map(|c| matches!(c, ChannelKind::Rotation(_)))
        .collect()
}

/// Unwraps a sequence of angles (degrees) so no step exceeds 180°.
pub fn unwrap_degrees(angles: &mut [f64]) {
    for i in 1..angles.len() {
        angles[i] = nearest_turn(angles[i], angles[i - 1]);
    }
}

/// Filters a whole clip with zero phase: each channel (rotations unwrapped) forward and
/// backward, designed at the clip's nominal rate ([`nominal_fps`]). Butterworth reproduces SciPy's `sosfiltfilt`; One Euro runs its causal filter
/// forward, then backward over the result.
pub fn zero_phase(
    config: &FilterConfig,
    skeleton: &Skeleton,
    motion: &Motion,
) -> Result<Motion, FilterError> {
    // Designed at the nominal rate (30, not 1/0.0333333), as a stream's filter is.
    let rate = nominal_fps(motion.fps());
    let kind = config.design(rate)?;
    let channels = motion.channels();
    let frames = motion.len();
    let is_rotation = rotation_mask(skeleton);
    let mut values = motion.values().to_vec();
    let mut column = vec![0.0; frames];
    for c in 0..channels {
        for (t, v) in column.iter_mut().enumerate() {
            *v = values[t * channels + c];
        }
        if is_rotation[c] {
            unwrap_degrees(&mut column);
        }
        let filtered = match &kind {
            Kind::None => column.clone(),
            Kind::Butterworth(b) => b.filtfilt(&column),
            Kind::OneEuro(p) => {
                let mut f = OneEuro::new(*p, rate);
                let mut y: Vec<f64> = column.iter().map(|&x| f.tick(x)).collect();
                f.reset();
                y.reverse();
                let mut back: Vec<f64> = y.iter().map(|&x| f.tick(x)).collect();
                back.reverse();
                back
            }
        };
        for (t, v) in filtered.into_iter().enumerate() {
            values[t * channels + c] = v;
        }
    }
    // A stable filter keeps ordinary values finite; values near f64::MAX can still overflow.
    Motion::new(motion.frame_time(), channels, values).map_err(|_| FilterError::Overflow)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_channels_are_filtered_unwrapped_across_180_degrees() {
        let text = "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 2 Xposition Yrotation\n}\n\
            MOTION\nFrames: 0\nFrame Time: 0.01\n";
        let skeleton = crate::codec::bvh::parse(text).unwrap().skeleton;
        for config in ["butter4:5", "oneeuro:1,0.5"] {
            let config: FilterConfig = config.parse().unwrap();
            let mut filter = config.build(&skeleton, 100.0).unwrap();
            let mut out = [0.0; 2];
            let mut previous = None;
            // Turning at 200°/s through +180° → -180°: wrapped input, continuous output.
            for i in 0..200 {
                let angle = crate::skeleton::euler::wrap_degrees(100.0 + 2.0 * i as f64);
                filter.process(&[0.0, angle], &mut out);
                if let Some(p) = previous {
                    let step: f64 = out[1] - p;
                    assert!((0.0..=2.5).contains(&step), "{config}: step {step} at {i}");
                }
                previous = Some(out[1]);
            }
            assert!(out[1] > 400.0, "{config}: kept unwrapped, {}", out[1]);
        }
    }

    /// The frame filter runs section by section over all channels; each channel must come out
    /// to the bit as the cascade run on that channel alone (`Butterworth::filter`, which
    /// starts in the first value's steady state as the frame filter does after a reset).
    #[test]
    fn frame_filter_is_the_per_channel_cascade_to_the_bit() {
        let text = "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n\
            JOINT j\n{\nOFFSET 0 1 0\nCHANNELS 2 Xposition Zposition\nEnd Site\n{\nOFFSET 0 1 0\n}\n}\n}\n\
            MOTION\nFrames: 0\nFrame Time: 0.01\n";
        let skeleton = crate::codec::bvh::parse(text).unwrap().skeleton;
        for config in ["butter2:5", "butter4:12", "butter8:30"] {
            let config: FilterConfig = config.parse().unwrap();
            let Ok(Kind::Butterworth(cascade)) = config.design(100.0) else {
                panic!("{config} is a Butterworth");
            };
            let mut filter = config.build(&skeleton, 100.0).unwrap();
            let signal = |c: usize, i: usize| ((i * (c + 3)) as f64 * 0.37).sin() * 50.0 + c as f64;
            for round in 0..2 {
                let mut out = vec![[0.0; 5]; 300];
                for (i, row) in out.iter_mut().enumerate() {
                    let frame: Vec<f64> = (0..5).map(|c| signal(c, i + round)).collect();
                    filter.process(&frame, row);
                }
                for c in 0..5 {
                    let alone: Vec<f64> = (0..300).map(|i| signal(c, i + round)).collect();
                    let expected = cascade.filter(&alone);
                    for (i, row) in out.iter().enumerate() {
                        assert_eq!(
                            row[c].to_bits(),
                            expected[i].to_bits(),
                            "{config} c{c} f{i}"
                        );
                    }
                }
                // After a reset the next frame starts the filter afresh.
                filter.reset();
            }
        }
    }

    #[test]
    fn parses_and_prints_the_cli_forms() {
        for text in [
            "none",
            "butter2:6",
            "butter4:7.5",
            "oneeuro:1,0.007",
            "oneeuro:1,0.5,2",
        ] {
            let config: FilterConfig = text.parse().unwrap();
            let again: FilterConfig = config.to_string().parse().unwrap();
            assert_eq!(config, again, "{text}");
        }
        for bad in ["butter:6", "butter2", "oneeuro:1", "median:3", "butter4:x"] {
            assert!(bad.parse::<FilterConfig>().is_err(), "{bad}");
        }
        assert!(
            FilterConfig::OneEuro {
                min_cutoff: 0.0,
                beta: 0.0,
                d_cutoff: 1.0
            }
            .validate(120.0)
            .is_err()
        );
        assert!(
            "butter4:70"
                .parse::<FilterConfig>()
                .unwrap()
                .validate(120.0)
                .is_err()
        );
    }
}
