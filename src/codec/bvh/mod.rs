//! BVH (Biovision Hierarchy) text: parse from bytes, write to any `io::Write`. No I/O inside.
//!
//! Written by us because the published crates panic on real exporter output or store `f32`.
//! The reader accepts what real exporters produce:
//! - `ROOT` with any name (several roots too), `JOINT`, `End Site` in any case, keywords in any
//!   case, names with spaces or colons (`mixamorig:Hips`), `{` on the name's line or the next;
//! - `CHANNELS` with 0 to 6 channels in any order per joint;
//! - tabs or spaces, LF or CRLF, a UTF-8 byte-order mark;
//! - `Frames:` / `Frame Time:` with loose spacing, values like `.0083333`;
//! - motion rows wrapped across lines (a row must still end at a line end);
//! - a `Frames:` count that is off: the rows present are kept and a
//!   [`BvhWarning::FrameCountMismatch`] is reported, unless far fewer rows are present than
//!   declared (see [`FrameCountPolicy`]).
//!
//! Values are `f64`. Every error is a [`BvhError`] with line, column and joint; nothing panics
//! on any input. The writer round-trips: with [`Precision::Exact`],
//! `parse(write(clip)) == clip` bit for bit; with the default six decimals, every value comes
//! back rounded to six decimals.

mod cursor;
mod document;
mod error;
mod motion;
mod parse;
mod words;
mod write;

pub use document::{Bvh, FrameCountPolicy, ParseOptions};
pub(crate) use error::quote;
pub use error::{BvhError, BvhErrorKind, BvhWarning};
pub use motion::{MAX_FRAME_TIME, MIN_FRAME_TIME};
pub use write::{Precision, WriteOptions, to_string, write};

/// Parses BVH text with the default options.
pub fn parse(text: &str) -> Result<Bvh, BvhError> {
    parse_bytes(text.as_bytes())
}

/// Parses BVH bytes (ASCII or UTF-8, with or without a byte-order mark) with default options.
pub fn parse_bytes(bytes: &[u8]) -> Result<Bvh, BvhError> {
    parse_with(bytes, &ParseOptions::default())
}

/// Parses BVH bytes with the given options.
pub fn parse_with(bytes: &[u8], options: &ParseOptions) -> Result<Bvh, BvhError> {
    parse::parse(bytes, options)
}

#[cfg(test)]
mod tests;
