//! The additive model recovers known offsets and applies them exactly.
use super::*;
use nalgebra::{UnitQuaternion, Vector3};

use crate::clip::Clip;
use crate::frame::Motion;
use crate::restyle::align::{self, Critical};
use crate::restyle::joints::rotation;
use crate::skeleton::euler::from_matrix_near;

fn clip(name: &str) -> Clip {
    Clip::read(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("replay/bandai")
            .join(name),
    )
    .unwrap()
}

/// Γ from a take to itself is zero, and so changes nothing; Γ from a take to a copy with
/// every changed channel offset by 10° is 10° (Euler) and applies exactly.
/// The walk, its joint map, the two joints offset and the build settings of the tests below.
fn offset_case() -> (
    Clip,
    crate::skeleton::canonical::CanonicalMap,
    Vec<usize>,
    BuildSettings,
) {
    let walk = clip("dataset-2_walk_masculine_002.bvh.gz");
    let map = crate::skeleton::canonical::CanonicalMaps::builtin()
        .resolve(&walk.skeleton)
        .unwrap();
    let settings = BuildSettings {
        critical: Critical::Minimum,
        cutoff_hz: 3.0,
        max_pairs: 4,
    };
    (walk, map, [1, 2].into(), settings)
}

/// The walk with every rotation channel of `joints` moved by 10 degrees, and those channels.
fn shifted_by_ten(walk: &Clip, joints: &[usize]) -> (Motion, Vec<usize>) {
    let sk = &walk.skeleton;
    let mut shifted = walk.motion.values().to_vec();
    let width = walk.motion.channels();
    let changed: Vec<usize> = joints
        .iter()
        .flat_map(|&j| {
            sk.joints()[j]
                .rotation_channels()
                .into_iter()
                .map(|(_, c)| c)
        })
        .collect();
    for t in 0..walk.motion.len() {
        for &c in &changed {
            shifted[t * width + c] += 10.0;
        }
    }
    let shifted = Motion::new(walk.motion.frame_time(), width, shifted).unwrap();
    (shifted, changed)
}

#[test]
fn a_take_against_itself_gives_no_offset() {
    let (walk, map, joints, settings) = offset_case();
    let sk = &walk.skeleton;
    let zero = build(
        sk,
        &joints,
        &[&walk.motion],
        &[&walk.motion],
        ("walk", "a", "a"),
        &settings,
    )
    .unwrap();
    assert!(zero.euler.iter().all(|v| v.abs() < 1e-4));
    assert!(zero.rotation.iter().all(|v| v.abs() < 1e-5));
    let same = zero
        .apply(sk, &map, &walk.motion, 1.0, Space::Euler)
        .unwrap();
    assert!(
        same.values()
            .iter()
            .zip(walk.motion.values())
            .all(|(a, b)| (a - b).abs() < 1e-3)
    );
}

#[test]
fn a_known_euler_offset_is_recovered_and_applied_at_full_and_half_weight() {
    let (walk, map, joints, settings) = offset_case();
    let sk = &walk.skeleton;
    let width = walk.motion.channels();
    let (shifted, changed) = shifted_by_ten(&walk, &joints);
    let delta = build(
        sk,
        &joints,
        &[&walk.motion],
        &[&shifted],
        ("walk", "a", "b"),
        &settings,
    )
    .unwrap();
    assert!(
        delta.euler.iter().all(|v| (v - 10.0).abs() < 1e-3),
        "{:?}",
        &delta.euler[..6]
    );
    let out = delta
        .apply(sk, &map, &walk.motion, 1.0, Space::Euler)
        .unwrap();
    for t in 0..out.len() {
        for c in 0..width {
            let want = shifted.frame(t)[c];
            assert!(
                (out.frame(t)[c] - want).abs() < 1e-2,
                "frame {t} channel {c}"
            );
        }
    }
    // Half the weight, half the Euler offset.
    let half = delta
        .apply(sk, &map, &walk.motion, 0.5, Space::Euler)
        .unwrap();
    let c = changed[0];
    assert!((half.frame(3)[c] - walk.motion.frame(3)[c] - 5.0).abs() < 1e-2);
}

