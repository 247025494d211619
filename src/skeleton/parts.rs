//! The canonical body parts and the up axis: the vocabulary of [`super::canonical`] maps and of
//! [`super::automap`].

use serde::{Deserialize, Serialize};

/// A body part with the same meaning on every skeleton.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[allow(missing_docs)]
pub enum CanonicalJoint {
    Hips,
    Spine,
    Chest,
    Neck,
    Head,
    LeftShoulder,
    LeftUpperArm,
    LeftLowerArm,
    LeftHand,
    RightShoulder,
    RightUpperArm,
    RightLowerArm,
    RightHand,
    LeftUpperLeg,
    LeftLowerLeg,
    LeftFoot,
    LeftToe,
    RightUpperLeg,
    RightLowerLeg,
    RightFoot,
    RightToe,
}

impl CanonicalJoint {
    /// Every canonical joint, in a fixed order (torso, left arm, right arm, left leg, right leg).
    pub const ALL: [CanonicalJoint; 21] = {
        use CanonicalJoint::*;
        [
            Hips,
            Spine,
            Chest,
            Neck,
            Head,
            LeftShoulder,
            LeftUpperArm,
            LeftLowerArm,
            LeftHand,
            RightShoulder,
            RightUpperArm,
            RightLowerArm,
            RightHand,
            LeftUpperLeg,
            LeftLowerLeg,
            LeftFoot,
            LeftToe,
            RightUpperLeg,
            RightLowerLeg,
            RightFoot,
            RightToe,
        ]
    };

    /// The thesis's lower body: hips and both legs down to the feet (METHOD.md §1).
    pub const LOWER7: [CanonicalJoint; 7] = {
        use CanonicalJoint::*;
        [
            Hips,
            LeftUpperLeg,
            LeftLowerLeg,
            LeftFoot,
            RightUpperLeg,
            RightLowerLeg,
            RightFoot,
        ]
    };

    /// Position of this joint in [`Self::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// The snake_case name used in config files and feature columns (`left_upper_leg`).
    pub fn name(self) -> &'static str {
        use CanonicalJoint::*;
        match self {
            Hips => "hips",
            Spine => "spine",
            Chest => "chest",
            Neck => "neck",
            Head => "head",
            LeftShoulder => "left_shoulder",
            LeftUpperArm => "left_upper_arm",
            LeftLowerArm => "left_lower_arm",
            LeftHand => "left_hand",
            RightShoulder => "right_shoulder",
            RightUpperArm => "right_upper_arm",
            RightLowerArm => "right_lower_arm",
            RightHand => "right_hand",
            LeftUpperLeg => "left_upper_leg",
            LeftLowerLeg => "left_lower_leg",
            LeftFoot => "left_foot",
            LeftToe => "left_toe",
            RightUpperLeg => "right_upper_leg",
            RightLowerLeg => "right_lower_leg",
            RightFoot => "right_foot",
            RightToe => "right_toe",
        }
    }

    /// Parses a canonical name (`hips`, `left_foot`).
    pub fn from_name(name: &str) -> Option<CanonicalJoint> {
        CanonicalJoint::ALL.into_iter().find(|j| j.name() == name)
    }
}

/// The world axis that points up.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum UpAxis {
    /// +x is up.
    X,
    /// +y is up (the BVH convention).
    #[default]
    Y,
    /// +z is up.
    Z,
}

impl UpAxis {
    /// The axis.
    pub fn axis(self) -> super::Axis {
        match self {
            UpAxis::X => super::Axis::X,
            UpAxis::Y => super::Axis::Y,
            UpAxis::Z => super::Axis::Z,
        }
    }
}
