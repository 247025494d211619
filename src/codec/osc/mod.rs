//! The OSC wire format of motif's input and output (`docs/PROTOCOL.md`): bytes in, typed messages
//! out; typed messages in, bytes out. No I/O: sockets live in the engine.
//!
//! `/motif/frame ,si f…` (performer, frame number, one float per channel in the performer's
//! skeleton channel order), `/motif/markers ,si f…` (x, y, z per marker) and
//! `/motif/style ,sssf` (performer, from, to, weight) and `/motif/skeleton ,ss` (performer, its
//! hierarchy as BVH or ASF text). [`decode_with`] reads frames in place
//! from the datagram ([`FrameRef`]) and takes everything else through `rosc` ([`decode`], which
//! builds an owned packet per datagram); encoding writes into the caller's buffer.

mod decode;
mod encode;
mod style;
mod view;

pub use decode::{
    Decoded, FRAME_ADDRESS, FrameMessage, MARKERS_ADDRESS, Rejection, SKELETON_ADDRESS,
    STYLE_ADDRESS, SkeletonMessage, decode, seconds_timetag, timetag_seconds,
};
pub use encode::{
    encode_frame, encode_frame_into, encode_markers, encode_markers_into, encode_skeleton,
    encode_style, encode_style_into,
};
pub use style::StyleCommand;
pub use view::{FrameRef, Part, decode_with};
