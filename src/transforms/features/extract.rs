//! The feature extractor: built once per skeleton, then one frame in, one feature row out.

use nalgebra::{Matrix3, Rotation3, Vector3};

use super::config::{
    Column, FeatureConfig, FeatureError, FeatureKind, HeadingFrame, JointSelection, Unit,
};
use crate::skeleton::canonical::{CanonicalJoint, CanonicalMap};
use crate::skeleton::euler::{about_up, from_matrix, heading, to_matrix, wrap_degrees};
use crate::skeleton::kinematics::{ForwardKinematics, Pose};
use crate::skeleton::{Axis, Skeleton};

/// A selected joint: its canonical name, skeleton index and rotation channels.
#[derive(Debug, Clone)]
struct Selected {
    canonical: CanonicalJoint,
    index: usize,
    axes: Vec<Axis>,
    channels: Vec<usize>,
}

/// Turns frames into feature rows. [`Self::process`] allocates nothing.
#[derive(Debug, Clone)]
pub struct FeatureExtractor {
    kind: FeatureKind,
    fps: f64,
    unit_cm: f64,
    up: usize,
    joints: Vec<Selected>,
    hips: usize,
    /// Left upper, lower leg, foot; right upper, lower leg, foot (position mode).
    legs: [usize; 6],
    root: bool,
    body: bool,
    columns: Vec<Column>,
    fk: ForwardKinematics,
    pose: Pose,
    started: bool,
    previous_frame: Vec<f64>,
    previous_hips: Vector3<f64>,
    previous_rotations: Vec<Matrix3<f64>>,
    rotations: Vec<Matrix3<f64>>,
    previous_relative: Vec<Vector3<f64>>,
    relative: Vec<Vector3<f64>>,
    right: Vector3<f64>,
    leg_length: f64,
    /// Both feet's world positions, now and before (velocity mode's `feet.min_speed`).
    feet: [Vector3<f64>; 2],
    previous_feet: [Vector3<f64>; 2],
    /// Thesis hips features in the hips' heading frame.
    hips_frame: bool,
    /// The hips' heading (radians) and heading-free Euler angles (degrees), now and before.
    heading: f64,
    previous_heading: f64,
    hips_angles: [f64; 3],
    previous_hips_angles: [f64; 3],
    hips_axes: Vec<Axis>,
}

fn column(name: String, unit: Unit) -> Column {
    Column { name, unit }
}

/// The output columns for `joints` (in order), with the root and body columns after them.
fn columns_of(config: &FeatureConfig, joints: &[Selected]) -> Vec<Column> {
    use CanonicalJoint::Hips;
    let mut columns = Vec::new();
    for joint in joints {
        let name = joint.canonical.name();
        match config.kind {
            FeatureKind::Thesis => {
                for axis in &joint.axes {
                    columns.push(column(
                        format!("{name}.vel_{}rot", axis.letter()),
                        Unit::DegPerSec,
                    ));
                }
                if joint.canonical == Hips {
                    for axis in ["x", "y", "z"] {
                        columns.push(column(format!("{name}.vel_{axis}pos"), Unit::CmPerSec));
                    }
                    if config.heading == HeadingFrame::Hips {
                        columns.push(column(format!("{name}.vel_heading"), Unit::DegPerSec));
                    }
                }
            }
            FeatureKind::Rotvec => {
                for axis in ["x", "y", "z"] {
                    columns.push(column(format!("{name}.angvel_{axis}"), Unit::DegPerSec));
                }
            }
            FeatureKind::Position | FeatureKind::Velocity => {
                if config.kind == FeatureKind::Position {
                    for axis in ["right", "up", "fwd"] {
                        columns.push(column(format!("{name}.pos_{axis}"), Unit::LegLengths));
                    }
                }
                for axis in ["right", "up", "fwd"] {
                    columns.push(column(format!("{name}.vel_{axis}"), Unit::LegLengthsPerSec));
                }
            }
        }
    }
    let (linear, speed) = match config.kind {
        FeatureKind::Position | FeatureKind::Velocity => {
            (Unit::LegLengthsPerSec, Unit::LegLengthsPerSec)
        }
        FeatureKind::Rotvec | FeatureKind::Thesis => (Unit::CmPerSec, Unit::DegPerSec),
    };
    if config.root {
        columns.push(column("root.speed".into(), linear));
        columns.push(column("root.vel_up".into(), linear));
    }
    if config.kind == FeatureKind::Velocity {
        columns.push(column("feet.min_speed".into(), Unit::LegLengthsPerSec));
    }
    if config.body {
        columns.push(column("body.mean_speed".into(), speed));
        columns.push(column("body.net_velocity".into(), speed));
    }
    columns
}

