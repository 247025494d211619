//! ASF + AMC → the BVH-style [`Skeleton`] and [`Motion`] every other part of motif reads.
//!
//! An ASF bone rotates about its own end's parent: bone `b` starts where its parent ends and
//! ends `direction · length` further on, in the world-aligned rest pose. Its motion is
//! `L = C · M · C⁻¹` relative to its parent, where `C` is the bone's `axis` rotation and `M`
//! the AMC values applied in `dof` order about the axes of `C` (both rotations applied in the
//! listed order about fixed axes: `XYZ` is `Rz · Ry · Rx`). The root does the same with its
//! `orientation` as `C` and its AMC translation as its position.
//!
//! Each bone becomes a joint at the bone's start whose `OFFSET` is the parent bone's vector
//! (so a BVH joint sits where the ASF parent bone ends) and whose local rotation is `L`; a bone
//! with no children gets an `End Site` at its end. Where `C` is the identity (all `axis`
//! angles under 1e-9°), the AMC values are kept as they are, as Euler channels in reverse `dof`
//! order. Elsewhere `L` is written as `Zrotation Yrotation Xrotation` angles chosen nearest the
//! previous frame's, so the channels stay continuous; forward kinematics gives the same joint
//! positions to rounding either way. Lengths are converted to centimetres, taking the local
//! unit to be the inch (`:units length 0.45` is 5.644 cm a unit, as for CMU and HDM05).

use nalgebra::{Matrix3, Vector3};

use super::amc::Amc;
use super::asf::{Asf, Dof};
use super::error::{AcclaimError, AcclaimErrorKind, AcclaimFile};
use crate::frame::Motion;
use crate::skeleton::euler::{from_matrix_near, to_matrix};
use crate::skeleton::{Axis, ChannelKind, Joint, Skeleton};

/// The name of the joint made from the ASF root.
pub const ROOT_NAME: &str = "root";

/// How one joint's channels come from a row of AMC values.
#[derive(Debug, Clone)]
struct Plan {
    /// Row indices of the X, Y, Z translations (the root's only).
    translations: Vec<usize>,
    /// `(axis, row index)` of each rotation, in `dof` order.
    dofs: Vec<(Axis, usize)>,
    /// The rest frame `C` and its inverse, or `None` where it is the identity.
    frame: Option<(Matrix3<f64>, Matrix3<f64>)>,
}

const ZYX: [Axis; 3] = [Axis::Z, Axis::Y, Axis::X];

impl Plan {
    fn channels(&self) -> Vec<ChannelKind> {
        let mut channels: Vec<ChannelKind> = [Axis::X, Axis::Y, Axis::Z]
            .into_iter()
            .take(self.translations.len())
            .map(ChannelKind::Position)
            .collect();
        match (&self.frame, self.dofs.is_empty()) {
            (_, true) => {}
            (None, false) => channels.extend(
                self.dofs
                    .iter()
                    .rev()
                    .map(|(a, _)| ChannelKind::Rotation(*a)),
            ),
            (Some(_), false) => channels.extend(ZYX.map(ChannelKind::Rotation)),
        }
        channels
    }

    /// Whether the rotation is written as angles decomposed from `L`.
    fn decomposed(&self) -> bool {
        self.frame.is_some() && !self.dofs.is_empty()
    }

    /// Appends this joint's channel values for `row`; decomposed angles are taken nearest
    /// `reference` (the same joint's angles in the frame before).
    fn write(&self, row: &[f64], scale: f64, reference: [f64; 3], out: &mut Vec<f64>) {
        out.extend(self.translations.iter().map(|&i| row[i] * scale));
        if self.dofs.is_empty() {
            return;
        }
        match &self.frame {
            None => out.extend(self.dofs.iter().rev().map(|&(_, i)| row[i])),
            Some((c, c_inv)) => {
                let axes: Vec<Axis> = self.dofs.iter().rev().map(|(a, _)| *a).collect();
                let angles: Vec<f64> = self.dofs.iter().rev().map(|&(_, i)| row[i]).collect();
                let local = c * to_matrix(&axes, &angles) * c_inv;
                out.extend(from_matrix_near(&ZYX, &local, &reference));
            }
        }
    }
}

/// `C` for angles `(x, y, z)` applied in `order` about fixed axes, or `None` when all are 0.
fn rest_frame(angles: [f64; 3], order: [Axis; 3]) -> Option<(Matrix3<f64>, Matrix3<f64>)> {
    if angles.iter().all(|a| a.abs() < 1e-9) {
        return None;
    }
    let listed: Vec<Axis> = order.iter().rev().copied().collect();
    let values: Vec<f64> = listed.iter().map(|a| angles[a.index()]).collect();
    let c = to_matrix(&listed, &values);
    Some((c, c.transpose()))
}

