//! Codecs: bytes ⇄ values, no I/O. Files and sockets are opened by the caller; nothing here
//! imports from above the ground layer (`skeleton`, `frame`).

pub mod acclaim;
pub mod bvh;
pub mod osc;
pub mod vicon;
