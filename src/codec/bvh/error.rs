//! Errors and warnings from reading BVH text.

use std::fmt;

/// A BVH text that cannot be read, with where and (inside the hierarchy) in which joint.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct BvhError {
    /// 1-based line of the offending text.
    pub line: usize,
    /// 1-based column (in characters) of the offending text.
    pub column: usize,
    /// The joint being read when the error was found, if any.
    pub joint: Option<String>,
    /// What is wrong.
    pub kind: BvhErrorKind,
}

impl fmt::Display for BvhError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}: {}", self.line, self.column, self.kind)?;
        if let Some(joint) = &self.joint {
            write!(f, " (in joint {joint:?})")?;
        }
        Ok(())
    }
}

/// What is wrong with a BVH text.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BvhErrorKind {
    /// A keyword or token other than the one the grammar needs here.
    #[error("expected {expected}, found {found}")]
    Expected {
        /// What the grammar needs (`HIERARCHY`, `{`, `OFFSET`, …).
        expected: &'static str,
        /// What the text has (quoted, shortened), or `end of file`.
        found: String,
    },
    /// Text that should be a number is not one.
    #[error("expected a number, found {text}")]
    InvalidNumber {
        /// The text (quoted, shortened).
        text: String,
    },
    /// A number that is NaN or infinite (`nan`, `inf`, `1e999`).
    #[error("{text} is not a finite number")]
    NonFinite {
        /// The text (quoted, shortened).
        text: String,
    },
    /// A channel name other than X/Y/Z + position/rotation.
    #[error("unknown channel {name} (expected Xposition … Zrotation)")]
    UnknownChannel {
        /// The name (quoted, shortened).
        name: String,
    },
    /// `CHANNELS n` followed by fewer than n channel names (the next keyword came early).
    #[error("CHANNELS {declared} lists only {found} channel names before {next}")]
    TooFewChannelNames {
        /// The declared count.
        declared: usize,
        /// The names present.
        found: usize,
        /// The keyword that came instead (quoted).
        next: String,
    },
    /// A `CHANNELS` count that is not a whole number from 0 to 6.
    #[error("channel count {text} is not a number from 0 to 6")]
    ChannelCount {
        /// The count's text (quoted, shortened).
        text: String,
    },
    /// A joint lists one channel twice.
    #[error("channel {name} is listed twice")]
    DuplicateChannel {
        /// The channel's BVH name.
        name: &'static str,
    },
    /// `OFFSET` or `CHANNELS` appears twice in one joint.
    #[error("{keyword} appears twice in one joint")]
    Repeated {
        /// The repeated keyword.
        keyword: &'static str,
    },
    /// A joint declares `CHANNELS` after one of its child joints.
    #[error("CHANNELS must come before the joint's children")]
    ChannelsAfterChild,
    /// A joint or end site closes without an `OFFSET`.
    #[error("missing OFFSET")]
    MissingOffset,
    /// `ROOT` or `JOINT` with no name after it.
    #[error("missing joint name")]
    MissingName,
    /// A joint name that ends in `{` after the opening brace is taken off.
    #[error("a joint name must not end in {{")]
    BraceInName,
    /// A second `End Site` in one joint.
    #[error("a joint has at most one End Site")]
    SecondEndSite,
    /// Joints nested deeper than the parser accepts.
    #[error("joints nested deeper than {max} levels")]
    TooDeep {
        /// The deepest nesting accepted.
        max: usize,
    },
    /// The `Frames:` value is not a whole number of frames.
    #[error("frame count {text} is not a whole number")]
    FrameCountSyntax {
        /// The text (quoted, shortened).
        text: String,
    },
    /// The `Frame Time:` value is not a positive finite number of seconds.
    #[error("frame time {text} is not a positive number of seconds")]
    FrameTime {
        /// The text (quoted, shortened).
        text: String,
    },
    /// The `Frame Time:` value is a number, but no capture system's (outside
    /// `MIN_FRAME_TIME` to `MAX_FRAME_TIME`: 2,000 to 1 frames a second).
    #[error("frame time {seconds} s is outside 0.0005 to 1 s (2000 to 1 frames a second)")]
    FrameTimeRange {
        /// The value read.
        seconds: f64,
    },
    /// A motion row runs past a line end into the next row's values.
    #[error(
        "row {row} (from line {started_line}) should end after {channels} values, but this line \
         goes on; rows may wrap across lines but must end at a line end"
    )]
    RowOverrun {
        /// 1-based row number.
        row: usize,
        /// Line where the row began.
        started_line: usize,
        /// Values per row (the skeleton's channel count).
        channels: usize,
    },
    /// The file ends in the middle of a row.
    #[error("the last row (row {row}) has {values} of its {channels} values")]
    TruncatedRow {
        /// 1-based row number.
        row: usize,
        /// Values present.
        values: usize,
        /// Values needed.
        channels: usize,
    },
    /// Far fewer rows than `Frames:` declares (see [`super::FrameCountPolicy`]).
    #[error("Frames: declares {declared} frames but the file has {found} rows")]
    MissingFrames {
        /// The declared count.
        declared: u64,
        /// The rows present.
        found: usize,
    },
    /// Motion values in a file whose skeleton has no channels.
    #[error("motion values present but the skeleton has no channels")]
    ValuesWithoutChannels,
    /// The text is UTF-16 (it starts with a UTF-16 byte-order mark).
    #[error("the file is UTF-16; BVH is read as ASCII/UTF-8")]
    Utf16,
}

/// Something odd about a BVH text that was read anyway.
#[derive(Debug, Clone, PartialEq)]
pub enum BvhWarning {
    /// `Frames:` disagrees with the number of rows; the rows present were kept.
    FrameCountMismatch {
        /// Line of the `Frames:` declaration.
        line: usize,
        /// The declared count.
        declared: u64,
        /// The rows present (and kept).
        found: usize,
    },
    /// Two joints share a name; lookups by name find the first.
    DuplicateJointName {
        /// Line of the second joint.
        line: usize,
        /// The shared name.
        name: String,
    },
}

impl fmt::Display for BvhWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BvhWarning::FrameCountMismatch {
                line,
                declared,
                found,
            } => write!(
                f,
                "{line}: Frames: declares {declared} frames but the file has {found} rows; \
                 kept the {found} rows"
            ),
            BvhWarning::DuplicateJointName { line, name } => {
                write!(
                    f,
                    "{line}: joint name {name:?} is used twice; lookups find the first"
                )
            }
        }
    }
}

/// Quotes a token for an error message: lossy UTF-8, control characters escaped, at most 40
/// characters. An empty token reads `end of file`.
pub(crate) fn quote(bytes: &[u8]) -> String {
    if bytes.is_empty() {
        return "end of file".to_string();
    }
    let text = String::from_utf8_lossy(bytes);
    let mut short: String = text.chars().take(40).collect();
    if text.chars().count() > 40 {
        short.push('…');
    }
    format!("{short:?}")
}
