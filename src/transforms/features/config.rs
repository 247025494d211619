//! The feature settings ([`FeatureConfig`]) and what describes a feature column; the module
//! above says what each kind computes.

use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::skeleton::canonical::CanonicalJoint;

/// Which features to compute.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FeatureKind {
    /// Euler-angle and hip-position velocities (thesis eq. 3.6–3.10).
    #[default]
    Thesis,
    /// Angular velocity vectors from consecutive rotations.
    Rotvec,
    /// Body-frame joint positions relative to the hips, scaled by leg length, and velocities.
    Position,
    /// The position kind's velocities alone: no positions, which carry where each rig puts
    /// its root and hip joints.
    Velocity,
}

impl FeatureKind {
    /// The name in a config (`thesis`).
    pub fn name(self) -> &'static str {
        match self {
            FeatureKind::Thesis => "thesis",
            FeatureKind::Rotvec => "rotvec",
            FeatureKind::Position => "position",
            FeatureKind::Velocity => "velocity",
        }
    }

    /// Whether the features come from joint positions (forward kinematics, leg lengths).
    pub fn is_positional(self) -> bool {
        matches!(self, FeatureKind::Position | FeatureKind::Velocity)
    }
}

impl FromStr for FeatureKind {
    type Err = String;

    fn from_str(s: &str) -> Result<FeatureKind, String> {
        match s {
            "thesis" => Ok(FeatureKind::Thesis),
            "rotvec" => Ok(FeatureKind::Rotvec),
            "position" => Ok(FeatureKind::Position),
            "velocity" => Ok(FeatureKind::Velocity),
            _ => Err(format!(
                "features {s:?} is not thesis, rotvec, position or velocity"
            )),
        }
    }
}

/// Which canonical joints the features cover.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JointSelection {
    /// Hips, both upper legs, lower legs and feet (the thesis's 7).
    #[default]
    Lower7,
    /// Every canonical joint the skeleton's map names.
    All,
    /// These joints, in this order.
    List(Vec<CanonicalJoint>),
}

impl FromStr for JointSelection {
    type Err = String;

    /// `lower7`, `all`, or a comma-separated list of canonical names (`hips,left_foot`).
    fn from_str(s: &str) -> Result<JointSelection, String> {
        match s {
            "lower7" => Ok(JointSelection::Lower7),
            "all" => Ok(JointSelection::All),
            list => list
                .split(',')
                .map(|name| {
                    CanonicalJoint::from_name(name.trim())
                        .ok_or_else(|| format!("{name:?} is not a canonical joint name"))
                })
                .collect::<Result<Vec<_>, _>>()
                .map(JointSelection::List),
        }
    }
}

/// Feature settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeatureConfig {
    /// Which features.
    #[serde(default)]
    pub kind: FeatureKind,
    /// Over which joints.
    #[serde(default)]
    pub joints: JointSelection,
    /// Add `root.speed` and `root.vel_up`.
    #[serde(default = "yes")]
    pub root: bool,
    /// Add `body.mean_speed` and `body.net_velocity`.
    #[serde(default = "yes")]
    pub body: bool,
    /// Where the hips' thesis features are measured (thesis kind only).
    #[serde(default)]
    pub heading: HeadingFrame,
}

/// The frame of the hips' rotation and position velocities in thesis features.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HeadingFrame {
    /// World axes, as recorded (the thesis): the numbers change with the walking direction.
    #[default]
    World,
    /// The hips' own heading frame: the hips' rotation with its turn about the vertical taken
    /// out, and the hips' velocity turned back by the same heading, plus the turning rate
    /// `hips.vel_heading`. The same numbers whichever way the performer faces.
    Hips,
}

impl FromStr for HeadingFrame {
    type Err = String;

    fn from_str(s: &str) -> Result<HeadingFrame, String> {
        match s {
            "world" => Ok(HeadingFrame::World),
            "hips" => Ok(HeadingFrame::Hips),
            _ => Err(format!("heading {s:?} is not world or hips")),
        }
    }
}

fn yes() -> bool {
    true
}

impl Default for FeatureConfig {
    fn default() -> Self {
        FeatureConfig {
            kind: FeatureKind::default(),
            joints: JointSelection::default(),
            root: true,
            body: true,
            heading: HeadingFrame::World,
        }
    }
}

/// What a feature column measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Unit {
    /// Degrees per second.
    DegPerSec,
    /// Centimetres per second.
    CmPerSec,
    /// Leg lengths.
    LegLengths,
    /// Leg lengths per second.
    LegLengthsPerSec,
}

impl Unit {
    /// The unit's symbol (`deg/s`).
    pub fn symbol(self) -> &'static str {
        match self {
            Unit::DegPerSec => "deg/s",
            Unit::CmPerSec => "cm/s",
            Unit::LegLengths => "leg",
            Unit::LegLengthsPerSec => "leg/s",
        }
    }

    /// Whether the unit is angular (quantised with the angular step).
    pub fn is_angular(self) -> bool {
        matches!(self, Unit::DegPerSec)
    }
}

/// One output column.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Column {
    /// `joint.quantity`, e.g. `hips.vel_zrot`.
    pub name: String,
    /// Its unit.
    pub unit: Unit,
}

/// Why features cannot be built for a skeleton.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FeatureError {
    /// The skeleton's canonical map lacks joints the features need.
    #[error("the skeleton's canonical map lacks {}", .0.iter().map(|j| j.name()).collect::<Vec<_>>().join(", "))]
    MissingJoints(Vec<CanonicalJoint>),
    /// The frame rate is not a positive finite number.
    #[error("frame rate must be positive, got {0}")]
    Rate(f64),
}
