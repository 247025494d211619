//! A clip file's bytes: gzip recognised by its magic bytes, read in bounded pieces.

use std::io::{BufRead, Read};
use std::path::Path;

use super::error::ClipError;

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
