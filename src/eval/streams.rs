//! Test streams for segmentation: clips of one skeleton joined end to end, with the root's
//! horizontal path continued across each join (the next clip's hips start where the last
//! clip's ended), so no join shows as a jump in position.

use crate::clip::Clip;
use crate::frame::Motion;
use crate::skeleton::ChannelKind;
use crate::skeleton::canonical::{CanonicalJoint, CanonicalMap};

/// A joined stream and where each piece lies in it (first and last frame, inclusive).
#[derive(Debug, Clone)]
pub struct Stream {
    /// The frames.
    pub motion: Motion,
    /// `(first, last)` frame of each piece, in order.
    pub pieces: Vec<(u64, u64)>,
}

/// Joins `clips` (same skeleton and channel layout) into one stream.
///
/// # Panics
/// If the clips have different channel counts (a programming error in the caller).
pub fn join(clips: &[&Clip], map: &CanonicalMap) -> Stream {
    let first = clips[0];
    let channels = first.skeleton.channel_count();
    let up = map.up.axis();
    // The hips' horizontal position channels (the root path lives there in Bandai and CMU).
    let hips = map.get(CanonicalJoint::Hips).unwrap_or(0);
    let joint = &first.skeleton.joints()[hips];
    let horizontal: Vec<usize> = joint
        .channels
        .iter()
        .enumerate()
        .filter(|(_, c)| matches!(c, ChannelKind::Position(a) if *a != up))
        .map(|(i, _)| joint.first_channel + i)
        .collect();
    let mut values: Vec<f64> = Vec::new();
    let mut pieces = Vec::new();
    for clip in clips {
        assert_eq!(
            clip.skeleton.channel_count(),
            channels,
            "clips must share a skeleton"
        );
        let start = (values.len() / channels) as u64;
        let shift: Vec<f64> = match values.len() {
            0 => vec![0.0; horizontal.len()],
            n => {
                let last = &values[n - channels..];
                horizontal
                    .iter()
                    .map(|&c| last[c] - clip.motion.frame(0)[c])
                    .collect()
            }
        };
        for frame in clip.motion.frames() {
            let at = values.len();
            values.extend_from_slice(frame);
            for (&c, d) in horizontal.iter().zip(&shift) {
                values[at + c] += d;
            }
        }
        pieces.push((start, (values.len() / channels) as u64 - 1));
    }
    // Finite inputs shifted by finite amounts stay finite.
    let motion =
        Motion::new(first.motion.frame_time(), channels, values).expect("joined frames are valid");
    Stream { motion, pieces }
}
