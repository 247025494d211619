//! Canonical joints: the body parts motif reasons about, whatever a skeleton calls them.
//!
//! Models and features name joints canonically (`hips`, `left_upper_leg`, …) so a model trained
//! on one skeleton can read another. A [`CanonicalMapsConfig`] (built in from
//! `config/skeletons.toml`, extendable by the user) lists, per known skeleton, which joint
//! name plays each part; [`CanonicalMaps::resolve`] picks the map that fits a skeleton, and
//! when none does, finds the parts from the skeleton's shape ([`super::automap`]).

use std::collections::BTreeMap;

use serde::Deserialize;

pub use super::parts::{CanonicalJoint, UpAxis};

use super::Skeleton;
use super::automap::{AutoMap, automap_with};
use crate::config::{self, ConfigError};
use crate::frame::Motion;

/// The built-in maps (Bandai, CMU 31-joint / Xia, Character Creator).
pub const BUILTIN_SKELETONS_TOML: &str = include_str!("../../config/skeletons.toml");

/// One skeleton's map, as written in a config file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CanonicalMapConfig {
    /// A short name for the skeleton (`bandai`), shown by `motif inspect`.
    pub name: String,
    /// What the skeleton is.
    #[serde(default)]
    pub description: String,
    /// Centimetres per unit of the skeleton's offsets and positions (1 for cm; CMU's
    /// `inch / 0.45` units are 5.644). Features in cm/s use it.
    #[serde(default = "one")]
    pub length_unit_cm: f64,
    /// The world's up axis after forward kinematics (`y` for all the built-in skeletons).
    #[serde(default)]
    pub up: UpAxis,
    /// Canonical joint → the joint's name in this skeleton.
    pub joints: BTreeMap<CanonicalJoint, String>,
}

fn one() -> f64 {
    1.0
}

/// A list of maps, as written in `config/skeletons.toml` (`[[map]]` tables).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CanonicalMapsConfig {
    /// The maps, tried in order.
    #[serde(rename = "map")]
    pub maps: Vec<CanonicalMapConfig>,
}

impl CanonicalMapsConfig {
    /// The built-in maps from `config/skeletons.toml`.
    pub fn builtin() -> CanonicalMapsConfig {
        // The embedded file is checked by this module's tests, so failing here is a build bug.
        config::from_toml(BUILTIN_SKELETONS_TOML, "built-in skeletons.toml")
            .expect("the embedded config/skeletons.toml is valid")
    }

    /// These maps, then the built-in ones (so a user file overrides or extends them).
    pub fn before_builtin(mut self) -> CanonicalMapsConfig {
        self.maps.extend(CanonicalMapsConfig::builtin().maps);
        self
    }

    /// Every problem in the maps: empty or repeated map names, empty joint names, one joint
    /// name given to two canonical parts.
    pub fn validate(&self, origin: &str) -> Result<(), ConfigError> {
        let mut problems = Vec::new();
        for (i, map) in self.maps.iter().enumerate() {
            let label = format!("map {} ({:?})", i + 1, map.name);
            if map.name.trim().is_empty() {
                problems.push(format!("{label}: name is empty"));
            }
            if self.maps[..i].iter().any(|m| m.name == map.name) {
                problems.push(format!("{label}: the name is used by an earlier map"));
            }
            if map.joints.is_empty() {
                problems.push(format!("{label}: names no joints"));
            }
            if !(map.length_unit_cm > 0.0 && map.length_unit_cm.is_finite()) {
                problems.push(format!("{label}: length_unit_cm must be a positive number"));
            }
            let mut seen: BTreeMap<&str, CanonicalJoint> = BTreeMap::new();
            for (canonical, joint) in &map.joints {
                if joint.trim().is_empty() {
                    problems.push(format!(
                        "{label}: {} has an empty joint name",
                        canonical.name()
                    ));
                } else if let Some(other) = seen.insert(joint, *canonical) {
                    problems.push(format!(
                        "{label}: joint {joint:?} is given to both {} and {}",
                        other.name(),
                        canonical.name()
                    ));
                }
            }
        }
        config::problems_to_result(origin, problems)
    }

    /// Validates and builds the runtime maps.
    pub fn build(self, origin: &str) -> Result<CanonicalMaps, ConfigError> {
        self.validate(origin)?;
        Ok(CanonicalMaps { maps: self.maps })
    }
}

