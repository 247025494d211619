//! Frames of a performer's skeleton from Vicon Tracker packets ([`crate::codec::vicon`]): each
//! mapped object gives its joint's global rotation (and position, for joints with position
//! channels), turned into the joint's local channels through the joints above it.

use std::collections::BTreeMap;

use nalgebra::{Matrix3, Vector3};

use crate::codec::vicon::{ViconObject, ViconPacket};
use crate::skeleton::canonical::{CanonicalJoint, CanonicalMaps};
use crate::skeleton::euler::from_matrix;
use crate::skeleton::kinematics::{ForwardKinematics, axis_rotation};
use crate::skeleton::{Axis, ChannelKind, Skeleton};

/// The rotation of a Vicon object: intrinsic X, then Y, then Z, by `rotation_rad`.
pub fn rotation(o: &ViconObject<'_>) -> Matrix3<f64> {
    let [x, y, z] = o.rotation_rad.map(f64::to_degrees);
    axis_rotation(Axis::X, x) * axis_rotation(Axis::Y, y) * axis_rotation(Axis::Z, z)
}

/// One mapped object: its name, its joint, the joint's rotation axes and channels, and its
/// position channels as (axis index, channel).
type Mapped = (String, usize, Vec<Axis>, Vec<usize>, Vec<(usize, usize)>);

/// Builds frames of a skeleton from packets: each mapped object gives its joint's global rotation
/// (and position, for joints with position channels), turned into the joint's local channels
/// through the joints above it; joints without an object keep their rest pose (rotations 0,
/// position channels at their offsets).
#[derive(Debug, Clone)]
pub struct ViconMapper {
    fk: ForwardKinematics,
    /// The mapped objects, parents first.
    objects: Vec<Mapped>,
    parents: Vec<Option<usize>>,
    units_per_mm: f64,
    rest: Vec<f64>,
}

impl ViconMapper {
    /// A mapper for `skeleton`; `objects` maps object names to joint names or canonical joint
    /// names (`hips`, resolved through `maps`; for a marker skeleton, its markers). Empty: every
    /// object named like a joint is that joint. Errors name joints the skeleton lacks.
    pub fn new(
        skeleton: &Skeleton,
        objects: &BTreeMap<String, String>,
        units_per_mm: f64,
        maps: &CanonicalMaps,
    ) -> Result<ViconMapper, String> {
        let joints = skeleton.joints();
        let map = maps.resolve(skeleton).ok();
        let index = |name: &str| {
            joints.iter().position(|j| j.name == name).or_else(|| {
                let canonical = CanonicalJoint::from_name(name)?;
                map.as_ref()?.get(canonical)
            })
        };
        let pairs: Vec<(String, usize)> = if objects.is_empty() {
            joints
                .iter()
                .enumerate()
                .map(|(i, j)| (j.name.clone(), i))
                .collect()
        } else {
            let mut out = Vec::new();
            for (object, joint) in objects {
                let i = index(joint)
                    .ok_or_else(|| format!("vicon.objects: no joint {joint:?} in the skeleton"))?;
                out.push((object.clone(), i));
            }
            out
        };
        let mut mapped: Vec<_> = pairs
            .into_iter()
            .map(|(object, i)| {
                let j = &joints[i];
                let (axes, channels): (Vec<Axis>, Vec<usize>) =
                    j.rotation_channels().into_iter().unzip();
                let positions = j
                    .channels
                    .iter()
                    .enumerate()
                    .filter_map(|(k, c)| match c {
                        ChannelKind::Position(a) => Some((a.index(), j.first_channel + k)),
                        ChannelKind::Rotation(_) => None,
                    })
                    .collect();
                (object, i, axes, channels, positions)
            })
            .collect();
        mapped.sort_by_key(|m| m.1);
        let mut rest = vec![0.0; skeleton.channel_count()];
        for j in joints {
            for (k, c) in j.channels.iter().enumerate() {
                if let ChannelKind::Position(a) = c {
                    rest[j.first_channel + k] = j.offset[a.index()];
                }
            }
        }
        Ok(ViconMapper {
            fk: ForwardKinematics::new(skeleton),
            objects: mapped,
            parents: joints.iter().map(|j| j.parent).collect(),
            units_per_mm,
            rest,
        })
    }

