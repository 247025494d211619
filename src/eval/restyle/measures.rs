//! What the evaluation measures on a restyled take: the mean gait cycle's curves, the Pearson
//! correlation with reference takes, and foot skate (see the parent module).

use crate::clip::Clip;
use crate::frame::Motion;
use crate::restyle::align;
use crate::skeleton::Skeleton;
use crate::skeleton::canonical::{CanonicalJoint, CanonicalMaps};

/// Mean gait cycles (64 phase bins, degrees) of the left leg's main rotation channels.
#[derive(Debug, Clone, PartialEq)]
pub struct CycleCurves {
    /// Each channel's name (`Thigh_L Xrotation`).
    pub channels: Vec<String>,
    /// The input take's mean cycle, per channel.
    pub before: Vec<Vec<f64>>,
    /// The output's.
    pub after: Vec<Vec<f64>>,
    /// The mean over the target style's reference takes' mean cycles.
    pub target: Vec<Vec<f64>>,
}

/// The cycle curves of `input` → `output` against `targets`, for the left thigh's and knee's
/// rotation channel that moves most in the input.
pub(super) fn cycle_curves(
    skeleton: &Skeleton,
    map: &crate::skeleton::canonical::CanonicalMap,
    input: &Motion,
    output: &Motion,
    targets: &[Clip],
) -> Option<CycleCurves> {
    let bins = 64;
    let mut channels = Vec::new();
    let mut names = Vec::new();
    for joint in [CanonicalJoint::LeftUpperLeg, CanonicalJoint::LeftLowerLeg] {
        let j = map.get(joint)?;
        let rotations = skeleton.joints()[j].rotation_channels();
        let range = |c: usize| {
            let mut v: Vec<f64> = input.frames().map(|f| f[c]).collect();
            crate::transforms::filter::unwrap_degrees(&mut v);
            let (lo, hi) = v
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                    (a.min(x), b.max(x))
                });
            hi - lo
        };
        let (axis, c) = rotations
            .into_iter()
            .max_by(|a, b| range(a.1).total_cmp(&range(b.1)))?;
        channels.push(c);
        names.push(format!("{} {axis:?}rotation", skeleton.joints()[j].name));
    }
    let cycle = |m: &Motion| {
        crate::restyle::cycle::mean_cycle(skeleton, map, &[m], &[], &channels, bins).map(|c| c.0)
    };
    // Each channel's curve unwrapped, so a rotation near ±180° reads as one line.
    let split = |flat: Vec<f64>| -> Vec<Vec<f64>> {
        (0..channels.len())
            .map(|c| {
                let mut v: Vec<f64> = (0..bins).map(|k| flat[k * channels.len() + c]).collect();
                crate::transforms::filter::unwrap_degrees(&mut v);
                v
            })
            .collect()
    };
    let before = split(cycle(input)?);
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    // A curve moved by whole turns to lie nearest the input's channel `c`.
    let near = |c: usize, mut v: Vec<f64>| -> Vec<f64> {
        let turns = ((mean(&before[c]) - mean(&v)) / 360.0).round();
        v.iter_mut().for_each(|x| *x += 360.0 * turns);
        v
    };
    let after: Vec<Vec<f64>> = split(cycle(output)?)
        .into_iter()
        .enumerate()
        .map(|(c, v)| near(c, v))
        .collect();
    let references: Vec<Vec<Vec<f64>>> = targets
        .iter()
        .filter(|t| t.skeleton.channel_count() == skeleton.channel_count())
        .filter_map(|t| cycle(&t.motion))
        .map(|flat| {
            split(flat)
                .into_iter()
                .enumerate()
                .map(|(c, v)| near(c, v))
                .collect()
        })
        .collect();
    if references.is_empty() {
        return None;
    }
    let target = (0..channels.len())
        .map(|c| {
            (0..bins)
                .map(|k| references.iter().map(|r| r[c][k]).sum::<f64>() / references.len() as f64)
                .collect()
        })
        .collect();
    Some(CycleCurves {
        channels: names,
        before,
        after,
        target,
    })
}

fn pearson(a: &[f64], b: &[f64]) -> Option<f64> {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma).powi(2);
        sbb += (y - mb).powi(2);
    }
    (saa > 1e-12 && sbb > 1e-12).then(|| sab / (saa * sbb).sqrt())
}

/// Mean PCC over `channels` between `output` and `sample`. Takes of several gait cycles are
/// compared as their mean cycles (64 phase bins each: warping a whole take of 5 cycles onto one
/// of 6 would compare unrelated steps); takes without two foot contacts are warped whole.
pub(super) fn pcc(
    skeleton: &Skeleton,
    map: &crate::skeleton::canonical::CanonicalMap,
    output: &Motion,
    sample: &Motion,
    channels: &[usize],
) -> Option<f64> {
    let cycles =
        |m: &Motion| crate::restyle::cycle::mean_cycle(skeleton, map, &[m], &[], channels, 64);
    if let (Some((a, _, _)), Some((b, _, _))) = (cycles(output), cycles(sample)) {
        let w = channels.len();
        let values: Vec<f64> = (0..w)
            .filter_map(|c| {
                let x: Vec<f64> = (0..64).map(|k| a[k * w + c]).collect();
                let y: Vec<f64> = (0..64).map(|k| b[k * w + c]).collect();
                pearson(&x, &y)
            })
            .collect();
        return (!values.is_empty()).then(|| values.iter().sum::<f64>() / values.len() as f64);
    }
    let warped = align::warp_to_length(skeleton, output, sample.len());
    let column = |m: &Motion, c: usize| -> Vec<f64> {
        let mut v: Vec<f64> = m.frames().map(|f| f[c]).collect();
        crate::transforms::filter::unwrap_degrees(&mut v);
        v
    };
    let values: Vec<f64> = channels
        .iter()
        .filter_map(|&c| pearson(&column(&warped, c), &column(sample, c)))
        .collect();
    (!values.is_empty()).then(|| values.iter().sum::<f64>() / values.len() as f64)
}

/// Mean horizontal foot speed in contact (cm/s), both feet.
pub(super) fn skate(clip: &Clip, maps: &CanonicalMaps) -> f64 {
    let Ok(map) = maps.resolve_with(&clip.skeleton, Some(&clip.motion)) else {
        return f64::NAN;
    };
    let up = map.up.axis().index();
    let cm = map.length_unit_cm;
    let fps = clip.motion.fps();
    let mut speeds = Vec::new();
    for foot in [CanonicalJoint::LeftFoot, CanonicalJoint::RightFoot] {
        let Some(j) = map.get(foot) else { continue };
        let path = clip.trajectory(j);
        let lowest = path.iter().map(|p| p[up]).fold(f64::INFINITY, f64::min);
        for w in path.windows(2) {
            if (w[1][up] - lowest) * cm < 3.0 {
                let mut d = w[1] - w[0];
                d[up] = 0.0;
                speeds.push(d.norm() * cm * fps);
            }
        }
    }
    speeds.iter().sum::<f64>() / speeds.len().max(1) as f64
}