/// Validated maps, ready to resolve skeletons.
#[derive(Debug, Clone)]
pub struct CanonicalMaps {
    maps: Vec<CanonicalMapConfig>,
}

/// No map fits a skeleton, and its shape does not give a body either.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "no canonical joint map fits this skeleton (closest is {closest:?}, which needs {}), and \
     its shape does not give one: {shape}; write a map (see config/skeletons.toml)",
    missing.join(", ")
)]
pub struct UnknownSkeleton {
    /// The map that matched the most joint names.
    pub closest: String,
    /// The joint names it needs that the skeleton lacks.
    pub missing: Vec<String>,
    /// Why the automatic mapping failed.
    pub shape: super::automap::AutoMapError,
}

impl CanonicalMaps {
    /// The built-in maps.
    pub fn builtin() -> CanonicalMaps {
        CanonicalMaps {
            maps: CanonicalMapsConfig::builtin().maps,
        }
    }

    /// The map that fits `skeleton`: every joint it names exists; the most joints wins. When
    /// none fits, the parts are found from the skeleton's shape, with directions from its rest
    /// pose (see [`Self::resolve_with`] when frames are at hand).
    pub fn resolve(&self, skeleton: &Skeleton) -> Result<CanonicalMap, UnknownSkeleton> {
        self.resolve_with(skeleton, None)
    }

    /// [`Self::resolve`], taking the directions of a shape-found map from `motion`'s frames
    /// where its rest pose is not a standing body ([`automap_with`]).
    pub fn resolve_with(
        &self,
        skeleton: &Skeleton,
        motion: Option<&Motion>,
    ) -> Result<CanonicalMap, UnknownSkeleton> {
        let mut best: Option<(&CanonicalMapConfig, usize)> = None;
        let mut closest: Option<(&CanonicalMapConfig, Vec<String>)> = None;
        for map in &self.maps {
            let missing: Vec<String> = map
                .joints
                .values()
                .filter(|name| skeleton.find(name).is_none())
                .cloned()
                .collect();
            if missing.is_empty() {
                if best.is_none_or(|(_, n)| map.joints.len() > n) {
                    best = Some((map, map.joints.len()));
                }
            } else if closest
                .as_ref()
                .is_none_or(|(_, m)| missing.len() < m.len())
            {
                closest = Some((map, missing));
            }
        }
        if let Some((map, _)) = best {
            let mut indices = [None; CanonicalJoint::ALL.len()];
            for (canonical, name) in &map.joints {
                indices[canonical.index()] = skeleton.find(name);
            }
            return Ok(CanonicalMap {
                name: map.name.clone(),
                length_unit_cm: map.length_unit_cm,
                up: map.up,
                indices,
                found: Found::Named,
            });
        }
        match automap_with(skeleton, motion) {
            Ok(auto) => Ok(CanonicalMap {
                name: AUTO.into(),
                length_unit_cm: auto.length_unit_cm,
                up: auto.up,
                indices: auto.joints,
                found: Found::Shape(Box::new(auto)),
            }),
            Err(shape) => {
                let (map, missing) = closest.map_or((String::new(), Vec::new()), |(m, missing)| {
                    (m.name.clone(), missing)
                });
                Err(UnknownSkeleton {
                    closest: map,
                    missing,
                    shape,
                })
            }
        }
    }
}

/// The name of a map found from the skeleton's shape.
pub const AUTO: &str = "auto";

/// How a [`CanonicalMap`] was made.
#[derive(Debug, Clone, PartialEq)]
pub enum Found {
    /// From a map's joint names.
    Named,
    /// From the skeleton's shape, when no map fits ([`automap`]).
    Shape(Box<AutoMap>),
}

/// Where each canonical joint is in one skeleton.
#[derive(Debug, Clone, PartialEq)]
pub struct CanonicalMap {
    /// The name of the map that was applied (`bandai`, `cmu`, `character-creator`), or
    /// [`AUTO`] when it was found from the skeleton's shape.
    pub name: String,
    /// Centimetres per length unit of the skeleton.
    pub length_unit_cm: f64,
    /// The world's up axis.
    pub up: UpAxis,
    indices: [Option<usize>; CanonicalJoint::ALL.len()],
    /// How it was made.
    pub found: Found,
}

