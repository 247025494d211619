//! The skeleton: joints, their offsets and channels, and how a frame's values map onto them.
//!
//! A [`Skeleton`] is what a BVH `HIERARCHY` section describes: a forest of joints in pre-order
//! (every parent comes before its children), each with an offset from its parent, the channels
//! it reads from each frame, and at most one `End Site`. Forward kinematics lives in
//! [`kinematics`]; the mapping from joint names to the canonical body parts in [`canonical`].

pub mod automap;
pub mod canonical;
pub mod euler;
pub mod kinematics;
pub mod parts;

use nalgebra::Vector3;

/// One coordinate axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Axis {
    /// The x axis.
    X,
    /// The y axis.
    Y,
    /// The z axis.
    Z,
}

impl Axis {
    /// 0 for x, 1 for y, 2 for z.
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }

    /// The lower-case letter of the axis.
    pub fn letter(self) -> char {
        match self {
            Axis::X => 'x',
            Axis::Y => 'y',
            Axis::Z => 'z',
        }
    }
}

/// What one channel of a frame holds: a translation (in the file's length unit) or a rotation
/// (in degrees) about one axis of the joint's parent frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ChannelKind {
    /// Translation along an axis (`Xposition`, `Yposition`, `Zposition`).
    Position(Axis),
    /// Rotation about an axis, in degrees (`Xrotation`, `Yrotation`, `Zrotation`).
    Rotation(Axis),
}

impl ChannelKind {
    /// The six kinds, in the order BVH writers usually list them.
    pub const ALL: [ChannelKind; 6] = [
        ChannelKind::Position(Axis::X),
        ChannelKind::Position(Axis::Y),
        ChannelKind::Position(Axis::Z),
        ChannelKind::Rotation(Axis::X),
        ChannelKind::Rotation(Axis::Y),
        ChannelKind::Rotation(Axis::Z),
    ];

    /// The BVH spelling, e.g. `Zrotation`.
    pub fn bvh_name(self) -> &'static str {
        match self {
            ChannelKind::Position(Axis::X) => "Xposition",
            ChannelKind::Position(Axis::Y) => "Yposition",
            ChannelKind::Position(Axis::Z) => "Zposition",
            ChannelKind::Rotation(Axis::X) => "Xrotation",
            ChannelKind::Rotation(Axis::Y) => "Yrotation",
            ChannelKind::Rotation(Axis::Z) => "Zrotation",
        }
    }

    /// Parses a BVH channel name, ignoring ASCII case (`Xrotation`, `XROTATION`, `xrotation`).
    pub fn from_bvh_name(name: &str) -> Option<ChannelKind> {
        ChannelKind::ALL
            .into_iter()
            .find(|kind| kind.bvh_name().eq_ignore_ascii_case(name))
    }

    /// A short column name such as `pos_x` or `rot_z`.
    pub fn short_name(self) -> &'static str {
        match self {
            ChannelKind::Position(Axis::X) => "pos_x",
            ChannelKind::Position(Axis::Y) => "pos_y",
            ChannelKind::Position(Axis::Z) => "pos_z",
            ChannelKind::Rotation(Axis::X) => "rot_x",
            ChannelKind::Rotation(Axis::Y) => "rot_y",
            ChannelKind::Rotation(Axis::Z) => "rot_z",
        }
    }
}

/// One joint of a skeleton.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// The name as written in the file (`Hips`, `CC_Base_L_Thigh`, `mixamorig:Hips`).
    pub name: String,
    /// Index of the parent joint, `None` for a root.
    pub parent: Option<usize>,
    /// Offset from the parent joint, in the parent's frame (the BVH `OFFSET`).
    pub offset: Vector3<f64>,
    /// The channels this joint reads from each frame, in file order. The order of the rotation
    /// channels is the joint's rotation order.
    pub channels: Vec<ChannelKind>,
    /// Index of this joint's first channel within a frame.
    pub first_channel: usize,
    /// Offset of the joint's `End Site`, if it has one.
    pub end_site: Option<Vector3<f64>>,
}

impl Joint {
    /// Indices into a frame of this joint's channels.
    pub fn channel_range(&self) -> std::ops::Range<usize> {
        self.first_channel..self.first_channel + self.channels.len()
    }

