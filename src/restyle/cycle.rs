//! Γ as a function of gait phase (the default alignment of the additive model, see
//! [`super::additive`]): every take is cut into gait cycles at the left foot's contacts
//! ([`super::align::foot_contacts`]), each cycle is warped to `bins` phase bins, and Γ is the
//! difference between the two styles' mean cycles; the root's travel is scaled by the ratio of
//! the styles' mean horizontal speeds.

use nalgebra::UnitQuaternion;

use super::additive::{DeltaJoint, StyleDelta};
use super::align::{self, Critical};
use super::joints::{horizontal_channels, low_pass, rotation};
use crate::frame::Motion;
use crate::skeleton::Skeleton;
use crate::skeleton::canonical::CanonicalMap;

/// The root's horizontal position channels `(joint's first two horizontal channels)` and the
/// mean horizontal speed of `takes` in file units per second.
pub(crate) fn root_speed(
    skeleton: &Skeleton,
    map: &CanonicalMap,
    takes: &[&Motion],
) -> Option<f64> {
    let horizontal = horizontal_channels(skeleton, map)?;
    let (mut distance, mut time) = (0.0, 0.0);
    for m in takes {
        for w in 1..m.len() {
            let (a, b) = (m.frame(w - 1), m.frame(w));
            distance += horizontal
                .iter()
                .map(|&c| (b[c] - a[c]).powi(2))
                .sum::<f64>()
                .sqrt();
        }
        time += m.len().saturating_sub(1) as f64 / m.fps();
    }
    (time > 0.0).then(|| distance / time)
}

/// The mean gait cycle of `takes` (contact to contact of the left foot), in seconds.
pub(crate) fn cycle_seconds(
    skeleton: &Skeleton,
    map: &CanonicalMap,
    takes: &[&Motion],
) -> Option<f64> {
    let (mut total, mut count) = (0.0, 0usize);
    for m in takes {
        let contacts = align::foot_contacts(skeleton, m, map);
        for w in contacts.windows(2) {
            total += (w[1] - w[0]) as f64 / m.fps();
            count += 1;
        }
    }
    (count > 0).then(|| total / count as f64)
}

/// The mean gait cycle of `takes` in `bins` phase bins: per rotation channel of `channels`
/// (degrees, wrapped around the first cycle's values) and per joint of `joints` (unit
/// quaternions, sign-aligned). With the number of cycles.
pub(crate) fn mean_cycle(
    skeleton: &Skeleton,
    map: &CanonicalMap,
    takes: &[&Motion],
    joints: &[usize],
    channels: &[usize],
    bins: usize,
) -> Option<(Vec<f64>, Vec<UnitQuaternion<f64>>, usize)> {
    let width = channels.len();
    let mut euler = vec![0.0; bins * width];
    let mut reference: Option<Vec<f64>> = None;
    let mut quats = vec![nalgebra::Vector4::zeros(); bins * joints.len()];
    let mut count = 0;
    for m in takes {
        let contacts = align::foot_contacts(skeleton, m, map);
        for w in contacts.windows(2) {
            let piece = Motion::new(
                m.frame_time(),
                m.channels(),
                m.values()[w[0] * m.channels()..(w[1] + 1) * m.channels()].to_vec(),
            )
            .expect("whole frames");
            let cycle = align::warp_to_length(skeleton, &piece, bins + 1);
            let first = reference.get_or_insert_with(|| {
                (0..bins)
                    .flat_map(|k| channels.iter().map(move |&c| (k, c)))
                    .map(|(k, c)| cycle.frame(k)[c])
                    .collect()
            });
            for k in 0..bins {
                let f = cycle.frame(k);
                for (i, &c) in channels.iter().enumerate() {
                    let r = first[k * width + i];
                    euler[k * width + i] += r + (f[c] - r + 180.0).rem_euclid(360.0) - 180.0;
                }
                for (jn, &j) in joints.iter().enumerate() {
                    let v = rotation(skeleton, j, f).as_ref().coords;
                    let acc = &mut quats[k * joints.len() + jn];
                    *acc += if acc.dot(&v) < 0.0 { -v } else { v };
                }
            }
            count += 1;
        }
    }
    if count == 0 {
        return None;
    }
    euler.iter_mut().for_each(|v| *v /= count as f64);
    let quats = quats
        .into_iter()
        .map(|v| UnitQuaternion::from_quaternion(nalgebra::Quaternion::from(v)))
        .collect();
    Some((euler, quats, count))
}

/// A periodic low-pass: the filter over three periods, the middle one kept.
fn low_pass_periodic(columns: &mut [f64], width: usize, cutoff_hz: f64, fps: f64) {
    let frames = columns.len() / width.max(1);
    let mut tiled: Vec<f64> = Vec::with_capacity(3 * columns.len());
    for _ in 0..3 {
        tiled.extend_from_slice(columns);
    }
    low_pass(&mut tiled, width, cutoff_hz, fps);
    columns.copy_from_slice(&tiled[frames * width..2 * frames * width]);
}

/// Builds Γ(from, to) for one action as a function of gait phase: the difference between the
/// two styles' mean gait cycles (`bins` phase bins; the low-pass treats one cycle as one
/// second). `None` without a complete cycle in each style.
#[allow(clippy::too_many_arguments)]
pub fn build_cycle(
    skeleton: &Skeleton,
    map: &CanonicalMap,
    joints: &[usize],
    from: &[&Motion],
    to: &[&Motion],
    names: (&str, &str, &str),
    bins: usize,
    cutoff_hz: f64,
) -> Option<StyleDelta> {
    let channels = skeleton.rotation_channels_of(joints);
    let (ea, qa, na) = mean_cycle(skeleton, map, from, joints, &channels, bins)?;
    let (eb, qb, nb) = mean_cycle(skeleton, map, to, joints, &channels, bins)?;
    let mut euler: Vec<f64> = ea
        .iter()
        .zip(&eb)
        .map(|(a, b)| (b - a + 180.0).rem_euclid(360.0) - 180.0)
        .collect();
    let mut rotation: Vec<f64> = qa
        .iter()
        .zip(&qb)
        .flat_map(|(a, b)| {
            let v = (a.inverse() * b).scaled_axis();
            [v.x, v.y, v.z]
        })
        .collect();
    let rate = bins as f64;
    low_pass_periodic(&mut euler, channels.len(), cutoff_hz, rate);
    low_pass_periodic(&mut rotation, 3 * joints.len(), cutoff_hz, rate);
    Some(StyleDelta {
        action: names.0.into(),
        from: names.1.into(),
        to: names.2.into(),
        critical: Critical::None,
        pieces: vec![bins - 1],
        joints: DeltaJoint::of(skeleton, joints),
        euler: euler.iter().map(|v| *v as f32).collect(),
        rotation: rotation.iter().map(|v| *v as f32).collect(),
        pairs: na.min(nb),
        cycle_bins: Some(bins),
        speed_ratio: match (
            root_speed(skeleton, map, from),
            root_speed(skeleton, map, to),
        ) {
            (Some(a), Some(b)) if a > 1e-9 => b / a,
            _ => 1.0,
        },
        dtw: None,
        cadence_ratio: match (
            cycle_seconds(skeleton, map, from),
            cycle_seconds(skeleton, map, to),
        ) {
            (Some(a), Some(b)) if a > 1e-9 => b / a,
            _ => 1.0,
        },
    })
}
