//! Γ on one template timeline (the thesis's alignment, `alignment = "piecewise"`): every take
//! is cut at its critical features and warped piecewise onto the takes' mean piece lengths.

use nalgebra::{UnitQuaternion, Vector3};

use super::delta::{DeltaJoint, StyleDelta};
use crate::frame::Motion;
use crate::restyle::align::{self, Critical};
use crate::restyle::joints::{low_pass, rotation};
use crate::skeleton::Skeleton;

/// How Γ is built.
#[derive(Debug, Clone, PartialEq)]
pub struct BuildSettings {
    /// Cuts.
    pub critical: Critical,
    /// Low-pass cutoff for Γ, Hz.
    pub cutoff_hz: f64,
    /// Most pairs of takes averaged.
    pub max_pairs: usize,
}

/// Builds Γ(from, to) for one action from takes in each style (all on `skeleton`), changing
/// `joints` (indices into the skeleton). `None` without a take on each side.
pub fn build(
    skeleton: &Skeleton,
    joints: &[usize],
    from: &[&Motion],
    to: &[&Motion],
    names: (&str, &str, &str),
    settings: &BuildSettings,
) -> Option<StyleDelta> {
    let cut =
        |m: &Motion| align::cuts(&align::net_angular_velocity(skeleton, m), settings.critical);
    let expected = match settings.critical {
        Critical::None => 0,
        Critical::Minimum | Critical::Maximum => 1,
        Critical::Minima(k) => k,
    };
    let takes: Vec<(&Motion, Vec<usize>, bool)> = from
        .iter()
        .map(|m| (*m, cut(m), false))
        .chain(to.iter().map(|m| (*m, cut(m), true)))
        .filter(|(m, c, _)| c.len() == expected && m.len() >= 10)
        .collect();
    let (a, b): (Vec<_>, Vec<_>) = takes.iter().partition(|t| !t.2);
    if a.is_empty() || b.is_empty() {
        return None;
    }
    // The template: mean piece lengths over every take.
    let mut pieces = vec![0.0; expected + 1];
    for (m, c, _) in &takes {
        for (p, l) in align::piece_lengths(m.len(), c).into_iter().enumerate() {
            pieces[p] += l as f64 / takes.len() as f64;
        }
    }
    let pieces: Vec<usize> = pieces.iter().map(|l| (l.round() as usize).max(1)).collect();
    let aligned = |t: &(&Motion, Vec<usize>, bool)| align::piecewise(skeleton, t.0, &t.1, &pieces);
    let a: Vec<Motion> = a.iter().map(|t| aligned(t)).collect();
    let b: Vec<Motion> = b.iter().map(|t| aligned(t)).collect();
    let mut delta = average(skeleton, joints, &a, &b, names, settings);
    delta.critical = settings.critical;
    delta.pieces = pieces;
    Some(delta)
}

/// Γ from takes already aligned onto one timeline (`a` in the source style, `b` in the target,
/// all as long as the first): the mean difference over at most `settings.max_pairs` pairs,
/// low-pass filtered; one piece, no cut.
pub(super) fn average(
    skeleton: &Skeleton,
    joints: &[usize],
    a: &[Motion],
    b: &[Motion],
    names: (&str, &str, &str),
    settings: &BuildSettings,
) -> StyleDelta {
    let frames = a[0].len();
    let delta_joints = DeltaJoint::of(skeleton, joints);
    let channels = skeleton.rotation_channels_of(joints);
    let pairs: Vec<(usize, usize)> = (0..a.len())
        .flat_map(|i| (0..b.len()).map(move |k| (i, k)))
        .take(settings.max_pairs.max(1))
        .collect();
    let width = channels.len();
    let mut euler = vec![0.0; frames * width];
    let mut quats = vec![Vector3::zeros(); frames * joints.len()];
    let mut sums = vec![nalgebra::Vector4::zeros(); frames * joints.len()];
    for &(i, k) in &pairs {
        for t in 0..frames {
            let (fa, fb) = (a[i].frame(t), b[k].frame(t));
            for (c, &ch) in channels.iter().enumerate() {
                let d = (fb[ch] - fa[ch] + 180.0).rem_euclid(360.0) - 180.0;
                euler[t * width + c] += d / pairs.len() as f64;
            }
            for (jn, &j) in joints.iter().enumerate() {
                let q = rotation(skeleton, j, fa).inverse() * rotation(skeleton, j, fb);
                let v = q.as_ref().coords;
                // Same hemisphere as the identity, so the sum averages.
                let v = if v.w < 0.0 { -v } else { v };
                sums[t * joints.len() + jn] += v;
            }
        }
    }
    for (q, s) in quats.iter_mut().zip(&sums) {
        let unit = UnitQuaternion::from_quaternion(nalgebra::Quaternion::from(*s));
        *q = unit.scaled_axis();
    }
    let fps = a[0].fps();
    low_pass(&mut euler, width, settings.cutoff_hz, fps);
    let mut rotation: Vec<f64> = quats.iter().flat_map(|v| [v.x, v.y, v.z]).collect();
    low_pass(&mut rotation, 3 * joints.len(), settings.cutoff_hz, fps);
    StyleDelta {
        action: names.0.into(),
        from: names.1.into(),
        to: names.2.into(),
        critical: Critical::None,
        pieces: vec![frames.saturating_sub(1).max(1)],
        joints: delta_joints,
        euler: euler.iter().map(|v| *v as f32).collect(),
        rotation: rotation.iter().map(|v| *v as f32).collect(),
        pairs: pairs.len(),
        cycle_bins: None,
        speed_ratio: 1.0,
        cadence_ratio: 1.0,
        dtw: None,
    }
}