    /// Whether the joint has any position channel.
    pub fn has_position_channels(&self) -> bool {
        self.channels
            .iter()
            .any(|c| matches!(c, ChannelKind::Position(_)))
    }

    /// `(axis, frame index)` of each rotation channel, in listed order.
    pub fn rotation_channels(&self) -> Vec<(Axis, usize)> {
        self.channels
            .iter()
            .enumerate()
            .filter_map(|(i, c)| match c {
                ChannelKind::Rotation(axis) => Some((*axis, self.first_channel + i)),
                ChannelKind::Position(_) => None,
            })
            .collect()
    }

    /// The rotation axes in the order they are listed, e.g. `[Z, X, Y]` for Bandai joints.
    /// BVH rotations are intrinsic: the local rotation is `R(a0) · R(a1) · R(a2)`.
    pub fn rotation_order(&self) -> Vec<Axis> {
        self.channels
            .iter()
            .filter_map(|c| match c {
                ChannelKind::Rotation(axis) => Some(*axis),
                ChannelKind::Position(_) => None,
            })
            .collect()
    }
}

/// A skeleton: joints in pre-order (a parent always precedes its children).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Skeleton {
    joints: Vec<Joint>,
    channel_count: usize,
}

/// Why a list of joints is not a valid skeleton.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SkeletonError {
    /// A joint names a parent that does not come before it.
    #[error("joint {index} ({name}) has parent {parent}, which does not precede it")]
    ParentOrder {
        /// Index of the joint.
        index: usize,
        /// Name of the joint.
        name: String,
        /// The parent index it names.
        parent: usize,
    },
    /// A joint's `first_channel` does not follow the previous joint's channels.
    #[error("joint {index} ({name}) starts at channel {found}, expected {expected}")]
    ChannelLayout {
        /// Index of the joint.
        index: usize,
        /// Name of the joint.
        name: String,
        /// The joint's `first_channel`.
        found: usize,
        /// Where its channels should start.
        expected: usize,
    },
    /// A joint lists the same channel twice.
    #[error("joint {index} ({name}) lists channel {channel} twice")]
    DuplicateChannel {
        /// Index of the joint.
        index: usize,
        /// Name of the joint.
        name: String,
        /// The repeated channel.
        channel: &'static str,
    },
    /// An offset is NaN or infinite.
    #[error("joint {index} ({name}) has a non-finite offset")]
    NonFiniteOffset {
        /// Index of the joint.
        index: usize,
        /// Name of the joint.
        name: String,
    },
}

impl Skeleton {
    /// Builds a skeleton, checking that parents precede children, that channels are laid out
    /// joint after joint with no gap, that no joint repeats a channel and that offsets are finite.
    pub fn new(joints: Vec<Joint>) -> Result<Skeleton, SkeletonError> {
        let mut expected = 0;
        for (index, joint) in joints.iter().enumerate() {
            let name = || joint.name.clone();
            if let Some(parent) = joint.parent
                && parent >= index
            {
                return Err(SkeletonError::ParentOrder {
                    index,
                    name: name(),
                    parent,
                });
            }
            if joint.first_channel != expected {
                return Err(SkeletonError::ChannelLayout {
                    index,
                    name: name(),
                    found: joint.first_channel,
                    expected,
                });
            }
            for (i, channel) in joint.channels.iter().enumerate() {
                if joint.channels[..i].contains(channel) {
                    return Err(SkeletonError::DuplicateChannel {
                        index,
                        name: name(),
                        channel: channel.bvh_name(),
                    });
                }
            }
            let finite = |v: &Vector3<f64>| v.iter().all(|x| x.is_finite());
            if !finite(&joint.offset) || !joint.end_site.as_ref().is_none_or(finite) {
                return Err(SkeletonError::NonFiniteOffset {
                    index,
                    name: name(),
                });
            }
            expected += joint.channels.len();
        }
        Ok(Skeleton {
            joints,
            channel_count: expected,
        })
    }

    /// The joints, in pre-order.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// Number of joints (end sites are not joints).
    pub fn len(&self) -> usize {
        self.joints.len()
    }