impl FeatureExtractor {
    /// Builds the extractor for `skeleton` (resolved by `map`) at `fps` frames per second.
    pub fn new(
        config: &FeatureConfig,
        skeleton: &Skeleton,
        map: &CanonicalMap,
        fps: f64,
    ) -> Result<FeatureExtractor, FeatureError> {
        if !(fps > 0.0 && fps.is_finite()) {
            return Err(FeatureError::Rate(fps));
        }
        let wanted: Vec<CanonicalJoint> = match &config.joints {
            JointSelection::Lower7 => CanonicalJoint::LOWER7.to_vec(),
            JointSelection::All => CanonicalJoint::ALL
                .into_iter()
                .filter(|j| map.get(*j).is_some())
                .collect(),
            JointSelection::List(list) => list.clone(),
        };
        use CanonicalJoint::*;
        // LOWER7 is the hips, then left upper leg, lower leg, foot, then the same on the right.
        let legs: [CanonicalJoint; 6] = std::array::from_fn(|i| CanonicalJoint::LOWER7[i + 1]);
        let mut needed = wanted.clone();
        needed.push(Hips);
        if config.kind.is_positional() {
            needed.extend(legs);
        }
        map.indices(&needed).map_err(FeatureError::MissingJoints)?;
        let index = |j: CanonicalJoint| map.get(j).unwrap_or(0);
        let mut joints: Vec<Selected> = wanted
            .iter()
            .map(|&canonical| {
                let i = index(canonical);
                let (axes, channels) = skeleton.joints()[i].rotation_channels().into_iter().unzip();
                Selected {
                    canonical,
                    index: i,
                    axes,
                    channels,
                }
            })
            .collect();
        if config.kind.is_positional() {
            joints.retain(|j| j.canonical != Hips);
        }
        let columns = columns_of(config, &joints);
        let fk = ForwardKinematics::new(skeleton);
        let pose = fk.new_pose();
        let n = joints.len();
        let hips_axes = skeleton.joints()[index(Hips)]
            .rotation_channels()
            .into_iter()
            .map(|(axis, _)| axis)
            .collect();
        Ok(FeatureExtractor {
            kind: config.kind,
            fps,
            unit_cm: map.length_unit_cm,
            up: map.up.axis().index(),
            joints,
            hips: index(Hips),
            legs: legs.map(index),
            root: config.root,
            body: config.body,
            columns,
            fk,
            pose,
            started: false,
            previous_frame: vec![0.0; skeleton.channel_count()],
            previous_hips: Vector3::zeros(),
            previous_rotations: vec![Matrix3::identity(); n],
            rotations: vec![Matrix3::identity(); n],
            previous_relative: vec![Vector3::zeros(); n],
            relative: vec![Vector3::zeros(); n],
            right: Vector3::x(),
            leg_length: 1.0,
            feet: [Vector3::zeros(); 2],
            previous_feet: [Vector3::zeros(); 2],
            hips_frame: config.kind == FeatureKind::Thesis && config.heading == HeadingFrame::Hips,
            heading: 0.0,
            previous_heading: 0.0,
            hips_angles: [0.0; 3],
            previous_hips_angles: [0.0; 3],
            hips_axes,
        })
    }

    /// The output columns, in order.
    pub fn columns(&self) -> &[Column] {
        &self.columns
    }

    /// Forgets the previous frame (after a gap): the next frame yields no row.
    pub fn reset(&mut self) {
        self.started = false;
    }

    /// The leg length used to scale position features (file units), once a frame was seen.
    pub fn leg_length(&self) -> f64 {
        self.leg_length
    }

    fn up_vector(&self) -> Vector3<f64> {
        let mut up = Vector3::zeros();
        up[self.up] = 1.0;
        up
    }

    /// Body-frame positions relative to the hips, scaled by leg length, into `self.relative`.
    fn body_frame(&mut self) {
        let p = &self.pose.positions;
        let up = self.up_vector();
        if !self.started {
            let [lu, ll, lf, ru, rl, rf] = self.legs;
            let leg = |a: usize, b: usize, c: usize| (p[b] - p[a]).norm() + (p[c] - p[b]).norm();
            let length = 0.5 * (leg(lu, ll, lf) + leg(ru, rl, rf));
            self.leg_length = if length > 1e-9 { length } else { 1.0 };
        }
        let across = p[self.legs[3]] - p[self.legs[0]];
        let level = across - up * across.dot(&up);
        if level.norm() > 1e-9 * self.leg_length {
            self.right = level.normalize();
        }
        let forward = up.cross(&self.right);
        let hips = p[self.hips];
        for (slot, joint) in self.relative.iter_mut().zip(&self.joints) {
            let d = (p[joint.index] - hips) / self.leg_length;
            *slot = Vector3::new(d.dot(&self.right), d.dot(&up), d.dot(&forward));
        }
    }

