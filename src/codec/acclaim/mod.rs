//! Acclaim ASF/AMC text (CMU's and Vicon BodyBuilder's native format): the skeleton from the
//! `.asf`, the motion from the `.amc`, read into the same [`Skeleton`](crate::skeleton::Skeleton)
//! and [`Motion`](crate::frame::Motion) as BVH. No I/O inside.
//!
//! Written by us: the crates that read ASF/AMC stop at parsing, and motif needs the result as
//! BVH-style joints (see [`convert`] for how bones, `axis` frames and `dof` orders become
//! joints and Euler channels). The readers follow the Acclaim ASF 1.10 definition:
//! - `#` comments; spaces, tabs, commas and parentheses separate tokens; LF or CRLF; keywords
//!   in any case; bytes that are not UTF-8 are accepted (HDM05's headers have Latin-1 in them);
//! - `:units` `length` (a multiplier; lengths come out in centimetres taking the local unit as
//!   the inch) and `angle deg|rad`, which an AMC `:DEGREES` or `:RADIANS` overrides;
//! - `:root` with `order` (any mix of `tx ty tz rx ry rz`), `axis`, `position`, `orientation`;
//! - bones with `name`, `direction`, `length`, `axis a b c XYZ` (any order), `dof` (any subset
//!   of `rx ry rz`, any order); `id`, `limits`, `bodymass`, `cofmass` are read past;
//! - `:hierarchy` lines `parent child …`; bones that no line attaches to the root are left out;
//! - AMC frames: a frame number, then `bone v …` for every bone with degrees of freedom
//!   (names in any case, bones in any order).
//!
//! Every error is an [`AcclaimError`] with the file (ASF or AMC), line and column; nothing
//! panics on any input. AMC files do not carry a frame rate: the caller gives it
//! ([`DEFAULT_FRAME_TIME`] is CMU's and HDM05's 120 frames a second).

mod amc;
mod asf;
mod asf_reader;
pub mod convert;
mod error;
mod lines;

pub use amc::{Amc, Layout, parse_amc};
pub use asf::{Asf, Bone, Dof, Root};
pub use asf_reader::parse_asf;
pub use error::{AcclaimError, AcclaimErrorKind, AcclaimFile};

use crate::frame::Motion;
use crate::skeleton::Skeleton;

/// The frame time assumed for AMC files: 1/120 s, the rate of CMU's and HDM05's captures.
pub const DEFAULT_FRAME_TIME: f64 = 1.0 / 120.0;

/// Reads an ASF and an AMC captured on it into a skeleton and frames at `frame_time` seconds
/// a frame.
pub fn read(asf: &[u8], amc: &[u8], frame_time: f64) -> Result<(Skeleton, Motion), AcclaimError> {
    let asf = parse_asf(asf)?;
    let amc = parse_amc(amc, &asf)?;
    convert::to_motion(&asf, &amc, frame_time)
}

#[cfg(test)]
mod tests;
