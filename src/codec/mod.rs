//! Codecs: bytes ⇄ values, no I/O. Files and sockets are opened by the caller.

pub mod bvh;
