//! The additive style model (METHOD.md §4, thesis eq. 6.3–6.9) and the interpolation baseline
//! (eq. 6.10).
//!
//! From aligned training takes of one action in styles r1 and r2, the style difference
//! `Γ(r1, r2) = Y[k, r2] − Y[k, r1]`, averaged over the available pairs of takes and low-pass
//! filtered; applied to a new take as `T(Y) = Y + w·Γ` after aligning Γ to it. Only the
//! configured joints change (default: spine, chest, arms and legs; not the hips, neck, head or
//! toes, as in the thesis).
//!
//! Alignment: every take is cut at its critical feature(s) ([`super::align`]) and warped
//! piecewise onto a template timeline (the takes' mean piece lengths), so Γ is a sequence of
//! template frames. To apply it, Γ is warped back onto the new take's own timeline (cut at its
//! own features), so the output keeps the input's length, rate and timing.
//!
//! Γ per gait cycle (the default) is built in [`super::cycle`].
//!
//! Two spaces:
//! - **Euler** (the thesis's): Γ is the per-channel difference of the Euler angles (wrapped to
//!   ±180°), added to the input's angles.
//! - **Rotation**: Γ is a per-joint rotation offset `q_r1⁻¹ · q_r2` (averaged as unit
//!   quaternions, stored and filtered as rotation vectors), applied as
//!   `q_out = q_in · exp(w · log Γ)`: no gimbal artefacts, and `w` scales the rotation angle.

mod delta;
mod dtw;
mod interpolate;
mod piecewise;

pub use delta::{
    DEFAULT_JOINTS, DeltaJoint, DtwReference, LIVE_WEIGHTS, RestyleError, Space, StyleDelta,
    check_live_weight,
};
pub use dtw::build_dtw;
pub use interpolate::interpolate;
pub use piecewise::{BuildSettings, build};

#[cfg(test)]
mod tests;
