//! Test streams for segmentation: clips of one skeleton joined end to end without jumps.
//!
//! At each join the next clip is turned about the vertical so that its hips face the way the
//! last clip's hips faced at its end (when the hips' ancestors do not rotate, as in Bandai and
//! CMU files; otherwise it keeps its heading), and [`BLEND_SECONDS`] of transition frames are
//! put between the two: every joint's rotation goes by slerp from the last clip's final pose
//! to the next clip's first, and every other position channel linearly, both eased with a
//! raised cosine, while the root's horizontal path carries on at the last clip's final
//! velocity (the next clip's path is moved to start where it arrives). Transition angles are
//! written on the Euler branch next to the frame before, so channels stay continuous. The
//! clips themselves are unchanged apart from the turn and the move, and the transition frames
//! belong to no piece.

use nalgebra::UnitQuaternion;

use crate::clip::Clip;
use crate::frame::{Motion, nominal_fps};
use crate::skeleton::canonical::{CanonicalJoint, CanonicalMap};
use crate::skeleton::euler::{about_up, from_matrix_near, heading, quaternion, slerp, to_matrix};
use crate::skeleton::{Axis, ChannelKind, Skeleton};

/// How long the pose blend after each join lasts.
pub const BLEND_SECONDS: f64 = 0.2;

/// A joined stream and where each piece lies in it (first and last frame, inclusive).
#[derive(Debug, Clone)]
pub struct Stream {
    /// The frames.
    pub motion: Motion,
    /// `(first, last)` frame of each piece, in order.
    pub pieces: Vec<(u64, u64)>,
}

/// The hips joint and its horizontal position channels (the root path lives there in Bandai and
/// CMU files).
fn hips_horizontal(skeleton: &Skeleton, map: &CanonicalMap) -> (usize, Vec<usize>) {
    let up = map.up.axis();
    let hips = map.get(CanonicalJoint::Hips).unwrap_or(0);
    let joint = &skeleton.joints()[hips];
    let horizontal = joint
        .channels
        .iter()
        .enumerate()
        .filter(|(_, c)| matches!(c, ChannelKind::Position(a) if *a != up))
        .map(|(i, _)| joint.first_channel + i)
        .collect();
    (hips, horizontal)
}

/// Joins `clips` (same skeleton and channel layout) into one stream.
///
/// # Panics
/// If the clips have different channel counts (a programming error in the caller).
pub fn join(clips: &[&Clip], map: &CanonicalMap) -> Stream {
    let first = clips[0];
    let channels = first.skeleton.channel_count();
    let up = map.up.axis();
    let (hips, horizontal) = hips_horizontal(&first.skeleton, map);
    let blend = Blend::new(&first.skeleton, &horizontal);
    let turn = Turn::new(&first.skeleton, hips, &horizontal, up);
    let between = (BLEND_SECONDS * nominal_fps(first.motion.fps())).round() as usize;
    let mut values: Vec<f64> = Vec::new();
    let mut pieces = Vec::new();
    for clip in clips {
        assert_eq!(
            clip.skeleton.channel_count(),
            channels,
            "clips must share a skeleton"
        );
        let at = values.len();
        let turned = match &turn {
            Some(turn) if at > 0 => turn.apply(&values[at - channels..], &clip.motion),
            _ => None,
        };
        let motion = turned.as_ref().unwrap_or(&clip.motion);
        // Where the root arrives after the transition, at the last clip's final velocity.
        let shift: Vec<f64> = match at / channels {
            0 => vec![0.0; horizontal.len()],
            n => {
                let last = &values[at - channels..];
                let before = if n > 1 {
                    &values[at - 2 * channels..at - channels]
                } else {
                    last
                };
                let steps = (between + 1) as f64;
                horizontal
                    .iter()
                    .map(|&c| last[c] + steps * (last[c] - before[c]) - motion.frame(0)[c])
                    .collect()
            }
        };
        let mut first_frame = motion.frame(0).to_vec();
        for (&c, d) in horizontal.iter().zip(&shift) {
            first_frame[c] += d;
        }
        if at > 0 {
            let last = values[at - channels..].to_vec();
            blend.transition(&last, &first_frame, between, &mut values);
        }
        let start = (values.len() / channels) as u64;
        for frame in motion.frames() {
            let row = values.len();
            values.extend_from_slice(frame);
            for (&c, d) in horizontal.iter().zip(&shift) {
                values[row + c] += d;
            }
        }
        pieces.push((start, (values.len() / channels) as u64 - 1));
    }
    // Finite inputs shifted and blended by finite amounts stay finite.
    let motion =
        Motion::new(first.motion.frame_time(), channels, values).expect("joined frames are valid");
    Stream { motion, pieces }
}