/// Centimetres per unit of an ASF's lengths.
pub fn centimetres_per_unit(asf: &Asf) -> f64 {
    2.54 / asf.length_unit
}

/// The skeleton of an ASF, with a plan per joint for turning AMC rows into frames.
struct Built {
    skeleton: Skeleton,
    plans: Vec<Plan>,
}

fn build(asf: &Asf) -> Result<Built, AcclaimError> {
    let scale = centimetres_per_unit(asf);
    let layout = super::amc::Layout::of(asf);
    let vector = |v: [f64; 3], length: f64| Vector3::from(v) * (length * scale);
    let root_plan = Plan {
        translations: [Axis::X, Axis::Y, Axis::Z]
            .iter()
            .filter_map(|axis| {
                asf.root
                    .order
                    .iter()
                    .position(|d| *d == Dof::Translation(*axis))
            })
            .collect(),
        dofs: asf
            .root
            .order
            .iter()
            .enumerate()
            .filter_map(|(i, d)| match d {
                Dof::Rotation(axis) => Some((*axis, i)),
                Dof::Translation(_) => None,
            })
            .collect(),
        frame: rest_frame(asf.root.orientation, asf.root.axis_order),
    };
    let mut joints = vec![Joint {
        name: ROOT_NAME.into(),
        parent: None,
        offset: vector(asf.root.position, 1.0),
        channels: root_plan.channels(),
        first_channel: 0,
        end_site: None,
    }];
    let mut plans = vec![root_plan];
    // Depth-first from the root: (bone, parent joint, offset from that joint).
    let mut stack: Vec<(usize, usize, Vector3<f64>)> = asf
        .root_children
        .iter()
        .rev()
        .map(|&b| (b, 0, Vector3::zeros()))
        .collect();
    let mut placed = vec![false; asf.bones.len()];
    while let Some((b, parent, offset)) = stack.pop() {
        if std::mem::replace(&mut placed[b], true) {
            // The reader gives each bone one parent, so this is a reader bug; refuse the file
            // rather than loop.
            return Err(invalid(
                AcclaimFile::Asf,
                format!("bone {} is reached twice from the root", asf.bones[b].name),
            ));
        }
        let bone = &asf.bones[b];
        let plan = Plan {
            translations: Vec::new(),
            dofs: bone
                .dofs
                .iter()
                .enumerate()
                .map(|(i, a)| (*a, layout.starts[b] + i))
                .collect(),
            frame: rest_frame(bone.axis, bone.axis_order),
        };
        let first_channel = joints
            .last()
            .map_or(0, |j: &Joint| j.first_channel + j.channels.len());
        let end = vector(bone.direction, bone.length);
        joints.push(Joint {
            name: bone.name.clone(),
            parent: Some(parent),
            offset,
            channels: plan.channels(),
            first_channel,
            end_site: bone.children.is_empty().then_some(end),
        });
        plans.push(plan);
        let here = joints.len() - 1;
        stack.extend(bone.children.iter().rev().map(|&c| (c, here, end)));
    }
    let skeleton = Skeleton::new(joints).map_err(|e| invalid(AcclaimFile::Asf, e.to_string()))?;
    Ok(Built { skeleton, plans })
}

/// An [`AcclaimErrorKind::Invalid`] error about `file` as a whole.
pub fn invalid(file: AcclaimFile, message: String) -> AcclaimError {
    AcclaimError {
        file,
        line: 0,
        column: 0,
        kind: AcclaimErrorKind::Invalid { message },
    }
}

/// The skeleton an ASF describes (for an ASF read on its own).
pub fn skeleton(asf: &Asf) -> Result<Skeleton, AcclaimError> {
    Ok(build(asf)?.skeleton)
}

/// The skeleton and frames of an ASF and an AMC read against it, at `frame_time` seconds a
/// frame (AMC files do not say their rate).
pub fn to_motion(
    asf: &Asf,
    amc: &Amc,
    frame_time: f64,
) -> Result<(Skeleton, Motion), AcclaimError> {
    let Built { skeleton, plans } = build(asf)?;
    let scale = centimetres_per_unit(asf);
    let channels = skeleton.channel_count();
    let mut values = Vec::with_capacity(amc.len() * channels);
    let width = amc.layout.width;
    for (f, row) in amc
        .values
        .chunks_exact(width.max(1))
        .take(amc.len())
        .enumerate()
    {
        for (plan, joint) in plans.iter().zip(skeleton.joints()) {
            let mut reference = [0.0; 3];
            if f > 0 && plan.decomposed() {
                let start = (f - 1) * channels + joint.first_channel + plan.translations.len();
                reference.copy_from_slice(&values[start..start + 3]);
            }
            plan.write(row, scale, reference, &mut values);
        }
    }
    let motion = Motion::new(frame_time, channels, values)
        .map_err(|e| invalid(AcclaimFile::Amc, e.to_string()))?;
    Ok((skeleton, motion))
}
