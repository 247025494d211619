//! The additive model recovers known offsets and applies them exactly.
use super::*;
use crate::clip::Clip;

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
#[test]
fn a_known_offset_is_recovered_and_applied() {
    let walk = clip("dataset-2_walk_masculine_002.bvh.gz");
    let sk = &walk.skeleton;
    let map = crate::skeleton::canonical::CanonicalMaps::builtin()
        .resolve(sk)
        .unwrap();
    let joints: Vec<usize> = [1, 2].into();
    let settings = BuildSettings {
        critical: Critical::Minimum,
        cutoff_hz: 3.0,
        max_pairs: 4,
    };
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
    // In rotation space: a copy with every changed joint turned by a constant local
    // rotation gives that rotation as Γ, which lands on the copy.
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
    let delta = build(
        sk,
        &joints,
        &[&walk.motion],
        &[&shifted],
        ("walk", "a", "b"),
        &settings,
    )
    .unwrap();
    // Half the weight, half the Euler offset.
    let half = delta
        .apply(sk, &map, &walk.motion, 0.5, Space::Euler)
        .unwrap();
    let c = changed[0];
    assert!((half.frame(3)[c] - walk.motion.frame(3)[c] - 5.0).abs() < 1e-2);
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