/// `clip` turned by `radians` about the vertical through its first hips position (a
/// right-handed turn about the up axis); `None` when its hips cannot be turned alone (no hips
/// rotation, not two horizontal hips position channels, or a rotating ancestor).
pub fn turn(clip: &Clip, map: &CanonicalMap, radians: f64) -> Option<Motion> {
    let (hips, horizontal) = hips_horizontal(&clip.skeleton, map);
    let turn = Turn::new(&clip.skeleton, hips, &horizontal, map.up.axis())?;
    let motion = &clip.motion;
    if !motion
        .frames()
        .all(|f| turn.ancestors.iter().all(|&c| f[c] == 0.0))
    {
        return None;
    }
    let reference = turn.rotation.iter().map(|&c| motion.frame(0)[c]).collect();
    turn.by(motion, radians, reference)
}

/// Turning a clip about the vertical at its hips.
struct Turn {
    up: Axis,
    /// The hips' rotation axes and channels.
    axes: Vec<Axis>,
    rotation: Vec<usize>,
    /// The hips' horizontal position channels, in axis order (two of them).
    horizontal: [usize; 2],
    horizontal_axes: [Axis; 2],
    /// Rotation channels above the hips.
    ancestors: Vec<usize>,
}

impl Turn {
    /// `None` when the hips have no rotation or not two horizontal position channels, or an
    /// ancestor has rotation channels (turning the hips alone would then not be a turn).
    fn new(skeleton: &Skeleton, hips: usize, horizontal: &[usize], up: Axis) -> Option<Turn> {
        let joints = skeleton.joints();
        let joint = &joints[hips];
        let (mut axes, mut rotation) = (Vec::new(), Vec::new());
        for (i, kind) in joint.channels.iter().enumerate() {
            if let ChannelKind::Rotation(a) = kind {
                axes.push(*a);
                rotation.push(joint.first_channel + i);
            }
        }
        // Bandai's joint_Root has rotation channels that are zero in dataset-2: `apply`
        // checks them per clip.
        let mut ancestors = Vec::new();
        let mut parent = joint.parent;
        while let Some(p) = parent {
            let j = &joints[p];
            ancestors.extend(
                j.channels
                    .iter()
                    .enumerate()
                    .filter(|(_, c)| !matches!(c, ChannelKind::Position(_)))
                    .map(|(i, _)| j.first_channel + i),
            );
            parent = j.parent;
        }
        if rotation.is_empty() || horizontal.len() != 2 {
            return None;
        }
        let axis_of = |c: usize| match joint.channels[c - joint.first_channel] {
            ChannelKind::Position(a) => a,
            ChannelKind::Rotation(a) => a,
        };
        Some(Turn {
            up,
            axes,
            rotation,
            horizontal: [horizontal[0], horizontal[1]],
            horizontal_axes: [axis_of(horizontal[0]), axis_of(horizontal[1])],
            ancestors,
        })
    }

    /// The hips' rotation in `frame`.
    fn rotation(&self, frame: &[f64]) -> UnitQuaternion<f64> {
        let angles: Vec<f64> = self.rotation.iter().map(|&c| frame[c]).collect();
        quaternion(&to_matrix(&self.axes, &angles))
    }

