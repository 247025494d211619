//! Euler angles in any BVH channel order ⇄ rotation matrices and quaternions.
//!
//! BVH rotations are intrinsic in listed order: for axes `(a, b, c)` and angles `(α, β, γ)`,
//! `R = R_a(α) · R_b(β) · R_c(γ)`. [`to_matrix`] builds that product; [`from_matrix`] inverts
//! it for any of the six Tait-Bryan orders, choosing `γ = 0` at gimbal lock. [`nearest_turn`]
//! moves an angle by whole turns next to a reference, so converted angles stay continuous.

use nalgebra::{Matrix3, Rotation3, UnitQuaternion};

use super::Axis;
use super::kinematics::axis_rotation;

/// The rotation `R_a0(angles[0]) · R_a1(angles[1]) · …` (degrees, intrinsic, listed order).
pub fn to_matrix(axes: &[Axis], angles: &[f64]) -> Matrix3<f64> {
    axes.iter()
        .zip(angles)
        .fold(Matrix3::identity(), |r, (&axis, &angle)| {
            r * axis_rotation(axis, angle)
        })
}

/// The axis missing from two distinct axes.
fn third(a: Axis, b: Axis) -> Axis {
    [Axis::X, Axis::Y, Axis::Z]
        .into_iter()
        .find(|c| *c != a && *c != b)
        .unwrap_or(Axis::Z)
}

/// Euler angles (degrees) in the order `axes` (1 to 3 distinct axes) for the rotation `m`.
///
/// With three axes the result reproduces `m` exactly (up to rounding). With fewer, the rotation
/// is assumed to be about those axes only, as it is when it came from such channels.
pub fn from_matrix(axes: &[Axis], m: &Matrix3<f64>) -> [f64; 3] {
    match *axes {
        [] => [0.0; 3],
        [a] => {
            let (j, k) = ((a.index() + 1) % 3, (a.index() + 2) % 3);
            // R_a(θ) has cos θ at (j, j) and sin θ at (k, j).
            [m[(k, j)].atan2(m[(j, j)]).to_degrees(), 0.0, 0.0]
        }
        [a, b] => {
            let angles = tait_bryan(a, b, third(a, b), m);
            [angles[0], angles[1], 0.0]
        }
        [a, b, c, ..] => tait_bryan(a, b, c, m),
    }
}

/// Tait-Bryan angles for `R = R_a(α) R_b(β) R_c(γ)`, all axes distinct.
fn tait_bryan(a: Axis, b: Axis, c: Axis, m: &Matrix3<f64>) -> [f64; 3] {
    let (i, j, k) = (a.index(), b.index(), c.index());
    // +1 for the cyclic orders XYZ, YZX, ZXY; -1 for the others.
    let s = if (j + 3 - i) % 3 == 1 { 1.0 } else { -1.0 };
    let sin_beta = (s * m[(i, k)]).clamp(-1.0, 1.0);
    let beta = sin_beta.asin();
    let (alpha, gamma) = if sin_beta.abs() < 1.0 - 1e-12 {
        (
            (-s * m[(j, k)]).atan2(m[(k, k)]),
            (-s * m[(i, j)]).atan2(m[(i, i)]),
        )
    } else {
        // Gimbal lock: only α ± γ is defined; take γ = 0.
        ((s * m[(k, j)]).atan2(m[(j, j)]), 0.0)
    };
    [alpha.to_degrees(), beta.to_degrees(), gamma.to_degrees()]
}

/// The quaternion of a rotation matrix.
pub fn quaternion(m: &Matrix3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*m))
}

