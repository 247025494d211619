//! The model file's framing constants and its errors.

pub(super) const MAGIC: &[u8; 8] = b"MOTIFMDL";
/// The model file format this build writes. Version 2 added the optional nearest-neighbour
/// references and neural forest, version 3 the optional style transfer networks, version 4 the
/// training clips' scores (familiarity), version 5 the optional style part; files of versions
/// 1 to 4 still load.
pub const FORMAT_VERSION: u32 = 5;
/// The most a model file's body may expand to (the shipped default's is 8 MiB).
pub const MAX_BODY: u64 = 512 << 20;
/// The oldest format this build reads.
pub const OLDEST_VERSION: u32 = 1;
pub(super) const HEADER: usize = 8 + 4 + 8 + 4;

/// A model file that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ModelFileError {
    /// The file could not be read or written.
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// The file does not start with `MOTIFMDL`.
    #[error("not a motif model file (no MOTIFMDL header)")]
    NotAModel,
    /// The file is of another format version.
    #[error(
        "model format version {found}; this motif reads version {supported} (retrain or use a matching motif)"
    )]
    Version {
        /// The file's version.
        found: u32,
        /// The version this build reads.
        supported: u32,
    },
    /// The file is shorter than its header says.
    #[error("model file truncated: body has {found} of {expected} bytes")]
    Truncated {
        /// Bytes the header promises.
        expected: u64,
        /// Bytes present.
        found: u64,
    },
    /// The body's checksum does not match.
    #[error("model file corrupted: checksum {found:08x}, header says {expected:08x}")]
    Checksum {
        /// The header's CRC-32.
        expected: u32,
        /// The body's CRC-32.
        found: u32,
    },
    /// The body passed the checksum but does not decode into valid models.
    #[error("model file body is invalid: {0}")]
    Invalid(String),
}
