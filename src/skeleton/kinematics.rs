//! Forward kinematics: the global position and rotation of every joint and end site per frame.
//!
//! Conventions (the ones BVH exporters and importers such as Blender's agree on):
//! - A joint's local rotation is the product of its rotation channels **in the order they are
//!   listed** (intrinsic rotations): `CHANNELS 3 Zrotation Xrotation Yrotation` gives
//!   `R = Rz(z) · Rx(x) · Ry(y)`. Angles are in degrees.
//! - A joint's local translation is its `OFFSET`, except that each position channel the joint
//!   has **replaces** the matching offset component. (Bandai's non-root joints carry position
//!   channels equal to their offsets, and the root's channels hold the absolute location, so
//!   adding them would double every bone.)
//! - `global(j) = global(parent) · T(translation) · R`, so a joint's global position is
//!   `p(parent) + R(parent) · translation`, and an end site is at `p(j) + R(j) · end_offset`.
//!
//! The replace rule is what `bvhio` and the PyPI `bvh`-based reference do too. One exporter
//! disagrees: the 100-joint Character Creator files store the root's position channels as a
//! displacement from its `OFFSET` (`Yposition ≈ 0.6` under `OFFSET 0 105.2 0`), so their
//! global heights come out 105 cm low. Features are hips-relative or velocities, which a
//! constant root offset does not change.
//!
//! [`ForwardKinematics`] is compiled once from a [`Skeleton`]; [`ForwardKinematics::solve`]
//! then fills a preallocated [`Pose`] with no allocation, so the live pipeline can call it per
//! frame.

use nalgebra::{Matrix3, Vector3};

use super::{Axis, ChannelKind, Skeleton};

/// Global transforms of every joint for one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Pose {
    /// Global position of each joint, in the file's length unit.
    pub positions: Vec<Vector3<f64>>,
    /// Global rotation of each joint (maps the joint's local axes to world axes).
    pub rotations: Vec<Matrix3<f64>>,
    /// Global position of each end site, in the order of [`ForwardKinematics::end_site_joints`].
    pub end_sites: Vec<Vector3<f64>>,
}

/// How one joint turns a frame into its local transform; precomputed from the channel list.
#[derive(Debug, Clone)]
struct JointProgram {
    parent: Option<usize>,
    offset: Vector3<f64>,
    /// `(axis index, channel index)` of each position channel.
    positions: Vec<(usize, usize)>,
    /// `(axis, channel index)` of each rotation channel, in listed (application) order.
    rotations: Vec<(Axis, usize)>,
    end_site: Option<Vector3<f64>>,
}

/// Forward kinematics for one skeleton, built once.
#[derive(Debug, Clone)]
pub struct ForwardKinematics {
    joints: Vec<JointProgram>,
    end_site_joints: Vec<usize>,
    channel_count: usize,
}

/// The rotation about one axis by `degrees`.
pub fn axis_rotation(axis: Axis, degrees: f64) -> Matrix3<f64> {
    let (s, c) = degrees.to_radians().sin_cos();
    match axis {
        Axis::X => Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c),
        Axis::Y => Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c),
        Axis::Z => Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
    }
}

impl ForwardKinematics {
    /// Compiles the skeleton's channel layout into per-joint programs.
    pub fn new(skeleton: &Skeleton) -> ForwardKinematics {
        let joints = skeleton
            .joints()
            .iter()
            .map(|joint| {
                let mut positions = Vec::new();
                let mut rotations = Vec::new();
                for (i, kind) in joint.channels.iter().enumerate() {
                    let channel = joint.first_channel + i;
                    match kind {
                        ChannelKind::Position(axis) => positions.push((axis.index(), channel)),
                        ChannelKind::Rotation(axis) => rotations.push((*axis, channel)),
                    }
                }
                JointProgram {
                    parent: joint.parent,
                    offset: joint.offset,
                    positions,
                    rotations,
                    end_site: joint.end_site,
                }
            })
            .collect();
        let end_site_joints = skeleton
            .joints()
            .iter()
            .enumerate()
            .filter(|(_, j)| j.end_site.is_some())
            .map(|(i, _)| i)
            .collect();
        ForwardKinematics {
            joints,
            end_site_joints,
            channel_count: skeleton.channel_count(),
        }
    }

