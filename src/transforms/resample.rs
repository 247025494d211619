//! Resampling motion to another frame rate: offline for clips, online for streams.
//!
//! Position channels are interpolated linearly; each joint's rotation is interpolated as a
//! quaternion by slerp (not angle by angle, which takes wrong paths between distant angles)
//! and written back as Euler angles in the joint's own channel order, each moved by whole
//! turns next to the earlier frame's angle so the channels stay continuous. Output frames that
//! fall on a source frame copy it exactly.
//!
//! Timing uses the source's nominal rate ([`nominal_fps`]: `Frame Time: 0.0333333` is 30 fps),
//! so 30 → 120 fps lands every 4th output frame exactly on a source frame.
//!
//! Going down in rate offline, the clip goes through the band-limited resampler
//! ([`crate::transforms::band_limited`]: a windowed sinc with its cutoff at the target's
//! Nyquist frequency, flat to 90% of it), which filters and decimates in one. Online, an
//! anti-alias low-pass runs first: a causal 4th-order Butterworth at 0.4 × the target rate (80%
//! of its Nyquist frequency), because the sinc's linear phase would delay every frame by half
//! its length (1.07 s at 30 fps).
//!
//! Online ([`StreamResampler`]), an output frame at time `t` is emitted when the first source
//! frame at or after `t` arrives: the delay is under one source frame period, plus the
//! anti-alias filter's group delay when going down ([`StreamResampler::delay_seconds`]).

use nalgebra::UnitQuaternion;

use crate::frame::{Motion, nominal_fps};
use crate::skeleton::euler::{from_matrix, nearest_turn, quaternion, slerp, to_matrix};
use crate::skeleton::{Axis, ChannelKind, Skeleton};
use crate::transforms::band_limited;
pub use crate::transforms::band_limited::ResampleError;
use crate::transforms::filter::{ChannelFilter, FilterConfig};

/// One joint's rotation channels: axes in listed order and their frame indices.
#[derive(Debug, Clone)]
struct JointRotation {
    axes: Vec<Axis>,
    channels: Vec<usize>,
}

/// How to interpolate between two frames of one skeleton.
#[derive(Debug, Clone)]
pub(crate) struct Interpolator {
    positions: Vec<usize>,
    rotations: Vec<JointRotation>,
}

impl Interpolator {
    pub(crate) fn new(skeleton: &Skeleton) -> Interpolator {
        let mut positions = Vec::new();
        let mut rotations = Vec::new();
        for joint in skeleton.joints() {
            for (i, kind) in joint.channels.iter().enumerate() {
                if matches!(kind, ChannelKind::Position(_)) {
                    positions.push(joint.first_channel + i);
                }
            }
            let (axes, channels): (Vec<Axis>, Vec<usize>) =
                joint.rotation_channels().into_iter().unzip();
            if !axes.is_empty() {
                rotations.push(JointRotation { axes, channels });
            }
        }
        Interpolator {
            positions,
            rotations,
        }
    }

    /// `out` = the frame a fraction `t` (0 < t < 1) of the way from `a` to `b`.
    pub(crate) fn interpolate(&self, a: &[f64], b: &[f64], t: f64, out: &mut [f64]) {
        for &c in &self.positions {
            out[c] = a[c] + (b[c] - a[c]) * t;
        }
        let mut angles = [0.0; 3];
        for joint in &self.rotations {
            let n = joint.channels.len();
            for (k, &c) in joint.channels.iter().enumerate() {
                angles[k] = a[c];
            }
            let qa = quaternion(&to_matrix(&joint.axes, &angles[..n]));
            for (k, &c) in joint.channels.iter().enumerate() {
                angles[k] = b[c];
            }
            let qb = quaternion(&to_matrix(&joint.axes, &angles[..n]));
            let q: UnitQuaternion<f64> = slerp(&qa, &qb, t);
            let euler = from_matrix(&joint.axes, q.to_rotation_matrix().matrix());
            for (k, &c) in joint.channels.iter().enumerate() {
                let reference = a[c] + (nearest_turn(b[c], a[c]) - a[c]) * t;
                out[c] = nearest_turn(euler[k], reference);
            }
        }
    }
}

