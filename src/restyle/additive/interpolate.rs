//! The interpolation baseline (METHOD.md §4, thesis eq. 6.10).

use super::delta::RestyleError;
use crate::frame::Motion;
use crate::restyle::align::{self, Critical};
use crate::skeleton::Skeleton;

/// The interpolation baseline (eq. 6.10): `(w₁·Y₁ + w₂·Y₂) / (w₁ + w₂)` of a take and a
/// target-style take aligned to it (piecewise, at the same critical features); rotations by
/// slerp, positions linearly, with `w = w₂ / (w₁ + w₂)`.
pub fn interpolate(
    skeleton: &Skeleton,
    take: &Motion,
    target: &Motion,
    weight: f64,
    critical: Critical,
) -> Result<Motion, RestyleError> {
    for m in [take, target] {
        if m.len() < 10 {
            return Err(RestyleError::TooShort(m.len()));
        }
    }
    let cut = |m: &Motion| align::cuts(&align::net_angular_velocity(skeleton, m), critical);
    let (ct, cg) = (cut(take), cut(target));
    if ct.len() != cg.len() {
        return Err(RestyleError::Cuts {
            expected: ct.len(),
            found: cg.len(),
        });
    }
    let aligned = align::piecewise(
        skeleton,
        target,
        &cg,
        &align::piece_lengths(take.len(), &ct),
    );
    let interpolator = crate::transforms::resample::Interpolator::new(skeleton);
    let width = take.channels();
    let mut values = Vec::with_capacity(take.len() * width);
    let mut out = vec![0.0; width];
    for t in 0..take.len() {
        interpolator.interpolate(
            take.frame(t),
            aligned.frame(t),
            weight.clamp(0.0, 1.0),
            &mut out,
        );
        values.extend_from_slice(&out);
    }
    Ok(Motion::new(take.frame_time(), width, values).expect("same shape"))
}
