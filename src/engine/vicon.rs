//! The Vicon Tracker UDP object stream (what Tracker sends to port 51001), decoded by hand: it is
//! a small fixed binary layout with no published crate.
//!
//! Little-endian: `u32 frame_number`, `u8 items`, then per item `u8 id`, `u16 size` (bytes of the
//! item after this field, at least 72), `char[24] name` (NUL-padded), `f64` translation x, y, z
//! in mm and `f64` rotation x, y, z in rad; bytes of an item beyond 72 are skipped. Rotations
//! are taken as intrinsic X, then Y, then Z (Tracker's Euler XYZ).
//!
//! [`ViconMapper`] turns packets into frames of a performer's skeleton.

use std::collections::BTreeMap;

use nalgebra::{Matrix3, Vector3};

use crate::skeleton::canonical::{CanonicalJoint, CanonicalMaps};
use crate::skeleton::euler::from_matrix;
use crate::skeleton::kinematics::{ForwardKinematics, axis_rotation};
use crate::skeleton::{Axis, ChannelKind, Skeleton};

/// One tracked object.
#[derive(Debug, Clone, PartialEq)]
pub struct ViconObject {
    /// Item id.
    pub id: u8,
    /// Object name.
    pub name: String,
    /// Translation, mm.
    pub translation_mm: [f64; 3],
    /// Rotation, rad (x, y, z).
    pub rotation_rad: [f64; 3],
}

/// One packet.
#[derive(Debug, Clone, PartialEq)]
pub struct ViconPacket {
    /// Tracker's frame number.
    pub frame_number: u32,
    /// The objects in it.
    pub objects: Vec<ViconObject>,
}

/// Why a packet was rejected.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum ViconError {
    /// Shorter than its header or its items say.
    #[error("truncated packet")]
    Truncated,
    /// An item's size is below the 72 bytes of name, translation and rotation.
    #[error("item size {0} is below 72")]
    ItemSize(u16),
    /// Bytes left after the last item.
    #[error("{0} bytes after the last item")]
    Trailing(usize),
    /// A non-finite number.
    #[error("a non-finite translation or rotation")]
    NonFinite,
}

const ITEM_BODY: usize = 24 + 6 * 8;

/// Decodes one datagram.
pub fn decode(bytes: &[u8]) -> Result<ViconPacket, ViconError> {
    let take = |at: usize, n: usize| bytes.get(at..at + n).ok_or(ViconError::Truncated);
    let frame_number =
        u32::from_le_bytes(take(0, 4)?.try_into().map_err(|_| ViconError::Truncated)?);
    let items = take(4, 1)?[0];
    let mut at = 5;
    let mut objects = Vec::with_capacity(items as usize);
    for _ in 0..items {
        let id = take(at, 1)?[0];
        let size = u16::from_le_bytes([take(at + 1, 1)?[0], take(at + 2, 1)?[0]]);
        if (size as usize) < ITEM_BODY {
            return Err(ViconError::ItemSize(size));
        }
        let body = take(at + 3, size as usize)?;
        let name_bytes = &body[..24];
        let end = name_bytes.iter().position(|b| *b == 0).unwrap_or(24);
        let name = String::from_utf8_lossy(&name_bytes[..end]).into_owned();
        let f = |k: usize| {
            let s = 24 + 8 * k;
            f64::from_le_bytes(body[s..s + 8].try_into().unwrap_or([0; 8]))
        };
        let translation_mm = [f(0), f(1), f(2)];
        let rotation_rad = [f(3), f(4), f(5)];
        if translation_mm
            .iter()
            .chain(&rotation_rad)
            .any(|v| !v.is_finite())
        {
            return Err(ViconError::NonFinite);
        }
        objects.push(ViconObject {
            id,
            name,
            translation_mm,
            rotation_rad,
        });
        at += 3 + size as usize;
    }
    if at != bytes.len() {
        return Err(ViconError::Trailing(bytes.len() - at));
    }
    Ok(ViconPacket {
        frame_number,
        objects,
    })
}

