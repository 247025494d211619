//! Errors from reading ASF and AMC text.

use std::fmt;

/// Which of the two files an error is in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AcclaimFile {
    /// The skeleton (`.asf`).
    Asf,
    /// The motion (`.amc`).
    Amc,
}

/// An ASF or AMC text that cannot be read, with the file, line and column.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct AcclaimError {
    /// The file the error is in.
    pub file: AcclaimFile,
    /// 1-based line (0 when the error is about the file as a whole).
    pub line: usize,
    /// 1-based column in characters (0 when the error is about a whole line or file).
    pub column: usize,
    /// What is wrong.
    pub kind: AcclaimErrorKind,
}

impl fmt::Display for AcclaimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}: {}", self.line, self.column, self.kind)
    }
}

/// What is wrong with an ASF or AMC text.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AcclaimErrorKind {
    /// A keyword or value other than the one the format needs here.
    #[error("expected {expected}, found {found}")]
    Expected {
        /// What the format needs.
        expected: &'static str,
        /// What the text has (quoted, shortened), or `end of line`.
        found: String,
    },
    /// Text that should be a number is not one.
    #[error("expected a number, found {text}")]
    InvalidNumber {
        /// The text (quoted, shortened).
        text: String,
    },
    /// A number that is NaN or infinite where a finite one is needed.
    #[error("{text} is not a finite number")]
    NonFinite {
        /// The text (quoted, shortened).
        text: String,
    },
    /// A degree of freedom other than `rx ry rz` on a bone, or than `tx … rz` on the root.
    #[error(
        "degree of freedom {dof} is not supported here (bones rotate with rx, ry, rz; the root \
         also translates with tx, ty, tz)"
    )]
    UnsupportedDof {
        /// The token (quoted, shortened).
        dof: String,
    },
    /// A degree of freedom or axis listed twice.
    #[error("{what} {token} is listed twice")]
    Repeated {
        /// `degree of freedom`, `axis` or the keyword.
        what: &'static str,
        /// The token.
        token: String,
    },
    /// A rotation order that is not three distinct axes (`XYZ`, `ZYX`, …).
    #[error("rotation order {text} is not three distinct axes such as XYZ")]
    AxisOrder {
        /// The text (quoted, shortened).
        text: String,
    },
    /// An `:units` angle other than `deg` or `rad`.
    #[error("angle unit {text} is neither deg nor rad")]
    AngleUnit {
        /// The text (quoted, shortened).
        text: String,
    },
    /// A `:units` length that is not a positive finite number.
    #[error("length unit {text} is not a positive number")]
    LengthUnit {
        /// The text (quoted, shortened).
        text: String,
    },
    /// A bone without a `name`, `direction` or `length`.
    #[error("bone {bone} has no {field}")]
    MissingField {
        /// The bone's name, or its position in `:bonedata` when it has none.
        bone: String,
        /// The missing keyword.
        field: &'static str,
    },
    /// A required section is missing.
    #[error("the file has no {section} section")]
    MissingSection {
        /// The section keyword (`:root`, `:bonedata`, `:hierarchy`).
        section: &'static str,
    },
    /// Two bones share a name.
    #[error("bone name {name} is used twice")]
    DuplicateBone {
        /// The name (quoted).
        name: String,
    },
    /// A name in `:hierarchy` or in an AMC frame that no bone has.
    #[error("no bone is named {name}")]
    UnknownBone {
        /// The name (quoted, shortened).
        name: String,
    },
    /// A bone given a second parent in `:hierarchy`, or made its own ancestor.
    #[error("bone {name} already has a parent (or is the root)")]
    SecondParent {
        /// The name (quoted).
        name: String,
    },
    /// A bone line in an AMC frame with the wrong number of values.
    #[error("{bone} has {expected} degrees of freedom but the line gives {found} values")]
    ValueCount {
        /// The bone (quoted).
        bone: String,
        /// Its degrees of freedom.
        expected: usize,
        /// The values on the line.
        found: usize,
    },
    /// A bone given twice in one AMC frame.
    #[error("{bone} appears twice in frame {frame}")]
    BoneTwice {
        /// The bone (quoted).
        bone: String,
        /// The frame number as written.
        frame: u64,
    },
    /// An AMC frame that lacks a bone with degrees of freedom.
    #[error("frame {frame} has no values for {bone}")]
    MissingBone {
        /// The frame number as written.
        frame: u64,
        /// The bone (quoted).
        bone: String,
    },
    /// An AMC frame number that does not follow the previous one.
    #[error("frame number {found} follows frame {previous}; frames must count up by one")]
    FrameNumber {
        /// The previous frame's number.
        previous: u64,
        /// The number found.
        found: u64,
    },
    /// Bone values before the first frame number.
    #[error("bone values before the first frame number")]
    ValuesBeforeFrame,
    /// The skeleton or motion built from the files is not valid (a frame time that is not a
    /// positive number of seconds, for one).
    #[error("{message}")]
    Invalid {
        /// What is wrong.
        message: String,
    },
    /// The text is UTF-16.
    #[error("the file is UTF-16; ASF and AMC are read as ASCII/UTF-8")]
    Utf16,
}

/// Quotes and shortens a token for an error message, as the BVH reader does.
pub(super) fn quoted(text: &str) -> String {
    crate::codec::bvh::quote(text.as_bytes())
}