/// Spherical interpolation from `a` (t = 0) to `b` (t = 1) along the shorter arc.
pub fn slerp(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>, t: f64) -> UnitQuaternion<f64> {
    let (qa, mut qb) = (a.into_inner(), b.into_inner());
    let mut dot = qa.dot(&qb);
    if dot < 0.0 {
        qb = -qb;
        dot = -dot;
    }
    if dot > 0.9995 {
        // Nearly parallel: normalised linear interpolation is exact to rounding here.
        return UnitQuaternion::new_normalize(qa * (1.0 - t) + qb * t);
    }
    let theta = dot.clamp(-1.0, 1.0).acos();
    let (wa, wb) = (((1.0 - t) * theta).sin(), (t * theta).sin());
    UnitQuaternion::new_normalize((qa * wa + qb * wb) / theta.sin())
}

/// `angle` plus the whole number of turns (360°) that brings it nearest to `reference`.
#[inline]
pub fn nearest_turn(angle: f64, reference: f64) -> f64 {
    let d = reference - angle;
    if d.abs() < 179.0 {
        // Within half a turn the rounding gives ±0 (the sign of `d`): the same sum, without
        // the call to `round` that most frames would pay for nothing.
        return angle + 0.0f64.copysign(d);
    }
    angle + 360.0 * (d / 360.0).round()
}

/// Euler angles (degrees, order `axes`) of `m` on the branch nearest `reference`: a
/// three-axis Tait-Bryan rotation has two angle triples, `(α, β, γ)` and
/// `(α + 180, 180 − β, γ + 180)`; each angle is also moved by whole turns next to the reference.
/// Use it to keep channels continuous when a rotation is changed a little.
pub fn from_matrix_near(axes: &[Axis], m: &Matrix3<f64>, reference: &[f64]) -> [f64; 3] {
    let n = axes.len().min(3).min(reference.len());
    let near = |angles: [f64; 3]| {
        let mut out = angles;
        for k in 0..n {
            out[k] = nearest_turn(angles[k], reference[k]);
        }
        let distance: f64 = (0..n).map(|k| (out[k] - reference[k]).abs()).sum();
        (out, distance)
    };
    let first = from_matrix(axes, m);
    let (a, da) = near(first);
    if axes.len() < 3 {
        return a;
    }
    let (b, db) = near([first[0] + 180.0, 180.0 - first[1], first[2] + 180.0]);
    if db < da { b } else { a }
}

/// The heading of rotation `m` about world axis `up` (0 = x, 1 = y, 2 = z), in radians: the
/// angle of its twist about `up` in the swing-twist split `R = swing · twist`, which varies
/// smoothly with `m` (unlike the angle of any one local axis, which jumps when that axis
/// points up).
pub fn heading(m: &Matrix3<f64>, up: usize) -> f64 {
    let q = quaternion(m);
    let v = q.as_ref().imag();
    2.0 * v[up].atan2(q.as_ref().w)
}

/// The rotation by `radians` about world axis `up` (right-handed).
pub fn about_up(up: usize, radians: f64) -> Matrix3<f64> {
    let mut axis = nalgebra::Vector3::zeros();
    axis[up] = 1.0;
    *Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), radians).matrix()
}

/// An angle difference wrapped into `[-180, 180]` degrees.
pub fn wrap_degrees(delta: f64) -> f64 {
    delta - 360.0 * (delta / 360.0).round()
}

#[cfg(test)]
mod tests {
    use super::*;
    use Axis::*;

    proptest::proptest! {
        /// The shortcut within half a turn gives what rounding gives, to the bit (signed zeros
        /// included), for angles near and far apart.
        #[test]
        fn nearest_turn_is_the_rounded_sum_to_the_bit(
            angle in proptest::prop_oneof![-1e4..1e4f64, proptest::num::f64::ANY, proptest::strategy::Just(-0.0)],
            step in proptest::prop_oneof![-200.0..200.0f64, -1e5..1e5f64, proptest::strategy::Just(0.0)],
        ) {
            let reference = angle + step;
            let rounded = angle + 360.0 * ((reference - angle) / 360.0).round();
            proptest::prop_assert_eq!(nearest_turn(angle, reference).to_bits(), rounded.to_bits());
        }
    }

