//! Γ aligned by dynamic time warping (`alignment = "dtw"`, the alternative METHOD.md §3 names):
//! every take is matched frame by frame to a reference (the first take of the source style) on
//! the changed joints' poses less their mean (rotation vectors, [`crate::restyle::dtw`]: a
//! style's offset in pose does not spoil the match), and laid on the reference's timeline;
//! Γ is the mean difference there, and the source style's mean pose on that timeline is kept
//! so that a new take can be matched to it when Γ is applied.

use super::delta::{DtwReference, StyleDelta};
use super::piecewise::BuildSettings;
use super::piecewise::average;
use crate::frame::Motion;
use crate::restyle::dtw::{centred, matched, path, pose_rows};
use crate::skeleton::Skeleton;

/// `motion`'s frames laid on a timeline of `len` frames: frame `j` is the take's frame matched
/// to `j` (`to_take[j]`).
fn laid(motion: &Motion, to_take: &[usize]) -> Motion {
    let width = motion.channels();
    let values: Vec<f64> = to_take
        .iter()
        .flat_map(|&i| motion.frame(i).iter().copied())
        .collect();
    debug_assert_eq!(values.len(), to_take.len() * width);
    Motion::new(motion.frame_time(), width, values).expect("whole frames")
}

/// Builds Γ(from, to) aligned by DTW (band: a fraction of the longer take). `None` without a
/// take of at least 10 frames on each side.
pub fn build_dtw(
    skeleton: &Skeleton,
    joints: &[usize],
    from: &[&Motion],
    to: &[&Motion],
    names: (&str, &str, &str),
    settings: &BuildSettings,
    band: f64,
) -> Option<StyleDelta> {
    let long = |m: &&&Motion| m.len() >= 10;
    let (from, to): (Vec<&Motion>, Vec<&Motion>) = (
        from.iter().filter(long).copied().collect(),
        to.iter().filter(long).copied().collect(),
    );
    let reference = *from.first()?;
    to.first()?;
    let dim = 3 * joints.len();
    let movement = |m: &Motion| centred(&pose_rows(skeleton, joints, m), dim);
    let reference_movement = movement(reference);
    let onto = |m: &Motion| {
        let p = path(&reference_movement, &movement(m), dim, band);
        laid(m, &matched(&p, reference.len()))
    };
    let a: Vec<Motion> = from.iter().map(|m| onto(m)).collect();
    let b: Vec<Motion> = to.iter().map(|m| onto(m)).collect();
    let mut delta = average(skeleton, joints, &a, &b, names, settings);
    let mut pose = vec![0.0f64; reference.len() * dim];
    for m in &a {
        for (p, v) in pose.iter_mut().zip(pose_rows(skeleton, joints, m)) {
            *p += v / a.len() as f64;
        }
    }
    delta.dtw = Some(DtwReference {
        band,
        pose: pose.iter().map(|v| *v as f32).collect(),
    });
    Some(delta)
}
