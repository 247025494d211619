//! The `MOTION` section: the `Frames:` and `Frame Time:` header, then the values, cut into rows
//! of the skeleton's channel count (a row may wrap across lines but must end at a line end).

use super::cursor::{Cursor, Word};
use super::error::{BvhError, BvhErrorKind, quote};
use super::words::word_error;

/// Strips a case-insensitive prefix from a line's text.
fn strip_label<'t>(text: &'t [u8], label: &str) -> Option<&'t [u8]> {
    let n = label.len();
    (text.len() >= n && text[..n].eq_ignore_ascii_case(label.as_bytes())).then(|| &text[n..])
}

/// Reads the next non-empty line as `label words`, then an optional `:`, then a value, with any
/// spacing (`Frames:\t250`, `Frame   Time: .0083333`, `Frames:250`). Returns the value's text
/// and its position as a [`Word`], so errors about the value point at it.
fn header_value<'a>(
    cursor: &mut Cursor<'a>,
    words: &[&str],
    expected: &'static str,
) -> Result<Word<'a>, BvhError> {
    cursor.skip_whitespace();
    let line = cursor.rest_of_line();
    let mut rest = Some(line.text);
    for word in words {
        rest = rest.and_then(|r| strip_label(r.trim_ascii_start(), word));
    }
    let value = rest
        .map(|r| r.trim_ascii_start())
        .map(|r| r.strip_prefix(b":").unwrap_or(r).trim_ascii())
        .ok_or_else(|| {
            word_error(
                &line,
                BvhErrorKind::Expected {
                    expected,
                    found: quote(line.text),
                },
            )
        })?;
    // The header is ASCII in practice; a byte offset is the character offset there.
    let offset = value.as_ptr() as usize - line.text.as_ptr() as usize;
    Ok(Word {
        text: value,
        line: line.line,
        column: line.column + offset,
    })
}

/// The shortest `Frame Time:` taken, in seconds (2,000 frames a second).
pub const MIN_FRAME_TIME: f64 = 1.0 / 2000.0;
/// The longest `Frame Time:` taken, in seconds (one frame a second).
pub const MAX_FRAME_TIME: f64 = 1.0;

/// Reads `Frames: N` and `Frame Time: T`.
pub(super) fn motion_header(cursor: &mut Cursor) -> Result<(u64, usize, f64), BvhError> {
    let value = header_value(cursor, &["Frames"], "Frames:")?;
    let frames: u64 = std::str::from_utf8(value.text)
        .ok()
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| {
            word_error(
                &value,
                BvhErrorKind::FrameCountSyntax {
                    text: quote(value.text),
                },
            )
        })?;
    let frames_line = value.line;

    let value = header_value(cursor, &["Frame", "Time"], "Frame Time:")?;
    let frame_time = fast_float2::parse::<f64, _>(value.text)
        .ok()
        .filter(|t| *t > 0.0 && t.is_finite())
        .ok_or_else(|| {
            word_error(
                &value,
                BvhErrorKind::FrameTime {
                    text: quote(value.text),
                },
            )
        })?;
    // Resampling such a clip (1e-9 s, or 1e6 s, a frame) asked for terabytes, or for hours
    // of work on a few frames.
    if !(MIN_FRAME_TIME..=MAX_FRAME_TIME).contains(&frame_time) {
        return Err(word_error(
            &value,
            BvhErrorKind::FrameTimeRange {
                seconds: frame_time,
            },
        ));
    }
    Ok((frames, frames_line, frame_time))
}

/// Reads the motion rows: a stream of numbers, `channels` to a row.
pub(super) fn motion_values(
    cursor: &mut Cursor,
    channels: usize,
    declared: u64,
) -> Result<Vec<f64>, BvhError> {
    // Never trust the declared count for allocation: every value takes at least two bytes.
    let bound = cursor.remaining() / 2 + 1;
    let wanted = usize::try_from(declared)
        .unwrap_or(usize::MAX)
        .saturating_mul(channels);
    let mut values = Vec::with_capacity(wanted.min(bound));
    let bytes = cursor.bytes();
    let mut in_row = 0;
    let mut row_line = 0;
    loop {
        cursor.skip_whitespace();
        let start = cursor.pos();
        if start >= bytes.len() {
            break;
        }
        if channels == 0 {
            return Err(cursor.error(BvhErrorKind::ValuesWithoutChannels));
        }
        let token_end = bytes[start..]
            .iter()
            .position(|b| b.is_ascii_whitespace())
            .map_or(bytes.len(), |n| start + n);
        let token = &bytes[start..token_end];
        let value: f64 = fast_float2::parse(token).map_err(|_| {
            cursor.error_at(start, BvhErrorKind::InvalidNumber { text: quote(token) })
        })?;
        if !value.is_finite() {
            return Err(cursor.error_at(start, BvhErrorKind::NonFinite { text: quote(token) }));
        }
        if in_row == 0 {
            row_line = cursor.line();
        }
        values.push(value);
        cursor.advance(token.len());
        in_row += 1;
        if in_row == channels {
            in_row = 0;
            if !cursor.skip_to_line_end() {
                return Err(cursor.error(BvhErrorKind::RowOverrun {
                    row: values.len() / channels,
                    started_line: row_line,
                    channels,
                }));
            }
        }
    }
    if in_row != 0 {
        return Err(BvhError {
            line: row_line,
            column: 1,
            joint: None,
            kind: BvhErrorKind::TruncatedRow {
                row: values.len() / channels + 1,
                values: in_row,
                channels,
            },
        });
    }
    Ok(values)
}
