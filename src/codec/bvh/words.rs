//! Words as the reader takes them: keywords (any case) and finite numbers, and the error that
//! points at a word (or at the cursor, when the text ended first).

use super::cursor::{Cursor, Word};
use super::error::{BvhError, BvhErrorKind, quote};

/// Whether `word` is `keyword`, in any case.
pub(super) fn eq_keyword(word: &Word, keyword: &str) -> bool {
    word.text.eq_ignore_ascii_case(keyword.as_bytes())
}

pub(super) fn expected(word: Option<Word>, cursor: &Cursor, what: &'static str) -> BvhError {
    match word {
        Some(w) => BvhError {
            line: w.line,
            column: w.column,
            joint: None,
            kind: BvhErrorKind::Expected {
                expected: what,
                found: quote(w.text),
            },
        },
        None => cursor.error(BvhErrorKind::Expected {
            expected: what,
            found: quote(b""),
        }),
    }
}

pub(super) fn word_error(word: &Word, kind: BvhErrorKind) -> BvhError {
    BvhError {
        line: word.line,
        column: word.column,
        joint: None,
        kind,
    }
}

/// Parses a whole word as a finite `f64`.
pub(super) fn number(
    word: Option<Word>,
    cursor: &Cursor,
    what: &'static str,
) -> Result<f64, BvhError> {
    let word = word.ok_or_else(|| expected(None, cursor, what))?;
    let value: f64 = fast_float2::parse(word.text).map_err(|_| {
        word_error(
            &word,
            BvhErrorKind::InvalidNumber {
                text: quote(word.text),
            },
        )
    })?;
    if !value.is_finite() {
        return Err(word_error(
            &word,
            BvhErrorKind::NonFinite {
                text: quote(word.text),
            },
        ));
    }
    Ok(value)
}