fn anti_alias(target_fps: f64) -> FilterConfig {
    FilterConfig::Butterworth {
        order: 4,
        cutoff_hz: 0.4 * target_fps,
    }
}

/// `motion` at `target_fps`, covering the same time span (the last output frame is at or
/// before the last source frame).
pub fn resample(
    skeleton: &Skeleton,
    motion: &Motion,
    target_fps: f64,
) -> Result<Motion, ResampleError> {
    if !(target_fps > 0.0 && target_fps.is_finite()) {
        return Err(ResampleError::Rate(target_fps));
    }
    let source_fps = nominal_fps(motion.fps());
    if motion.len() < 2 || (source_fps - target_fps).abs() <= 1e-9 * target_fps {
        return Ok(Motion::new(
            1.0 / target_fps,
            motion.channels(),
            motion.values().to_vec(),
        )
        .expect("same values, valid frame time"));
    }
    if target_fps < source_fps {
        return band_limited::resample(skeleton, motion, target_fps, 1.0);
    }
    let ratio = source_fps / target_fps;
    let last = (motion.len() - 1) as f64;
    let count = (last / ratio + 1e-9).floor() as usize + 1;
    let interpolator = Interpolator::new(skeleton);
    let channels = motion.channels();
    let mut values = vec![0.0; count * channels];
    for (j, out) in values.chunks_exact_mut(channels).enumerate() {
        let t = j as f64 * ratio;
        let i = (t + 1e-9).floor() as usize;
        let frac = t - i as f64;
        if frac <= 1e-9 || i + 1 >= motion.len() {
            out.copy_from_slice(motion.frame(i.min(motion.len() - 1)));
        } else {
            interpolator.interpolate(motion.frame(i), motion.frame(i + 1), frac, out);
        }
    }
    // Interpolating ordinary values stays finite; values near f64::MAX can overflow.
    Motion::new(1.0 / target_fps, channels, values).map_err(|_| ResampleError::Overflow)
}

/// Resamples a live stream frame by frame. Built once; [`Self::process`] allocates nothing.
#[derive(Debug, Clone)]
pub struct StreamResampler {
    interpolator: Interpolator,
    anti_alias: Option<ChannelFilter>,
    /// Source frames per output frame.
    ratio: f64,
    source_fps: f64,
    delay_frames: f64,
    previous: Vec<f64>,
    current: Vec<f64>,
    output: Vec<f64>,
    /// Index of the next source frame.
    index: u64,
    /// Output frames emitted so far; the next is due at `emitted · ratio` source frames.
    emitted: u64,
}

impl StreamResampler {
    /// A resampler from `source_fps` to `target_fps` for frames of `skeleton`.
    pub fn new(
        skeleton: &Skeleton,
        source_fps: f64,
        target_fps: f64,
    ) -> Result<StreamResampler, ResampleError> {
        for rate in [source_fps, target_fps] {
            if !(rate > 0.0 && rate.is_finite()) {
                return Err(ResampleError::Rate(rate));
            }
        }
        let (anti_alias, delay_frames) = if target_fps < source_fps {
            let config = anti_alias(target_fps);
            (
                Some(config.build(skeleton, source_fps)?),
                config.group_delay_frames(source_fps)?,
            )
        } else {
            (None, 0.0)
        };
        let channels = skeleton.channel_count();
        Ok(StreamResampler {
            interpolator: Interpolator::new(skeleton),
            anti_alias,
            ratio: source_fps / target_fps,
            source_fps,
            delay_frames,
            previous: vec![0.0; channels],
            current: vec![0.0; channels],
            output: vec![0.0; channels],
            index: 0,
            emitted: 0,
        })
    }

    /// The most an output frame lags its time: one source period plus the anti-alias delay.
    pub fn delay_seconds(&self) -> f64 {
        (1.0 + self.delay_frames) / self.source_fps
    }

