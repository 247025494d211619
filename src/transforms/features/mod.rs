//! Features: what the models see of each frame.
//!
//! Four kinds, chosen by [`FeatureConfig::kind`], over a set of canonical joints
//! ([`JointSelection`]: `lower7`, `all`, or a list). Velocities at frame `t` use frames `t−1`
//! and `t` (causal), so the first frame of a stream has none; with the thesis's forward
//! difference `v[t] = fr·(x[t+1] − x[t])` (eq. 3.6–3.10) our row `t` is its `v[t−1]`.
//!
//! - **thesis**: per joint, the velocity of each Euler rotation channel,
//!   `fr · wrap(θ[t] − θ[t−1])` in deg/s (`wrap` into ±180°, so crossing ±180° gives no spike);
//!   and for the hips the velocity of its global position `fr · (D[t] − D[t−1])` in cm/s
//!   (composed through any dummy root). Columns `hips.vel_zrot`, `hips.vel_xpos`, …
//! - **rotvec**: per joint, the angular velocity `fr · log(R[t−1]ᵀ · R[t])` of its local
//!   rotation, in deg/s about the joint's own axes: no Euler order or wrap-around artefacts.
//!   Columns `left_foot.angvel_x`, …
//! - **position**: per joint (hips excluded), its position relative to the hips in a
//!   heading-aligned body frame (right = hip-to-hip across, projected level; up = world up;
//!   forward = up × right), divided by the leg length (hip→knee→ankle, mean of both legs,
//!   measured on the first frame), and the velocity of that in leg lengths per second. The same
//!   numbers for any skeleton size, naming, heading or rotation order. Columns
//!   `left_foot.pos_right`, `left_foot.vel_fwd`, …
//! - **velocity**: the position kind's velocities alone, and `feet.min_speed`, the world speed
//!   of the slower foot (leg lengths/s): near zero while a foot is planted, as through all of a
//!   walk, and well above it in a run's or a jump's flight. The positions are left out because
//!   they carry the rig (each puts its root and hip joints elsewhere), while the velocities
//!   agree across rigs.
//!
//! With [`FeatureConfig::heading`] `hips` (thesis kind), the hips' channels are replaced by the
//! velocities of the Euler angles (same order) of `Yaw(−h)·R`, its global rotation with its
//! heading `h` (the twist about the vertical) taken out, its position velocity is turned by
//! `Yaw(−h)`, and `hips.vel_heading` = `fr · wrap(h[t] − h[t−1])` is added: the same rows
//! whichever way the performer walks.
//!
//! Optional extras ([`FeatureConfig::root`], [`FeatureConfig::body`]):
//! - `root.speed` (horizontal speed of the hips) and `root.vel_up` (vertical velocity): cm/s in
//!   thesis and rotvec modes, leg lengths/s in position and velocity modes. Never absolute
//!   positions or header offsets, which leak the capture session (MANIFEST caveats).
//! - `body.mean_speed`: the mean over the joints of each joint's speed, the norm of its
//!   velocity vector (eq. 3.13); `body.net_velocity`: their sum, Φ (eq. 5.3–5.4).

mod config;
mod extract;

pub use config::{
    Column, FeatureConfig, FeatureError, FeatureKind, HeadingFrame, JointSelection, Unit,
};
pub use extract::FeatureExtractor;
