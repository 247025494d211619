//! A clip: a skeleton, its frames and the file they came from.
//!
//! [`Clip::read`] opens `.bvh` and gzipped `.bvh.gz` files alike: gzip is recognised by its
//! magic bytes, not by the name, so a renamed file still reads.

use std::io::{BufRead, Read};
use std::path::{Path, PathBuf};

use nalgebra::Vector3;

use crate::codec::bvh::{self, BvhError, BvhWarning, ParseOptions, WriteOptions};
use crate::frame::Motion;
use crate::skeleton::Skeleton;
use crate::skeleton::kinematics::ForwardKinematics;

/// Motion capture read from one file.
#[derive(Debug, Clone, PartialEq)]
pub struct Clip {
    /// The hierarchy.
    pub skeleton: Skeleton,
    /// The frames (with `skeleton.channel_count()` values each) and frame time.
    pub motion: Motion,
    /// The file the clip was read from, if any.
    pub source: Option<PathBuf>,
    /// Oddities the reader accepted (see [`BvhWarning`]).
    pub warnings: Vec<BvhWarning>,
}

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
    /// The file holds, or decompresses to, more than the limit ([`max_decompressed`]).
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
    /// A line longer than [`MAX_LINE`]: no clip has one.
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
    /// The BVH text is malformed; displays as `file:line:col: message`.
    #[error("{}:{error}", path.display())]
    Bvh {
        /// The file.
        path: PathBuf,
        /// Where and what.
        error: BvhError,
    },
}

const GZIP_MAGIC: [u8; 2] = [0x1f, 0x8b];

/// The most a gzipped clip may decompress to by default: 1 GiB (the longest capture session
/// in `../shared/data` is under 100 MB of text).
pub const MAX_DECOMPRESSED: u64 = 1 << 30;

/// The most a gzipped clip may decompress to: `MOTIF_MAX_INPUT_BYTES` if set to a number of
/// bytes, else [`MAX_DECOMPRESSED`]. Before the limit an 18 MB file reached 3.5 GB.
pub fn max_decompressed() -> u64 {
    std::env::var("MOTIF_MAX_INPUT_BYTES")
        .ok()
        .and_then(|v| v.trim().parse().ok())
        .unwrap_or(MAX_DECOMPRESSED)
}

/// The longest line a clip's text may have: 8 MiB (a frame of 100,000 joints' channels is
/// about 3 MB of text).
pub const MAX_LINE: usize = 8 << 20;

/// How much is read at a time.
const PIECE: u64 = 1 << 20;

/// Reads a file's bytes, decompressing gzip when the file starts with gzip's magic bytes. It
/// reads in pieces of 1 MiB and stops with an error at the first line longer than
/// [`MAX_LINE`] or past [`max_decompressed`] bytes of text, so a file that is not a clip is
/// never read whole.
pub fn read_maybe_gzipped(path: &Path) -> Result<Vec<u8>, ClipError> {
    let io = |source| ClipError::Io {
        path: path.into(),
        source,
    };
    let file = std::fs::File::open(path).map_err(io)?;
    let size = file.metadata().map_err(io)?.len();
    read_text(
        std::io::BufReader::with_capacity(PIECE as usize, file),
        size,
        path,
    )
}

/// [`read_maybe_gzipped`] once the file is open: `file` holds `size` bytes (a guess is
/// enough) and errors name `path`.
pub fn read_text(mut file: impl BufRead, size: u64, path: &Path) -> Result<Vec<u8>, ClipError> {
    let io = |source| ClipError::Io {
        path: path.into(),
        source,
    };
    let gzipped = file.fill_buf().map_err(io)?.starts_with(&GZIP_MAGIC);
    let limit = max_decompressed();
    let guess = if gzipped {
        size.saturating_mul(6)
    } else {
        size
    };
    let mut text = Vec::with_capacity(usize::try_from(guess.min(limit)).unwrap_or(0));
    let mut source: Box<dyn Read + '_> = if gzipped {
        Box::new(flate2::read::MultiGzDecoder::new(file))
    } else {
        Box::new(file)
    };
    // Where the line being read starts.
    let mut line = 0;
    loop {
        let before = text.len();
        let read =
            (&mut source)
                .take(PIECE)
                .read_to_end(&mut text)
                .map_err(|source| match gzipped {
                    true => ClipError::Gzip {
                        path: path.into(),
                        source,
                    },
                    false => io(source),
                })?;
        if let Some(end) = text[before..].iter().rposition(|&b| b == b'\n') {
            line = before + end + 1;
        }
        if text.len() - line > MAX_LINE {
            return Err(ClipError::LineTooLong {
                path: path.into(),
                line: 1 + text[..line].iter().filter(|&&b| b == b'\n').count(),
                limit: MAX_LINE,
            });
        }
        if text.len() as u64 > limit {
            return Err(ClipError::TooLarge {
                path: path.into(),
                limit,
                gzipped,
            });
        }
        if read == 0 {
            return Ok(text);
        }
    }
}