    /// The heading (radians about `up`) of the hips in `frame`.
    fn heading(&self, frame: &[f64]) -> f64 {
        heading(
            self.rotation(frame).to_rotation_matrix().matrix(),
            self.up.index(),
        )
    }

    /// `motion` turned about the vertical through its first hips position, so that its first
    /// frame's hips heading matches `last`'s; `None` when a channel above the hips rotates in
    /// either.
    fn apply(&self, last: &[f64], motion: &Motion) -> Option<Motion> {
        let still = |frame: &[f64]| self.ancestors.iter().all(|&c| frame[c] == 0.0);
        if !still(last) || !motion.frames().all(still) {
            return None;
        }
        let first = motion.frame(0);
        let angle = self.heading(last) - self.heading(first);
        let reference: Vec<f64> = self.rotation.iter().map(|&c| last[c]).collect();
        self.by(motion, angle, reference)
    }

    /// `motion` turned by `angle` (radians, right-handed about up) about the vertical through
    /// its first hips position; rotations written on the branch next to `reference` first.
    fn by(&self, motion: &Motion, angle: f64, mut reference: Vec<f64>) -> Option<Motion> {
        let first = motion.frame(0);
        let up = self.up.index();
        let yaw = about_up(up, angle);
        let (i, j) = ((up + 1) % 3, (up + 2) % 3);
        let (sin, cos) = angle.sin_cos();
        let pivot = [first[self.horizontal[0]], first[self.horizontal[1]]];
        let mut values = motion.values().to_vec();
        let channels = motion.channels();
        for row in values.chunks_exact_mut(channels) {
            // Rotate the horizontal path about the pivot: (i, j) → (cos·i − sin·j, sin·i + cos·j).
            let mut world = [0.0; 3];
            for (k, &c) in self.horizontal.iter().enumerate() {
                world[self.horizontal_axes[k].index()] = row[c] - pivot[k];
            }
            let (x, y) = (world[i], world[j]);
            world[i] = cos * x - sin * y;
            world[j] = sin * x + cos * y;
            for (k, &c) in self.horizontal.iter().enumerate() {
                row[c] = pivot[k] + world[self.horizontal_axes[k].index()];
            }
            let turned = yaw * self.rotation(row).to_rotation_matrix().matrix();
            let angles = from_matrix_near(&self.axes, &turned, &reference);
            for (k, &c) in self.rotation.iter().enumerate() {
                row[c] = angles[k];
                reference[k] = angles[k];
            }
        }
        Motion::new(motion.frame_time(), channels, values).ok()
    }
}

/// The channels a join blends.
struct Blend {
    /// Position channels other than the root's horizontal path.
    positions: Vec<usize>,
    /// Each joint's rotation axes and channels.
    rotations: Vec<(Vec<Axis>, Vec<usize>)>,
}

impl Blend {
    fn new(skeleton: &Skeleton, horizontal: &[usize]) -> Blend {
        let mut positions = Vec::new();
        let mut rotations = Vec::new();
        for joint in skeleton.joints() {
            let (mut axes, mut list) = (Vec::new(), Vec::new());
            for (i, kind) in joint.channels.iter().enumerate() {
                let c = joint.first_channel + i;
                match kind {
                    ChannelKind::Position(_) if !horizontal.contains(&c) => positions.push(c),
                    ChannelKind::Position(_) => {}
                    ChannelKind::Rotation(axis) => {
                        axes.push(*axis);
                        list.push(c);
                    }
                }
            }
            if !list.is_empty() {
                rotations.push((axes, list));
            }
        }
        Blend {
            positions,
            rotations,
        }
    }