    /// Indices of the joints that carry an end site, in the order of [`Pose::end_sites`].
    pub fn end_site_joints(&self) -> &[usize] {
        &self.end_site_joints
    }

    /// A pose with room for every joint and end site, to be filled by [`Self::solve`].
    pub fn new_pose(&self) -> Pose {
        Pose {
            positions: vec![Vector3::zeros(); self.joints.len()],
            rotations: vec![Matrix3::identity(); self.joints.len()],
            end_sites: vec![Vector3::zeros(); self.end_site_joints.len()],
        }
    }

    /// The local rotation and translation of joint `index` for `frame`.
    fn local(&self, index: usize, frame: &[f64]) -> (Matrix3<f64>, Vector3<f64>) {
        let program = &self.joints[index];
        let mut translation = program.offset;
        for &(axis, channel) in &program.positions {
            translation[axis] = frame[channel];
        }
        let mut rotation = Matrix3::identity();
        for &(axis, channel) in &program.rotations {
            rotation *= axis_rotation(axis, frame[channel]);
        }
        (rotation, translation)
    }

    /// Fills `pose` with the global transforms for `frame`. Allocates nothing.
    ///
    /// # Panics
    /// If `frame` is shorter than the skeleton's channel count or `pose` was not made by
    /// [`Self::new_pose`] for this skeleton: both are programming errors, not data errors (the
    /// BVH parser guarantees the frame length).
    pub fn solve(&self, frame: &[f64], pose: &mut Pose) {
        assert!(
            frame.len() >= self.channel_count,
            "frame shorter than the skeleton's channels"
        );
        assert_eq!(
            pose.positions.len(),
            self.joints.len(),
            "pose built for another skeleton"
        );
        for index in 0..self.joints.len() {
            let (rotation, translation) = self.local(index, frame);
            match self.joints[index].parent {
                None => {
                    pose.rotations[index] = rotation;
                    pose.positions[index] = translation;
                }
                Some(parent) => {
                    let parent_rotation = pose.rotations[parent];
                    pose.positions[index] = pose.positions[parent] + parent_rotation * translation;
                    pose.rotations[index] = parent_rotation * rotation;
                }
            }
        }
        for (slot, &joint) in self.end_site_joints.iter().enumerate() {
            if let Some(offset) = self.joints[joint].end_site {
                pose.end_sites[slot] = pose.positions[joint] + pose.rotations[joint] * offset;
            }
        }
    }