/// Encodes a packet in the same layout (for simulators and tests).
pub fn encode(packet: &ViconPacket) -> Vec<u8> {
    let mut b = packet.frame_number.to_le_bytes().to_vec();
    b.push(packet.objects.len().min(255) as u8);
    for o in packet.objects.iter().take(255) {
        b.push(o.id);
        b.extend_from_slice(&(ITEM_BODY as u16).to_le_bytes());
        let mut name = [0u8; 24];
        let bytes = o.name.as_bytes();
        let n = bytes.len().min(24);
        name[..n].copy_from_slice(&bytes[..n]);
        b.extend_from_slice(&name);
        for v in o.translation_mm.iter().chain(&o.rotation_rad) {
            b.extend_from_slice(&v.to_le_bytes());
        }
    }
    b
}

/// The rotation of a Vicon object: intrinsic X, then Y, then Z, by `rotation_rad`.
pub fn rotation(o: &ViconObject) -> Matrix3<f64> {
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
            let Some(o) = packet.objects.iter().find(|o| &o.name == name) else {
                continue;
            };
            found += 1;
            let (parent_rotation, parent_position) = match self.parents[*joint] {
                Some(p) => self.fk.solve_joint(out, p),
                None => (Matrix3::identity(), Vector3::zeros()),
            };
            let local = parent_rotation.transpose() * rotation(o);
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

    /// A packet built byte by byte from the documented layout.
    fn packet(frame: u32, objects: &[(u8, &str, [f64; 6])], extra: usize) -> Vec<u8> {
        let mut b = frame.to_le_bytes().to_vec();
        b.push(objects.len() as u8);
        for (id, name, values) in objects {
            b.push(*id);
            b.extend_from_slice(&((ITEM_BODY + extra) as u16).to_le_bytes());
            let mut n = [0u8; 24];
            n[..name.len()].copy_from_slice(name.as_bytes());
            b.extend_from_slice(&n);
            for v in values {
                b.extend_from_slice(&v.to_le_bytes());
            }
            b.extend(std::iter::repeat_n(0xAB, extra));
        }
        b
    }

    #[test]
    fn packets_decode_from_their_byte_layout() {
        let bytes = packet(
            7_001,
            &[
                (0, "Hips", [10.0, 20.0, 930.5, 0.1, -0.2, 3.0]),
                (1, "LeftFoot", [1.0, 2.0, 3.0, 0.0, 0.0, 0.0]),
            ],
            0,
        );
        assert_eq!(bytes.len(), 5 + 2 * 75);
        let p = decode(&bytes).unwrap();
        assert_eq!(p.frame_number, 7_001);
        assert_eq!(p.objects.len(), 2);
        assert_eq!(p.objects[0].name, "Hips");
        assert_eq!(p.objects[0].translation_mm, [10.0, 20.0, 930.5]);
        assert_eq!(p.objects[0].rotation_rad, [0.1, -0.2, 3.0]);
        assert_eq!(
            (p.objects[1].id, p.objects[1].name.as_str()),
            (1, "LeftFoot")
        );
        // Larger items: the extra bytes are skipped.
        let p = decode(&packet(3, &[(4, "Wand", [0.0; 6])], 8)).unwrap();
        assert_eq!(p.objects[0].name, "Wand");
    }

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
                        name: j.name.clone(),
                        translation_mm: (a.positions[i] * 10.0).into(),
                        rotation_rad: angles.map(f64::to_radians),
                    }
                })
                .collect();
            let packet = decode(&encode(&ViconPacket {
                frame_number: t as u32,
                objects,
            }))
            .unwrap();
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

    #[test]
    fn malformed_packets_are_errors() {
        let good = packet(1, &[(0, "Hips", [0.0; 6])], 0);
        for cut in [0, 3, 4, 5, 40, good.len() - 1] {
            assert_eq!(
                decode(&good[..cut]),
                Err(ViconError::Truncated),
                "cut {cut}"
            );
        }
        let mut long = good.clone();
        long.push(0);
        assert_eq!(decode(&long), Err(ViconError::Trailing(1)));
        let mut small = good.clone();
        small[6..8].copy_from_slice(&10u16.to_le_bytes());
        assert_eq!(decode(&small), Err(ViconError::ItemSize(10)));
        let nan = packet(1, &[(0, "Hips", [f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0])], 0);
        assert_eq!(decode(&nan), Err(ViconError::NonFinite));
        // Random bytes never panic.
        let mut x = 0x1234_5678_u32;
        for n in 0..2_000 {
            let bytes: Vec<u8> = (0..(n % 300))
                .map(|_| {
                    x ^= x << 13;
                    x ^= x >> 17;
                    x ^= x << 5;
                    x as u8
                })
                .collect();
            let _ = decode(&bytes);
        }
    }
}