    /// Computes one row into `out` (of [`Self::columns`] length). Returns `false`, writing
    /// nothing, for the first frame after build or reset (a velocity needs two frames).
    pub fn process(&mut self, frame: &[f64], out: &mut [f64]) -> bool {
        let hips = match self.kind {
            FeatureKind::Position | FeatureKind::Velocity => {
                self.fk.solve(frame, &mut self.pose);
                self.body_frame();
                let p = &self.pose.positions;
                self.feet = [p[self.legs[2]], p[self.legs[5]]];
                p[self.hips]
            }
            FeatureKind::Rotvec | FeatureKind::Thesis => {
                let (rotation, position) = self.fk.solve_joint(frame, self.hips);
                if self.hips_frame {
                    self.heading = heading(&rotation, self.up);
                    let level = about_up(self.up, -self.heading) * rotation;
                    self.hips_angles = from_matrix(&self.hips_axes, &level);
                }
                position
            }
        };
        if self.kind == FeatureKind::Rotvec {
            let mut angles = [0.0; 3];
            for (rotation, joint) in self.rotations.iter_mut().zip(&self.joints) {
                let n = joint.channels.len();
                for (k, &c) in joint.channels.iter().enumerate() {
                    angles[k] = frame[c];
                }
                *rotation = to_matrix(&joint.axes, &angles[..n]);
            }
        }
        let fresh = !self.started;
        self.started = true;
        if !fresh {
            self.write_row(frame, hips, out);
        }
        self.previous_frame.copy_from_slice(frame);
        self.previous_hips = hips;
        self.previous_heading = self.heading;
        self.previous_hips_angles = self.hips_angles;
        std::mem::swap(&mut self.previous_rotations, &mut self.rotations);
        std::mem::swap(&mut self.previous_relative, &mut self.relative);
        self.previous_feet = self.feet;
        !fresh
    }

    fn write_row(&self, frame: &[f64], hips: Vector3<f64>, out: &mut [f64]) {
        let fps = self.fps;
        let mut col = 0;
        let mut put = |v: f64| {
            out[col] = v;
            col += 1;
        };
        let (mut speed_sum, mut speed_count) = (0.0, 0usize);
        for (j, joint) in self.joints.iter().enumerate() {
            let speed = match self.kind {
                FeatureKind::Thesis
                    if self.hips_frame && joint.canonical == CanonicalJoint::Hips =>
                {
                    let mut square = 0.0;
                    for k in 0..joint.channels.len() {
                        let v =
                            fps * wrap_degrees(self.hips_angles[k] - self.previous_hips_angles[k]);
                        square += v * v;
                        put(v);
                    }
                    let v = about_up(self.up, -self.heading)
                        * ((hips - self.previous_hips) * fps * self.unit_cm);
                    v.iter().for_each(|x| put(*x));
                    put(fps * wrap_degrees((self.heading - self.previous_heading).to_degrees()));
                    square.sqrt()
                }
                FeatureKind::Thesis => {
                    let mut square = 0.0;
                    for &c in &joint.channels {
                        let v = fps * wrap_degrees(frame[c] - self.previous_frame[c]);
                        square += v * v;
                        put(v);
                    }
                    if joint.canonical == CanonicalJoint::Hips {
                        let v = (hips - self.previous_hips) * fps * self.unit_cm;
                        v.iter().for_each(|x| put(*x));
                    }
                    square.sqrt()
                }
                FeatureKind::Rotvec => {
                    let delta = self.previous_rotations[j].transpose() * self.rotations[j];
                    let omega = Rotation3::from_matrix_unchecked(delta).scaled_axis() * fps;
                    let omega = omega.map(f64::to_degrees);
                    omega.iter().for_each(|x| put(*x));
                    omega.norm()
                }
                FeatureKind::Position => {
                    let p = self.relative[j];
                    let v = (p - self.previous_relative[j]) * fps;
                    p.iter().chain(v.iter()).for_each(|x| put(*x));
                    v.norm()
                }
                FeatureKind::Velocity => {
                    let v = (self.relative[j] - self.previous_relative[j]) * fps;
                    v.iter().for_each(|x| put(*x));
                    v.norm()
                }
            };
            speed_sum += speed;
            speed_count += 1;
        }
        if self.root {
            let scale = match self.kind {
                FeatureKind::Position | FeatureKind::Velocity => 1.0 / self.leg_length,
                FeatureKind::Rotvec | FeatureKind::Thesis => self.unit_cm,
            };
            let v = (hips - self.previous_hips) * fps * scale;
            let vertical = v[self.up];
            let horizontal = (v.norm_squared() - vertical * vertical).max(0.0).sqrt();
            put(horizontal);
            put(vertical);
        }
        if self.kind == FeatureKind::Velocity {
            let speed = |k: usize| (self.feet[k] - self.previous_feet[k]).norm() * fps;
            put(speed(0).min(speed(1)) / self.leg_length);
        }
        if self.body {
            put(if speed_count > 0 {
                speed_sum / speed_count as f64
            } else {
                0.0
            });
            put(speed_sum);
        }
    }
}