    /// The frame for `packet` into `out`; returns how many mapped objects it held.
    pub fn frame(&self, packet: &ViconPacket, out: &mut Vec<f64>) -> usize {
        out.clear();
        out.extend_from_slice(&self.rest);
        let mut found = 0;
        for (name, joint, axes, channels, positions) in &self.objects {
            let Some(o) = packet.objects().find(|o| o.name == name.as_bytes()) else {
                continue;
            };
            found += 1;
            let (parent_rotation, parent_position) = match self.parents[*joint] {
                Some(p) => self.fk.solve_joint(out, p),
                None => (Matrix3::identity(), Vector3::zeros()),
            };
            let local = parent_rotation.transpose() * rotation(&o);
            let angles = from_matrix(axes, &local);
            for (k, &c) in channels.iter().enumerate() {
                out[c] = angles[k];
            }
            if !positions.is_empty() {
                let world = Vector3::from(o.translation_mm) * self.units_per_mm;
                let t = parent_rotation.transpose() * (world - parent_position);
                for &(axis, c) in positions {
                    out[c] = t[axis];
                }
            }
        }
        found
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::codec::vicon::{decode, encode};

    #[test]
    fn a_skeleton_sent_as_objects_comes_back_as_the_same_pose() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let clip =
            crate::clip::Clip::read(root.join("replay/bandai/dataset-2_walk_masculine_002.bvh.gz"))
                .unwrap();
        let fk = ForwardKinematics::new(&clip.skeleton);
        let (mut a, mut b) = (fk.new_pose(), fk.new_pose());
        let maps = CanonicalMaps::builtin();
        let mapper = ViconMapper::new(&clip.skeleton, &BTreeMap::new(), 0.1, &maps).unwrap();
        // Canonical names resolve through the skeleton's map.
        let mut canonical = BTreeMap::new();
        canonical.insert("Pelvis".to_string(), "hips".to_string());
        let by_part = ViconMapper::new(&clip.skeleton, &canonical, 0.1, &maps).unwrap();
        assert_eq!(
            by_part.objects[0].1, 1,
            "hips is joint 1 (under joint_Root)"
        );
        let mut frame = Vec::new();
        for t in [0, 50, 120] {
            let original = clip.motion.frame(t);
            fk.solve(original, &mut a);
            let objects = clip
                .skeleton
                .joints()
                .iter()
                .enumerate()
                .map(|(i, j)| {
                    // Global rotation as intrinsic XYZ angles, position in mm.
                    let angles = from_matrix(&[Axis::X, Axis::Y, Axis::Z], &a.rotations[i]);
                    ViconObject {
                        id: i as u8,
                        name: j.name.as_bytes(),
                        translation_mm: (a.positions[i] * 10.0).into(),
                        rotation_rad: angles.map(f64::to_radians),
                    }
                })
                .collect::<Vec<_>>();
            let bytes = encode(t as u32, &objects);
            let packet = decode(&bytes).unwrap();
            assert_eq!(
                mapper.frame(&packet, &mut frame),
                clip.skeleton.joints().len()
            );
            fk.solve(&frame, &mut b);
            for (p, q) in a.positions.iter().zip(&b.positions) {
                assert!((p - q).norm() < 1e-6, "frame {t}: {p} vs {q}");
            }
        }
        // Unknown joints are an error.
        let mut bad = BTreeMap::new();
        bad.insert("Pelvis".to_string(), "NoSuchJoint".to_string());
        assert!(ViconMapper::new(&clip.skeleton, &bad, 0.1, &maps).is_err());
    }
}