    /// Global rotation and position of one joint, composing only its chain of ancestors (cheap
    /// when only, say, the hips are needed: the root trajectory through a dummy root).
    pub fn solve_joint(&self, frame: &[f64], joint: usize) -> (Matrix3<f64>, Vector3<f64>) {
        let (mut rotation, mut position) = self.local(joint, frame);
        let mut cursor = self.joints[joint].parent;
        while let Some(parent) = cursor {
            let (parent_rotation, parent_translation) = self.local(parent, frame);
            position = parent_translation + parent_rotation * position;
            rotation = parent_rotation * rotation;
            cursor = self.joints[parent].parent;
        }
        (rotation, position)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::Joint;

    const EPS: f64 = 1e-12;

    /// A root at the origin with the given rotation channels and a child one unit along +x.
    fn arm(channels: &[ChannelKind]) -> Skeleton {
        Skeleton::new(vec![
            Joint {
                name: "root".into(),
                parent: None,
                offset: Vector3::zeros(),
                channels: channels.to_vec(),
                first_channel: 0,
                end_site: None,
            },
            Joint {
                name: "child".into(),
                parent: Some(0),
                offset: Vector3::new(1.0, 0.0, 0.0),
                channels: vec![],
                first_channel: channels.len(),
                end_site: Some(Vector3::new(0.0, 2.0, 0.0)),
            },
        ])
        .unwrap()
    }

    fn close(a: Vector3<f64>, b: Vector3<f64>) -> bool {
        (a - b).norm() < EPS
    }

    #[test]
    fn a_quarter_turn_about_each_axis_moves_the_child_where_the_right_hand_rule_says() {
        use Axis::*;
        let x = Vector3::new(1.0, 0.0, 0.0);
        let y = Vector3::new(0.0, 1.0, 0.0);
        let z = Vector3::new(0.0, 0.0, 1.0);
        // Rotating +x by 90° about z gives +y; about y gives -z; about x leaves it.
        for (axis, expected) in [(Z, y), (Y, -z), (X, x)] {
            let skeleton = arm(&[ChannelKind::Rotation(axis)]);
            let fk = ForwardKinematics::new(&skeleton);
            let mut pose = fk.new_pose();
            fk.solve(&[90.0], &mut pose);
            assert!(
                close(pose.positions[1], expected),
                "{axis:?}: {:?}",
                pose.positions[1]
            );
        }
    }

    /// Intrinsic order: `Zrotation Xrotation` means R = Rz · Rx. With 90° each, the end site
    /// (child at +x, site +2y from it) lands at different places for ZX and XZ.
    #[test]
    fn rotation_order_is_the_listed_order_in_all_six_permutations() {
        use Axis::*;
        let orders = [
            [X, Y, Z],
            [X, Z, Y],
            [Y, X, Z],
            [Y, Z, X],
            [Z, X, Y],
            [Z, Y, X],
        ];
        let mut seen = Vec::new();
        for order in orders {
            let channels: Vec<_> = order.iter().map(|&a| ChannelKind::Rotation(a)).collect();
            let skeleton = arm(&channels);
            let fk = ForwardKinematics::new(&skeleton);
            let mut pose = fk.new_pose();
            let angles = [90.0, 90.0, 90.0];
            fk.solve(&angles, &mut pose);
            let expected = order
                .iter()
                .fold(Matrix3::identity(), |r, &a| r * axis_rotation(a, 90.0));
            assert!((pose.rotations[1] - expected).norm() < EPS);
            let site = expected * Vector3::new(1.0, 2.0, 0.0);
            assert!(close(pose.end_sites[0], site), "{order:?}");
            seen.push(pose.end_sites[0]);
        }
        // The orders are genuinely different: not all six land in the same place.
        assert!(seen.iter().any(|p| !close(*p, seen[0])));
    }

    #[test]
    fn position_channels_replace_offset_components_and_chains_compose() {
        let skeleton = Skeleton::new(vec![
            Joint {
                name: "dummy".into(),
                parent: None,
                offset: Vector3::zeros(),
                channels: vec![
                    ChannelKind::Position(Axis::Z),
                    ChannelKind::Rotation(Axis::Y),
                ],
                first_channel: 0,
                end_site: None,
            },
            Joint {
                name: "hips".into(),
                parent: Some(0),
                offset: Vector3::new(5.0, 90.0, 7.0),
                channels: vec![ChannelKind::Position(Axis::X)],
                first_channel: 2,
                end_site: None,
            },
        ])
        .unwrap();
        let fk = ForwardKinematics::new(&skeleton);
        // Dummy root moved 10 along z and turned 90° about y; hips x channel = 1.
        let frame = [10.0, 90.0, 1.0];
        let mut pose = fk.new_pose();
        fk.solve(&frame, &mut pose);
        // Hips local translation (1, 90, 7), rotated 90° about y: (7, 90, -1); plus (0, 0, 10).
        let expected = Vector3::new(7.0, 90.0, 9.0);
        assert!(
            close(pose.positions[1], expected),
            "{:?}",
            pose.positions[1]
        );
        let (rotation, position) = fk.solve_joint(&frame, 1);
        assert!(close(position, expected));
        assert!((rotation - pose.rotations[1]).norm() < EPS);
    }
}