    /// How far an output frame's content lags its time, in source frames: the anti-alias
    /// filter's group delay (0 going up). The time at which a frame is emitted is
    /// [`Self::delay_seconds`]; this is what a frame's number should be corrected by.
    pub fn content_delay_frames(&self) -> f64 {
        self.delay_frames
    }

    /// Starts again as if the next frame were the first (after a gap).
    pub fn reset(&mut self) {
        self.index = 0;
        self.emitted = 0;
        if let Some(f) = &mut self.anti_alias {
            f.reset();
        }
    }

    /// Takes one source frame and calls `emit` for each output frame now due (0 or more).
    pub fn process(&mut self, frame: &[f64], mut emit: impl FnMut(&[f64])) {
        std::mem::swap(&mut self.previous, &mut self.current);
        match &mut self.anti_alias {
            Some(f) => f.process(frame, &mut self.current),
            None => self.current.copy_from_slice(frame),
        }
        let k = self.index as f64;
        loop {
            // Computed from the count, not accumulated, so long streams do not drift.
            let next = self.emitted as f64 * self.ratio;
            if next > k + 1e-9 {
                break;
            }
            let frac = next - (k - 1.0);
            if self.index == 0 || frac >= 1.0 - 1e-9 {
                emit(&self.current);
            } else {
                self.interpolator.interpolate(
                    &self.previous,
                    &self.current,
                    frac,
                    &mut self.output,
                );
                emit(&self.output);
            }
            self.emitted += 1;
        }
        self.index += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::codec::bvh;

    const ONE_JOINT: &str = "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 4 Xposition Zrotation Xrotation Yrotation\n}\n\
        MOTION\nFrames: 3\nFrame Time: 0.5\n0 170 0 0\n10 -170 0 0\n20 -150 0 0\n";

    #[test]
    fn upsampling_slerps_the_short_way_and_copies_source_frames() {
        let clip = bvh::parse(ONE_JOINT).unwrap();
        let up = resample(&clip.skeleton, &clip.motion, 8.0).unwrap();
        assert_eq!(up.len(), 9);
        assert_eq!(up.frame(4), clip.motion.frame(1));
        // Half way from 170° to -170° about z is 180° (continuous: 180, not 0).
        let mid = up.frame(2);
        assert!((mid[0] - 5.0).abs() < 1e-12);
        assert!((mid[1] - 180.0).abs() < 1e-9, "{mid:?}");
    }

    #[test]
    fn the_stream_resampler_matches_the_offline_one_when_going_up() {
        let clip = bvh::parse(ONE_JOINT).unwrap();
        let offline = resample(&clip.skeleton, &clip.motion, 8.0).unwrap();
        let mut stream = StreamResampler::new(&clip.skeleton, 2.0, 8.0).unwrap();
        let mut online = Vec::new();
        for frame in clip.motion.frames() {
            stream.process(frame, |f| online.extend_from_slice(f));
        }
        assert_eq!(online.len(), offline.values().len());
        for (a, b) in online.iter().zip(offline.values()) {
            assert!((a - b).abs() < 1e-9);
        }
        assert!((stream.delay_seconds() - 0.5).abs() < 1e-12);
    }

    #[test]
    fn huge_values_give_an_error_not_a_panic() {
        let text = ONE_JOINT
            .replace("20 -150 0 0", "1.7e308 -150 0 0")
            .replace("10 -170", "-1.7e308 -170");
        let clip = bvh::parse(&text).unwrap();
        assert!(matches!(
            resample(&clip.skeleton, &clip.motion, 8.0),
            Err(ResampleError::Overflow)
        ));
        let filter: crate::transforms::filter::FilterConfig = "butter2:0.5".parse().unwrap();
        assert!(
            crate::transforms::filter::zero_phase(&filter, &clip.skeleton, &clip.motion).is_err()
        );
    }

    #[test]
    fn rejects_bad_rates() {
        let clip = bvh::parse(ONE_JOINT).unwrap();
        for rate in [0.0, -1.0, f64::NAN] {
            assert!(resample(&clip.skeleton, &clip.motion, rate).is_err());
        }
    }
}
