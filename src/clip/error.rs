//! Why a clip file could not be read.

use std::path::PathBuf;

use crate::codec::bvh::BvhError;

/// A clip file that could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ClipError {
    /// The file could not be opened or read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The file starts like gzip but does not decompress.
    #[error("{}: not a valid gzip stream: {source}", path.display())]
    Gzip {
        /// The file.
        path: PathBuf,
        /// The decompressor's error.
        source: std::io::Error,
    },
    /// The file holds, or decompresses to, more than the limit ([`max_decompressed`](super::max_decompressed)).
    #[error(
        "{}: {} more than {limit} bytes, the limit for a clip; set MOTIF_MAX_INPUT_BYTES to \
         take more",
        path.display(),
        if *gzipped { "decompresses to" } else { "holds" }
    )]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// The limit, in bytes.
        limit: u64,
        /// Whether the file is gzipped.
        gzipped: bool,
    },
    /// A line longer than [`MAX_LINE`](super::MAX_LINE): no clip has one.
    #[error(
        "{}:{line}: a line longer than {limit} bytes (a clip's longest is a frame of values); \
         is this the right file?",
        path.display()
    )]
    LineTooLong {
        /// The file.
        path: PathBuf,
        /// The line (from 1).
        line: usize,
        /// The limit, in bytes.
        limit: usize,
    },
    /// A cut's span holds fewer than two of the take's frames.
    #[error(
        "{}: the cut {start_s} s .. {end_s} s holds fewer than two of its frames (it lasts \
         {duration_s:.3} s)",
        path.display()
    )]
    Span {
        /// The file.
        path: PathBuf,
        /// The cut's start, seconds.
        start_s: f64,
        /// The cut's end, seconds.
        end_s: f64,
        /// How long the take is, seconds.
        duration_s: f64,
    },
    /// The ASF or AMC text is malformed; displays as `file:line:col: message`, naming the
    /// file the error is in.
    #[error("{}:{error}", path.display())]
    Acclaim {
        /// The file.
        path: PathBuf,
        /// Where and what.
        error: crate::codec::acclaim::AcclaimError,
    },
    /// No ASF skeleton was found for an AMC file.
    #[error(
        "{}: an AMC file needs its ASF skeleton; none was found beside it ({found} ASF files \
         in its folder, none named like it); give it with --asf",
        path.display()
    )]
    NoAsf {
        /// The AMC file.
        path: PathBuf,
        /// How many ASF files its folder has.
        found: usize,
    },
    /// The BVH text is malformed; displays as `file:line:col: message`.
    #[error("{}:{error}", path.display())]
    Bvh {
        /// The file.
        path: PathBuf,
        /// Where and what.
        error: BvhError,
    },
}
