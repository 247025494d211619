//! Marker performers: `/motif/markers` frames carry one position per marker, each at a canonical
//! joint the config names. They run through the same pipeline as joint frames by way of a
//! skeleton made for them: a root with no channels and one joint per marker, named after its
//! canonical joint, whose three position channels are the marker's position (position channels
//! replace offsets, so forward kinematics gives the markers back). A model on position features
//! (`models/markers.motif`) then sees what it saw in training: canonical joint positions.

use std::collections::BTreeMap;

use nalgebra::Vector3;

use crate::config::ConfigError;
use crate::skeleton::canonical::{
    CanonicalJoint, CanonicalMapConfig, CanonicalMaps, CanonicalMapsConfig, UpAxis,
};
use crate::skeleton::{Axis, ChannelKind, Joint, Skeleton};

/// The joints position features need: the hips and both legs.
pub const REQUIRED: [CanonicalJoint; 7] = CanonicalJoint::LOWER7;

/// The skeleton of a marker performer with these markers, in this order (an error if a marker
/// is listed twice).
pub fn skeleton(markers: &[CanonicalJoint]) -> Result<Skeleton, String> {
    if let Some(problem) = problems(markers).into_iter().find(|p| p.contains("twice")) {
        return Err(problem);
    }
    let mut joints = vec![Joint {
        name: "markers".into(),
        parent: None,
        offset: Vector3::zeros(),
        channels: Vec::new(),
        first_channel: 0,
        end_site: None,
    }];
    for (i, m) in markers.iter().enumerate() {
        joints.push(Joint {
            name: m.name().into(),
            parent: Some(0),
            offset: Vector3::zeros(),
            channels: [Axis::X, Axis::Y, Axis::Z]
                .into_iter()
                .map(ChannelKind::Position)
                .collect(),
            first_channel: 3 * i,
            end_site: None,
        });
    }
    Skeleton::new(joints).map_err(|e| e.to_string())
}

/// Whether `skeleton` is a marker skeleton (as [`skeleton`] makes and recordings keep), whose
/// frames go out as `/motif/markers`.
pub fn is_marker_skeleton(skeleton: &Skeleton) -> bool {
    let joints = skeleton.joints();
    joints.len() > 1
        && joints[0].name == "markers"
        && joints[0].channels.is_empty()
        && joints[1..].iter().all(|j| {
            j.parent == Some(0)
                && CanonicalJoint::from_name(&j.name).is_some()
                && j.channels.len() == 3
                && j.channels
                    .iter()
                    .all(|c| matches!(c, ChannelKind::Position(_)))
        })
}

/// Canonical maps that resolve [`skeleton`]`(markers)` (then the built-in ones).
pub fn maps(markers: &[CanonicalJoint], up: UpAxis) -> Result<CanonicalMaps, ConfigError> {
    let joints: BTreeMap<CanonicalJoint, String> =
        markers.iter().map(|m| (*m, m.name().to_string())).collect();
    CanonicalMapsConfig {
        maps: vec![CanonicalMapConfig {
            name: "markers".into(),
            description: "marker positions at canonical joints (/motif/markers)".into(),
            length_unit_cm: 1.0,
            up,
            joints,
        }],
    }
    .before_builtin()
    .build("markers")
}

/// Problems with a marker list, for config validation.
pub fn problems(markers: &[CanonicalJoint]) -> Vec<String> {
    let mut out = Vec::new();
    let mut seen = std::collections::BTreeSet::new();
    for m in markers {
        if !seen.insert(*m) {
            out.push(format!("marker {} is listed twice", m.name()));
        }
    }
    let missing: Vec<&str> = REQUIRED
        .iter()
        .filter(|j| !markers.contains(j))
        .map(|j| j.name())
        .collect();
    if !missing.is_empty() {
        out.push(format!("markers must include {}", missing.join(", ")));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::kinematics::ForwardKinematics;

    #[test]
    fn a_marker_skeleton_gives_its_markers_back_and_resolves() {
        let markers = CanonicalJoint::LOWER7;
        let s = skeleton(&markers).unwrap();
        assert_eq!(s.channel_count(), 21);
        let frame: Vec<f64> = (0..21).map(|i| i as f64 * 1.5 - 4.0).collect();
        let fk = ForwardKinematics::new(&s);
        let mut pose = fk.new_pose();
        fk.solve(&frame, &mut pose);
        for i in 0..7 {
            let p = pose.positions[i + 1];
            assert_eq!(
                [p.x, p.y, p.z],
                [frame[3 * i], frame[3 * i + 1], frame[3 * i + 2]]
            );
        }
        let map = maps(&markers, UpAxis::Y).unwrap().resolve(&s).unwrap();
        assert_eq!(map.name, "markers");
        assert_eq!(map.get(CanonicalJoint::Hips), Some(1));
        assert!(problems(&markers).is_empty());
        assert!(is_marker_skeleton(&s));
        assert_eq!(problems(&markers[..3]).len(), 1);
        assert_eq!(problems(&[markers, markers].concat()).len(), 7);
        assert!(skeleton(&[markers, markers].concat()).is_err());
    }
}