    /// Whether the skeleton has no joints.
    pub fn is_empty(&self) -> bool {
        self.joints.is_empty()
    }

    /// Whether `other` has the same joints (names, parents) and channels in the same order:
    /// frames of one fit the other, whatever the offsets (performers differ in those).
    pub fn same_layout(&self, other: &Skeleton) -> bool {
        self.channel_count == other.channel_count
            && self.joints.len() == other.joints.len()
            && self
                .joints
                .iter()
                .zip(&other.joints)
                .all(|(a, b)| a.name == b.name && a.parent == b.parent && a.channels == b.channels)
    }

    /// The frame indices of the rotation channels of `joints`, joint by joint in channel order.
    pub fn rotation_channels_of(&self, joints: &[usize]) -> Vec<usize> {
        joints
            .iter()
            .flat_map(|&j| {
                self.joints[j]
                    .rotation_channels()
                    .into_iter()
                    .map(|(_, c)| c)
            })
            .collect()
    }

    /// Number of values in one frame.
    pub fn channel_count(&self) -> usize {
        self.channel_count
    }

    /// The kind of every channel of a frame, in frame order.
    pub fn channel_kinds(&self) -> impl Iterator<Item = ChannelKind> + '_ {
        self.joints.iter().flat_map(|j| j.channels.iter().copied())
    }

    /// Number of joints with an `End Site`.
    pub fn end_site_count(&self) -> usize {
        self.joints.iter().filter(|j| j.end_site.is_some()).count()
    }

    /// Index of the first joint with this exact name.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// The children of a joint, in order.
    pub fn children(&self, index: usize) -> impl Iterator<Item = usize> + '_ {
        self.joints
            .iter()
            .enumerate()
            .skip(index + 1)
            .filter(move |(_, j)| j.parent == Some(index))
            .map(|(i, _)| i)
    }

    /// Depth of a joint: 0 for a root.
    pub fn depth(&self, index: usize) -> usize {
        let mut depth = 0;
        let mut cursor = self.joints[index].parent;
        while let Some(parent) = cursor {
            depth += 1;
            cursor = self.joints[parent].parent;
        }
        depth
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn joint(name: &str, parent: Option<usize>, first: usize, n: usize) -> Joint {
        Joint {
            name: name.into(),
            parent,
            offset: Vector3::zeros(),
            channels: ChannelKind::ALL[..n].to_vec(),
            first_channel: first,
            end_site: None,
        }
    }

    #[test]
    fn channel_names_parse_in_any_case() {
        assert_eq!(
            ChannelKind::from_bvh_name("zROTATION"),
            Some(ChannelKind::Rotation(Axis::Z))
        );
        assert_eq!(ChannelKind::from_bvh_name("Wrotation"), None);
        for kind in ChannelKind::ALL {
            assert_eq!(ChannelKind::from_bvh_name(kind.bvh_name()), Some(kind));
        }
    }

    #[test]
    fn new_rejects_bad_layouts() {
        let ok = Skeleton::new(vec![joint("a", None, 0, 6), joint("b", Some(0), 6, 3)]).unwrap();
        assert_eq!(ok.channel_count(), 9);
        assert_eq!(ok.children(0).collect::<Vec<_>>(), vec![1]);
        assert_eq!(ok.depth(1), 1);
        assert!(matches!(
            Skeleton::new(vec![joint("a", Some(0), 0, 6)]),
            Err(SkeletonError::ParentOrder { .. })
        ));
        assert!(matches!(
            Skeleton::new(vec![joint("a", None, 0, 6), joint("b", Some(0), 5, 3)]),
            Err(SkeletonError::ChannelLayout { expected: 6, .. })
        ));
        let mut dup = joint("a", None, 0, 2);
        dup.channels[1] = dup.channels[0];
        assert!(matches!(
            Skeleton::new(vec![dup]),
            Err(SkeletonError::DuplicateChannel { .. })
        ));
        let mut nan = joint("a", None, 0, 0);
        nan.offset.x = f64::NAN;
        assert!(matches!(
            Skeleton::new(vec![nan]),
            Err(SkeletonError::NonFiniteOffset { .. })
        ));
    }
}