impl CanonicalMap {
    /// A map from explicit indices (for skeletons motif builds itself, such as marker sets).
    pub fn from_indices(
        name: &str,
        length_unit_cm: f64,
        up: UpAxis,
        indices: [Option<usize>; CanonicalJoint::ALL.len()],
    ) -> CanonicalMap {
        CanonicalMap {
            name: name.into(),
            length_unit_cm,
            up,
            indices,
            found: Found::Named,
        }
    }

    /// How `joint` was found: `named in map <name>`, the shape rule, or `None` when unmapped.
    pub fn how(&self, joint: CanonicalJoint) -> Option<String> {
        self.get(joint)?;
        match &self.found {
            Found::Named => Some(format!("named in map {}", self.name)),
            Found::Shape(auto) => auto.found[joint.index()].map(str::to_string),
        }
    }

    /// The skeleton joint index that plays `joint`, if the map names it.
    pub fn get(&self, joint: CanonicalJoint) -> Option<usize> {
        self.indices[joint.index()]
    }

    /// The joint indices for a set of canonical joints, or the canonical joints the map lacks.
    pub fn indices(&self, set: &[CanonicalJoint]) -> Result<Vec<usize>, Vec<CanonicalJoint>> {
        let missing: Vec<_> = set
            .iter()
            .copied()
            .filter(|j| self.get(*j).is_none())
            .collect();
        if missing.is_empty() {
            Ok(set.iter().filter_map(|j| self.get(*j)).collect())
        } else {
            Err(missing)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::Joint;
    use nalgebra::Vector3;

    fn skeleton(names: &[&str]) -> Skeleton {
        let joints = names
            .iter()
            .enumerate()
            .map(|(i, name)| Joint {
                name: name.to_string(),
                parent: i.checked_sub(1),
                offset: Vector3::zeros(),
                channels: vec![],
                first_channel: 0,
                end_site: None,
            })
            .collect();
        Skeleton::new(joints).unwrap()
    }

    #[test]
    fn builtin_file_is_valid_and_names_every_joint_for_each_skeleton() {
        let config = CanonicalMapsConfig::builtin();
        config.validate("built-in").unwrap();
        for map in &config.maps {
            assert_eq!(map.joints.len(), CanonicalJoint::ALL.len(), "{}", map.name);
        }
        for joint in CanonicalJoint::ALL {
            assert_eq!(CanonicalJoint::from_name(joint.name()), Some(joint));
        }
    }

    #[test]
    fn resolve_picks_the_fitting_map_and_reports_the_closest_otherwise() {
        let maps = CanonicalMaps::builtin();
        let bandai = CanonicalMapsConfig::builtin().maps[0].clone();
        let mut names: Vec<&str> = vec!["joint_Root"];
        names.extend(bandai.joints.values().map(String::as_str));
        let map = maps.resolve(&skeleton(&names)).unwrap();
        assert_eq!(map.name, "bandai");
        assert_eq!(
            map.get(CanonicalJoint::Hips),
            Some(1 + names[1..].iter().position(|n| *n == "Hips").unwrap())
        );
        assert_eq!(map.indices(&CanonicalJoint::LOWER7).unwrap().len(), 7);

        let err = maps
            .resolve(&skeleton(&names[..names.len() - 1]))
            .unwrap_err();
        assert_eq!(err.closest, "bandai");
        assert_eq!(err.missing.len(), 1);
    }

    #[test]
    fn validate_collects_every_problem_and_unknown_keys_fail() {
        let text = r#"
            [[map]]
            name = ""
            [map.joints]
            hips = "A"
            spine = "A"
            [[map]]
            name = ""
            [map.joints]
            head = " "
        "#;
        let config: CanonicalMapsConfig = config::from_toml(text, "t").unwrap();
        let ConfigError::Invalid { problems, .. } = config.validate("t").unwrap_err() else {
            panic!("expected Invalid");
        };
        assert_eq!(problems.len(), 5, "{problems:?}");

        let unknown = "[[map]]\nname = \"x\"\ncolour = 1\n[map.joints]\nhips = \"H\"\n";
        assert!(config::from_toml::<CanonicalMapsConfig>(unknown, "t").is_err());
        let bad_joint = "[[map]]\nname = \"x\"\n[map.joints]\nbelly = \"H\"\n";
        assert!(config::from_toml::<CanonicalMapsConfig>(bad_joint, "t").is_err());
    }
}