    /// Appends `n` transition frames from `last` to `next` (both excluded) to `out`.
    fn transition(&self, last: &[f64], next: &[f64], n: usize, out: &mut Vec<f64>) {
        let channels = last.len();
        let ease =
            |k: usize| 0.5 * (1.0 - (std::f64::consts::PI * k as f64 / (n + 1) as f64).cos());
        let mut angles = [0.0; 3];
        let mut reference = [0.0; 3];
        let quaternion_of =
            |axes: &[Axis], list: &[usize], frame: &[f64], angles: &mut [f64; 3]| {
                for (slot, &c) in angles.iter_mut().zip(list) {
                    *slot = frame[c];
                }
                quaternion(&to_matrix(axes, &angles[..list.len()]))
            };
        for k in 1..=n {
            let row = out.len();
            let t = ease(k);
            let linear = k as f64 / (n + 1) as f64;
            out.extend(last.iter().zip(next).map(|(a, b)| a + (b - a) * linear));
            for &c in &self.positions {
                out[row + c] = last[c] + (next[c] - last[c]) * t;
            }
            for (axes, list) in &self.rotations {
                let from = quaternion_of(axes, list, last, &mut angles);
                let to = quaternion_of(axes, list, next, &mut angles);
                let previous = &out[row - channels..row];
                for (slot, &c) in reference.iter_mut().zip(list) {
                    *slot = previous[c];
                }
                let q = slerp(&from, &to, t);
                let euler = from_matrix_near(axes, q.to_rotation_matrix().matrix(), &reference);
                for (v, &c) in euler.iter().zip(list) {
                    out[row + c] = *v;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::canonical::CanonicalMaps;
    use crate::skeleton::euler::wrap_degrees;

    fn replay(name: &str) -> Clip {
        Clip::read(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("replay/bandai")
                .join(name),
        )
        .unwrap()
    }

    #[test]
    fn joins_turn_continue_and_put_transition_frames_between_unchanged_clips() {
        let walk = replay("dataset-2_walk_masculine_002.bvh.gz");
        let run = replay("dataset-2_run_feminine_002.bvh.gz");
        let map = CanonicalMaps::builtin().resolve(&walk.skeleton).unwrap();
        let stream = join(&[&walk, &run], &map);
        let between = (BLEND_SECONDS * 30.0).round() as u64;
        let (w, r) = (stream.pieces[0], stream.pieces[1]);
        assert_eq!(w, (0, walk.motion.len() as u64 - 1));
        assert_eq!(r.0, w.1 + 1 + between);
        assert_eq!(r.1 - r.0 + 1, run.motion.len() as u64);
        let m = &stream.motion;
        let (hips, horizontal) = hips_horizontal(&walk.skeleton, &map);
        let hips_channels = walk.skeleton.joints()[hips].channel_range();
        // Every channel below the hips is the run's own, frame for frame.
        for t in 0..run.motion.len() {
            let (a, b) = (m.frame(r.0 as usize + t), run.motion.frame(t));
            for c in hips_channels.end..m.channels() {
                assert_eq!(a[c], b[c], "frame {t} channel {c}");
            }
        }
        // The run starts facing the way the walk ended.
        let turn = Turn::new(&walk.skeleton, hips, &horizontal, map.up.axis()).unwrap();
        let facing = |frame: &[f64]| turn.heading(frame).to_degrees();
        let (end, start) = (m.frame(w.1 as usize), m.frame(r.0 as usize));
        assert!(wrap_degrees(facing(end) - facing(start)).abs() < 1e-6);
        // Through the transition every rotation channel moves in small, even steps.
        for t in w.1 as usize..r.0 as usize {
            for c in 0..m.channels() {
                let step = wrap_degrees(m.frame(t + 1)[c] - m.frame(t)[c]).abs();
                let whole = wrap_degrees(start[c] - end[c]).abs();
                assert!(
                    step <= whole / 2.0 + 1.0 || c < hips_channels.start + 3,
                    "t {t} c {c}"
                );
            }
        }
    }
}
