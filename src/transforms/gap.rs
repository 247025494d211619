//! Bridging a short gap in a stream: the frames missing between the last frame taken and the
//! next one, interpolated linearly (rotation channels the short way round, so a turn through
//! ±180° is not a spin the other way). Used wherever frames are numbered: the segmenter at the
//! model's rate and a performer's pipeline at its input rate. When a gap is too long to bridge
//! is the caller's to decide (it counts the gap and restarts its stage).

use crate::skeleton::euler::wrap_degrees;
use crate::skeleton::{ChannelKind, Skeleton};

/// Fills gaps between frames of one skeleton. Built once; nothing is allocated after that.
#[derive(Debug, Clone, Default)]
pub struct GapBridge {
    /// Whether each channel is a rotation (in degrees).
    rotation: Vec<bool>,
    /// The frame before the gap.
    from: Vec<f64>,
    scratch: Vec<f64>,
}

impl GapBridge {
    /// A bridge for frames of `skeleton`'s channels.
    pub fn new(skeleton: &Skeleton) -> GapBridge {
        let rotation: Vec<bool> = skeleton
            .joints()
            .iter()
            .flat_map(|j| {
                j.channels
                    .iter()
                    .map(|c| matches!(c, ChannelKind::Rotation(_)))
            })
            .collect();
        let width = rotation.len();
        GapBridge {
            rotation,
            from: vec![0.0; width],
            scratch: vec![0.0; width],
        }
    }

    /// The frame before the gap (of the skeleton's width): where [`Self::fill`] starts.
    pub fn start(&mut self, from: &[f64]) {
        self.from.copy_from_slice(from);
    }

    /// Calls `each(i, frame)` for `i` in `1..=missing`: the frame `i / (missing + 1)` of the way
    /// from the frame given to [`Self::start`] to `to`.
    pub fn fill(&mut self, to: &[f64], missing: u64, mut each: impl FnMut(u64, &[f64])) {
        for i in 1..=missing {
            let t = i as f64 / (missing + 1) as f64;
            for (c, out) in self.scratch.iter_mut().enumerate() {
                let (a, b) = (self.from[c], to[c]);
                let step = if self.rotation[c] {
                    wrap_degrees(b - a)
                } else {
                    b - a
                };
                *out = a + step * t;
            }
            each(i, &self.scratch);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotations_go_the_short_way_and_positions_straight() {
        let text = "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 2 Xposition Zrotation\n  \
                    End Site\n  {\n    OFFSET 0 1 0\n  }\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n0 0\n";
        let skeleton = crate::codec::bvh::parse(text).unwrap().skeleton;
        let mut bridge = GapBridge::new(&skeleton);
        let mut got = Vec::new();
        bridge.start(&[0.0, 170.0]);
        bridge.fill(&[3.0, -170.0], 2, |i, f| got.push((i, f.to_vec())));
        assert_eq!(got.len(), 2);
        assert_eq!(got[0].0, 1);
        assert!((got[0].1[0] - 1.0).abs() < 1e-12 && (got[1].1[0] - 2.0).abs() < 1e-12);
        // 170° → −170° is 20° forwards: 176.67°, 183.33°, not back through 0.
        assert!((got[0].1[1] - (170.0 + 20.0 / 3.0)).abs() < 1e-9, "{got:?}");
        assert!((got[1].1[1] - (170.0 + 40.0 / 3.0)).abs() < 1e-9, "{got:?}");
        let mut none = 0;
        bridge.fill(&[1.0, 1.0], 0, |_, _| none += 1);
        assert_eq!(none, 0);
    }
}