    #[test]
    fn heading_is_the_turn_about_up_and_turns_with_the_body() {
        for up in 0..3 {
            let pose = about_up((up + 1) % 3, 0.2) * about_up((up + 2) % 3, -1.4);
            for degrees in [-170.0, -45.0, 0.0, 30.0, 120.0] {
                let turn = about_up(up, f64::to_radians(degrees));
                let h = heading(&turn, up).to_degrees();
                assert!(wrap_degrees(h - degrees).abs() < 1e-9, "{up} {degrees} {h}");
                // Turning any pose turns its heading by the same angle.
                let h = (heading(&(turn * pose), up) - heading(&pose, up)).to_degrees();
                assert!(wrap_degrees(h - degrees).abs() < 1e-9, "{up} {degrees} {h}");
            }
        }
    }

    #[test]
    fn the_near_branch_is_the_same_rotation_next_to_the_reference() {
        for axes in ORDERS {
            // A reference on the other branch of the same rotation, plus a turn.
            let angles = [30.0, 40.0, -50.0];
            let m = to_matrix(&axes, &angles);
            let other = [30.0 + 180.0 + 360.0, 180.0 - 40.0, -50.0 + 180.0];
            assert!((to_matrix(&axes, &other) - m).norm() < 1e-9);
            let near = from_matrix_near(&axes, &m, &[570.0, 139.0, 131.0]);
            assert!((to_matrix(&axes, &near) - m).norm() < 1e-9);
            for (x, y) in near.iter().zip(other) {
                assert!((x - y).abs() < 1e-6, "{axes:?}: {near:?} vs {other:?}");
            }
            let plain = from_matrix_near(&axes, &m, &[29.0, 41.0, -49.0]);
            for (x, y) in plain.iter().zip(angles) {
                assert!((x - y).abs() < 1e-6);
            }
        }
    }

    const ORDERS: [[Axis; 3]; 6] = [
        [X, Y, Z],
        [X, Z, Y],
        [Y, X, Z],
        [Y, Z, X],
        [Z, X, Y],
        [Z, Y, X],
    ];

    #[test]
    fn from_matrix_inverts_to_matrix_in_every_order_including_gimbal_lock() {
        let samples = [
            [10.0, 20.0, 30.0],
            [-170.0, 80.0, 95.0],
            [179.0, -89.0, -179.0],
            [45.0, 90.0, 10.0],
            [45.0, -90.0, 10.0],
            [0.0, 0.0, 0.0],
        ];
        for order in ORDERS {
            for angles in samples {
                let m = to_matrix(&order, &angles);
                let back = from_matrix(&order, &m);
                let m2 = to_matrix(&order, &back);
                assert!((m - m2).norm() < 1e-9, "{order:?} {angles:?} -> {back:?}");
                if angles[1].abs() < 89.0 {
                    for (a, b) in angles.iter().zip(back) {
                        assert!((a - b).abs() < 1e-9, "{order:?} {angles:?} -> {back:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn fewer_axes_and_helpers() {
        for axis in [X, Y, Z] {
            let m = to_matrix(&[axis], &[-123.0]);
            assert!((from_matrix(&[axis], &m)[0] + 123.0).abs() < 1e-9);
        }
        let m = to_matrix(&[Z, X], &[30.0, -40.0]);
        let back = from_matrix(&[Z, X], &m);
        assert!((back[0] - 30.0).abs() < 1e-9 && (back[1] + 40.0).abs() < 1e-9);
        assert_eq!(nearest_turn(-179.0, 179.0), 181.0);
        assert_eq!(wrap_degrees(350.0), -10.0);
        let a = quaternion(&to_matrix(&[Y], &[10.0]));
        let b = quaternion(&to_matrix(&[Y], &[50.0]));
        let mid = slerp(&a, &b, 0.25).to_rotation_matrix().into_inner();
        assert!((from_matrix(&[Y], &mid)[0] - 20.0).abs() < 1e-9);
    }
}