impl Clip {
    /// Reads a `.bvh` or `.bvh.gz` file with the default reader options.
    pub fn read(path: impl AsRef<Path>) -> Result<Clip, ClipError> {
        Clip::read_with(path, &ParseOptions::default())
    }

    /// Reads a `.bvh` or `.bvh.gz` file.
    pub fn read_with(path: impl AsRef<Path>, options: &ParseOptions) -> Result<Clip, ClipError> {
        let path = path.as_ref();
        let bytes = read_maybe_gzipped(path)?;
        let parsed = bvh::parse_with(&bytes, options).map_err(|error| ClipError::Bvh {
            path: path.into(),
            error,
        })?;
        Ok(Clip::from_bvh(parsed, Some(path.into())))
    }

    /// A clip from parsed BVH.
    pub fn from_bvh(parsed: bvh::Bvh, source: Option<PathBuf>) -> Clip {
        Clip {
            skeleton: parsed.skeleton,
            motion: parsed.motion,
            source,
            warnings: parsed.warnings,
        }
    }

    /// The file name without folders, or `""` for a clip not read from a file.
    pub fn file_name(&self) -> &str {
        self.source
            .as_deref()
            .and_then(Path::file_name)
            .and_then(|n| n.to_str())
            .unwrap_or("")
    }

    /// Writes the clip as BVH.
    pub fn write(&self, out: impl std::io::Write, options: &WriteOptions) -> std::io::Result<()> {
        bvh::write(out, &self.skeleton, &self.motion, options)
    }

    /// The global position of `joint` in every frame, composed through all its ancestors (so a
    /// dummy root above the hips, such as Bandai's `joint_Root` or CC's `RL_BoneRoot`, moves it).
    pub fn trajectory(&self, joint: usize) -> Vec<Vector3<f64>> {
        let fk = ForwardKinematics::new(&self.skeleton);
        self.motion
            .frames()
            .map(|frame| fk.solve_joint(frame, joint).1)
            .collect()
    }
}

/// Total length of a path: the sum of distances between consecutive points.
pub fn path_length(points: &[Vector3<f64>]) -> f64 {
    points.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    const TEXT: &str = "HIERARCHY\nROOT R\n{\n OFFSET 0 0 0\n CHANNELS 1 Zposition\n \
        JOINT H\n {\n  OFFSET 0 90 0\n  CHANNELS 1 Xposition\n }\n}\nMOTION\nFrames: 3\n\
        Frame Time: 0.5\n0 0\n3 4\n3 4\n";

    #[test]
    fn reads_plain_and_gzipped_files_alike_and_composes_the_dummy_root() {
        let dir = tempfile::tempdir().unwrap();
        let plain = dir.path().join("a.bvh");
        std::fs::write(&plain, TEXT).unwrap();
        // A gzipped file with a misleading name still reads.
        let gz = dir.path().join("b.bvh");
        let mut encoder =
            flate2::write::GzEncoder::new(std::fs::File::create(&gz).unwrap(), Default::default());
        encoder.write_all(TEXT.as_bytes()).unwrap();
        encoder.finish().unwrap();
        let a = Clip::read(&plain).unwrap();
        let b = Clip::read(&gz).unwrap();
        assert_eq!(
            (a.skeleton.clone(), a.motion.clone()),
            (b.skeleton, b.motion)
        );
        assert_eq!(a.file_name(), "a.bvh");
        let path = a.trajectory(1);
        assert_eq!(path[1], Vector3::new(4.0, 90.0, 3.0));
        assert_eq!(path_length(&path), 5.0);
    }

    #[test]
    fn errors_carry_the_path() {
        let dir = tempfile::tempdir().unwrap();
        let bad = dir.path().join("bad.bvh");
        std::fs::write(&bad, "HIERARCHY\nROOT\n").unwrap();
        let message = Clip::read(&bad).unwrap_err().to_string();
        assert!(
            message.ends_with("bad.bvh:2:5: missing joint name"),
            "{message}"
        );
        let gz = dir.path().join("bad.bvh.gz");
        std::fs::write(&gz, [0x1f, 0x8b, 1, 2, 3]).unwrap();
        assert!(matches!(Clip::read(&gz), Err(ClipError::Gzip { .. })));
        assert!(matches!(
            Clip::read(dir.path().join("none")),
            Err(ClipError::Io { .. })
        ));
    }
}
