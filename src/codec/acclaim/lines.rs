//! ASF and AMC text as lines of tokens, each token with its column.
//!
//! The format's rules: `#` starts a comment to the end of the line; spaces, tabs, commas and
//! parentheses separate tokens (so `limits (-160.0 20.0)` is three tokens). Lines end in LF or
//! CRLF. Bytes that are not UTF-8 (HDM05's AMC headers have a Latin-1 `ü` in a comment) are
//! read as U+FFFD, which matters only inside names.

use super::error::{AcclaimError, AcclaimErrorKind, AcclaimFile, quoted};

/// One token: its text and where it starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Token<'a> {
    pub text: &'a str,
    /// 1-based column, in characters.
    pub column: usize,
}

/// A line's tokens.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Line<'a> {
    /// 1-based line number.
    pub number: usize,
    pub tokens: Vec<Token<'a>>,
}

/// The text of a file, decoded once.
pub(super) fn decode(
    bytes: &[u8],
    file: AcclaimFile,
) -> Result<std::borrow::Cow<'_, str>, AcclaimError> {
    if bytes.starts_with(&[0xff, 0xfe]) || bytes.starts_with(&[0xfe, 0xff]) {
        return Err(AcclaimError {
            file,
            line: 1,
            column: 1,
            kind: AcclaimErrorKind::Utf16,
        });
    }
    let bytes = bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes);
    Ok(String::from_utf8_lossy(bytes))
}

fn separator(c: char) -> bool {
    c.is_whitespace() || matches!(c, ',' | '(' | ')')
}

/// The lines that have tokens, in order.
pub(super) fn lines(text: &str) -> impl Iterator<Item = Line<'_>> {
    text.split('\n').enumerate().filter_map(|(i, raw)| {
        let content = raw.split('#').next().unwrap_or("");
        let mut tokens = Vec::new();
        let mut start: Option<(usize, usize)> = None;
        let mut column = 0;
        for (at, c) in content.char_indices() {
            column += 1;
            match (separator(c), start) {
                (true, Some((from, col))) => {
                    tokens.push(Token {
                        text: &content[from..at],
                        column: col,
                    });
                    start = None;
                }
                (false, None) => start = Some((at, column)),
                _ => {}
            }
        }
        if let Some((from, col)) = start {
            tokens.push(Token {
                text: &content[from..],
                column: col,
            });
        }
        (!tokens.is_empty()).then_some(Line {
            number: i + 1,
            tokens,
        })
    })
}

/// Builds errors that point into one file.
#[derive(Debug, Clone, Copy)]
pub(super) struct At {
    pub file: AcclaimFile,
}

impl At {
    /// An error at a token.
    pub fn token(self, line: &Line, token: &Token, kind: AcclaimErrorKind) -> AcclaimError {
        AcclaimError {
            file: self.file,
            line: line.number,
            column: token.column,
            kind,
        }
    }

    /// An error about a whole line (column 1).
    pub fn line(self, line: usize, kind: AcclaimErrorKind) -> AcclaimError {
        AcclaimError {
            file: self.file,
            line,
            column: 1,
            kind,
        }
    }

    /// The `index`th token of a line, or an error that something was expected after it.
    pub fn nth<'a>(
        self,
        line: &Line<'a>,
        index: usize,
        expected: &'static str,
    ) -> Result<Token<'a>, AcclaimError> {
        line.tokens.get(index).copied().ok_or_else(|| {
            let column = line
                .tokens
                .last()
                .map_or(1, |t| t.column + t.text.chars().count());
            AcclaimError {
                file: self.file,
                line: line.number,
                column,
                kind: AcclaimErrorKind::Expected {
                    expected,
                    found: "end of line".into(),
                },
            }
        })
    }

    /// A token read as a finite number.
    pub fn number(self, line: &Line, token: &Token) -> Result<f64, AcclaimError> {
        let value = self.any_number(line, token)?;
        if value.is_finite() {
            Ok(value)
        } else {
            Err(self.token(
                line,
                token,
                AcclaimErrorKind::NonFinite {
                    text: quoted(token.text),
                },
            ))
        }
    }

    /// A token read as a number, which may be `inf` or `-inf` (joint limits).
    pub fn any_number(self, line: &Line, token: &Token) -> Result<f64, AcclaimError> {
        token.text.parse::<f64>().map_err(|_| {
            self.token(
                line,
                token,
                AcclaimErrorKind::InvalidNumber {
                    text: quoted(token.text),
                },
            )
        })
    }

    /// Tokens `from..from + 3` of a line as a finite vector.
    pub fn vector(self, line: &Line, from: usize) -> Result<[f64; 3], AcclaimError> {
        let mut v = [0.0; 3];
        for (i, slot) in v.iter_mut().enumerate() {
            let token = self.nth(line, from + i, "a number")?;
            *slot = self.number(line, &token)?;
        }
        Ok(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_split_on_spaces_commas_and_parentheses_and_skip_comments() {
        let text = "# head\r\n  limits (-160.0 20.0),x\r\n\n dof rx # ry\n";
        let lines: Vec<Line> = lines(text).collect();
        assert_eq!(lines.len(), 2);
        let words: Vec<(&str, usize)> =
            lines[0].tokens.iter().map(|t| (t.text, t.column)).collect();
        assert_eq!(
            words,
            [("limits", 3), ("-160.0", 11), ("20.0", 18), ("x", 24)]
        );
        assert_eq!(lines[0].number, 2);
        assert_eq!((lines[1].number, lines[1].tokens.len()), (4, 2));
    }
}