/// In rotation space: a copy with every changed joint turned by a constant local rotation
/// gives that rotation as Γ, which lands on the copy.
#[test]
fn a_known_rotation_is_recovered_and_applied() {
    let (walk, map, joints, settings) = offset_case();
    let sk = &walk.skeleton;
    let width = walk.motion.channels();
    let turn = UnitQuaternion::from_scaled_axis(Vector3::new(0.2, -0.1, 0.15));
    let mut turned = walk.motion.values().to_vec();
    for t in 0..walk.motion.len() {
        let frame = &mut turned[t * width..(t + 1) * width];
        for &j in &joints {
            let q = rotation(sk, j, frame) * turn;
            let (axes, ch): (Vec<_>, Vec<usize>) =
                sk.joints()[j].rotation_channels().into_iter().unzip();
            let reference: Vec<f64> = ch.iter().map(|&c| frame[c]).collect();
            let e = from_matrix_near(&axes, q.to_rotation_matrix().matrix(), &reference);
            for (k, &c) in ch.iter().enumerate() {
                frame[c] = e[k];
            }
        }
    }
    let turned = Motion::new(walk.motion.frame_time(), width, turned).unwrap();
    let delta = build(
        sk,
        &joints,
        &[&walk.motion],
        &[&turned],
        ("walk", "a", "c"),
        &settings,
    )
    .unwrap();
    let out = delta
        .apply(sk, &map, &walk.motion, 1.0, Space::Rotation)
        .unwrap();
    for t in (0..out.len()).step_by(17) {
        for &j in &joints {
            let got = rotation(sk, j, out.frame(t));
            let want = rotation(sk, j, turned.frame(t));
            assert!(got.angle_to(&want) < 1e-4, "frame {t} joint {j}");
        }
    }
}

/// Takes too short to align are refused, not sliced out of range.
#[test]
fn interpolating_a_take_too_short_to_align_is_an_error() {
    let walk = clip("dataset-2_walk_masculine_002.bvh.gz");
    let width = walk.motion.channels();
    for n in [0, 1, 5] {
        let short = Motion::new(
            walk.motion.frame_time(),
            width,
            walk.motion.values()[..n * width].to_vec(),
        )
        .unwrap();
        for (a, b) in [(&short, &walk.motion), (&walk.motion, &short)] {
            let got = interpolate(&walk.skeleton, a, b, 0.5, Critical::Minimum);
            assert!(matches!(got, Err(RestyleError::TooShort(_))), "{n} frames");
        }
    }
}

/// DTW alignment: Γ from the walk to a copy played twice as slowly with every changed channel
/// (both legs) offset by 10° is 10° (the copy's frames are matched to the walk's whatever their
/// timing), and applying it to the walk adds the 10°.
#[test]
fn dtw_alignment_recovers_an_offset_through_a_change_of_timing() {
    let walk = clip("dataset-2_walk_masculine_002.bvh.gz");
    let sk = &walk.skeleton;
    let map = crate::skeleton::canonical::CanonicalMaps::builtin()
        .resolve(sk)
        .unwrap();
    use crate::skeleton::canonical::CanonicalJoint as J;
    let joints: Vec<usize> = [
        J::LeftUpperLeg,
        J::LeftLowerLeg,
        J::RightUpperLeg,
        J::RightLowerLeg,
    ]
    .iter()
    .map(|&j| map.get(j).unwrap())
    .collect();
    let width = walk.motion.channels();
    let changed = sk.rotation_channels_of(&joints);
    // Twice as slow: frame t of the walk is frame 2t of the copy.
    let slow = align::warp_to_length(sk, &walk.motion, 2 * walk.motion.len() - 1);
    let mut values = slow.values().to_vec();
    for t in 0..slow.len() {
        for &c in &changed {
            values[t * width + c] += 10.0;
        }
    }
    let shifted = Motion::new(slow.frame_time(), width, values).unwrap();
    let settings = BuildSettings {
        critical: Critical::None,
        cutoff_hz: 3.0,
        max_pairs: 4,
    };
    let delta = build_dtw(
        sk,
        &joints,
        &[&walk.motion],
        &[&shifted],
        ("walk", "a", "b"),
        &settings,
        0.3,
    )
    .unwrap();
    assert_eq!(delta.frames(), walk.motion.len());
    delta.validate().unwrap();
    // Matched frame to frame, the slower copy's in-between frames may take the place of the
    // walk's own (half a walk frame off, which in the legs' fastest swing is degrees): Γ is
    // 10° at the median within a tenth of a degree, and on average within half a degree.
    let mut errors: Vec<f64> = delta
        .euler
        .iter()
        .map(|v| (*v as f64 - 10.0).abs())
        .collect();
    errors.sort_by(f64::total_cmp);
    let median = errors[errors.len() / 2];
    let mean = delta.euler.iter().map(|v| *v as f64).sum::<f64>() / delta.euler.len() as f64;
    assert!(
        median < 0.1 && (mean - 10.0).abs() < 0.5,
        "median error {median}, mean {mean}"
    );
    let out = delta
        .apply(sk, &map, &walk.motion, 1.0, Space::Euler)
        .unwrap();
    assert_eq!(out.len(), walk.motion.len());
    let mut added = 0.0;
    for t in 0..out.len() {
        for &c in &changed {
            added +=
                (out.frame(t)[c] - walk.motion.frame(t)[c]) / (out.len() * changed.len()) as f64;
        }
    }
    assert!((added - 10.0).abs() < 1.0, "{added}° added on average");
}
