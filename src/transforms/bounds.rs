//! Values no body gives: a frame is checked before any stage sees it (the live pipeline's
//! first step, and the segmenter's for frames given to it directly).
//!
//! A non-finite value, or a finite one beyond a physical bound (an angle past
//! `max_angle_deg`, a position past `max_position`), drops the frame; it is counted
//! (`non_finite`, `out_of_range`) and bridged like a missing frame. Before the bound, one frame
//! with every channel at 1e33 (a valid `f32`) ran through the filters and the decoder and cost
//! the walks after it.

use crate::skeleton::{ChannelKind, Skeleton};

/// The largest magnitudes a frame's channels may have.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ValueLimits {
    /// Rotation channels, in degrees (many turns, for senders that do not wrap angles).
    pub max_angle_deg: f64,
    /// Position channels, in the skeleton's length unit.
    pub max_position: f64,
}

impl Default for ValueLimits {
    /// 10⁵ degrees (about 280 turns) and 10⁶ units (10 km in centimetres).
    fn default() -> Self {
        ValueLimits {
            max_angle_deg: 1e5,
            max_position: 1e6,
        }
    }
}

impl ValueLimits {
    /// What is wrong with the limits, named under `prefix` (e.g. `limits.`).
    pub fn problems(&self, prefix: &str) -> Vec<String> {
        [
            (self.max_angle_deg, "max_angle_deg", 360.0),
            (self.max_position, "max_position", 1.0),
        ]
        .into_iter()
        .filter(|(value, _, least)| !(*least..=1e30).contains(value))
        .map(|(_, name, least)| format!("{prefix}{name} must be in [{least}, 1e30]"))
        .collect()
    }
}

/// What a frame's values are, against the bounds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Every value finite and within its bound.
    Fine,
    /// A NaN or an infinity.
    NonFinite,
    /// Finite, but a value beyond its bound.
    OutOfRange,
}

/// Each channel's bound, in frame order.
#[derive(Debug, Clone, PartialEq)]
pub struct Bounds {
    rotation: Vec<bool>,
    max: Vec<f64>,
}

impl Bounds {
    /// The bounds of `skeleton`'s channels under `limits`.
    pub fn new(skeleton: &Skeleton, limits: ValueLimits) -> Bounds {
        let rotation: Vec<bool> = skeleton
            .channel_kinds()
            .map(|kind| matches!(kind, ChannelKind::Rotation(_)))
            .collect();
        let mut bounds = Bounds {
            max: vec![0.0; rotation.len()],
            rotation,
        };
        bounds.set(limits);
        bounds
    }

    /// Holds the channels to `limits` from now on.
    pub fn set(&mut self, limits: ValueLimits) {
        for (max, &rotation) in self.max.iter_mut().zip(&self.rotation) {
            *max = if rotation {
                limits.max_angle_deg
            } else {
                limits.max_position
            };
        }
    }

    /// Checks `values` (as many as the skeleton has channels). One pass without branches, so
    /// the compiler can take several channels at a time.
    pub fn check(&self, values: &[f64]) -> Verdict {
        let (mut non_finite, mut beyond) = (false, false);
        for (v, max) in values.iter().zip(&self.max) {
            non_finite |= !v.is_finite();
            beyond |= v.abs() > *max;
        }
        match (non_finite, beyond) {
            (true, _) => Verdict::NonFinite,
            (false, true) => Verdict::OutOfRange,
            (false, false) => Verdict::Fine,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angles_and_positions_are_held_to_their_own_bounds() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let clip =
            crate::clip::Clip::read(root.join("replay/bandai/dataset-2_walk_masculine_002.bvh.gz"))
                .unwrap();
        let bounds = Bounds::new(&clip.skeleton, ValueLimits::default());
        let kinds: Vec<ChannelKind> = clip.skeleton.channel_kinds().collect();
        let rotation = kinds
            .iter()
            .position(|k| matches!(k, ChannelKind::Rotation(_)));
        let position = kinds
            .iter()
            .position(|k| matches!(k, ChannelKind::Position(_)));
        let (rotation, position) = (rotation.unwrap(), position.unwrap());
        let frame = clip.motion.frame(10).to_vec();
        assert_eq!(bounds.check(&frame), Verdict::Fine);
        let with = |at: usize, v: f64| {
            let mut f = frame.clone();
            f[at] = v;
            bounds.check(&f)
        };
        // Many turns are fine; a position of 5e5 units too, but not as an angle past 1e5.
        assert_eq!(with(rotation, 3_600.0), Verdict::Fine);
        assert_eq!(with(position, 5e5), Verdict::Fine);
        assert_eq!(with(rotation, -2e5), Verdict::OutOfRange);
        assert_eq!(with(position, 2e6), Verdict::OutOfRange);
        assert_eq!(with(rotation, f64::NAN), Verdict::NonFinite);
        assert_eq!(with(position, f64::NEG_INFINITY), Verdict::NonFinite);
        assert!(ValueLimits::default().problems("limits.").is_empty());
        let bad = ValueLimits {
            max_angle_deg: f64::NAN,
            max_position: 0.0,
        };
        assert_eq!(bad.problems("limits.").len(), 2);
    }
}
