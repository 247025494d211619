//! A byte cursor over BVH text that knows its line and column, for the parser and its errors.

use super::error::{BvhError, BvhErrorKind};

/// A whitespace-separated word and where it starts.
#[derive(Debug, Clone, Copy)]
pub(super) struct Word<'a> {
    pub text: &'a [u8],
    pub line: usize,
    pub column: usize,
}

/// Position in the text; lines and columns are 1-based, columns count characters.
pub(super) struct Cursor<'a> {
    bytes: &'a [u8],
    pos: usize,
    line: usize,
    line_start: usize,
}

impl<'a> Cursor<'a> {
    pub fn new(bytes: &'a [u8]) -> Cursor<'a> {
        Cursor {
            bytes,
            pos: 0,
            line: 1,
            line_start: 0,
        }
    }

    pub fn bytes(&self) -> &'a [u8] {
        self.bytes
    }

    pub fn pos(&self) -> usize {
        self.pos
    }

    pub fn line(&self) -> usize {
        self.line
    }

    /// Bytes left after the cursor.
    pub fn remaining(&self) -> usize {
        self.bytes.len() - self.pos
    }

    /// The 1-based character column of byte `pos` on the current line.
    pub fn column_of(&self, pos: usize) -> usize {
        // Count UTF-8 lead bytes, so a multi-byte name counts as its characters.
        1 + self.bytes[self.line_start..pos]
            .iter()
            .filter(|b| (**b & 0xC0) != 0x80)
            .count()
    }

    /// An error at byte `pos` of the current line.
    pub fn error_at(&self, pos: usize, kind: BvhErrorKind) -> BvhError {
        BvhError {
            line: self.line,
            column: self.column_of(pos),
            joint: None,
            kind,
        }
    }

    /// An error at the cursor.
    pub fn error(&self, kind: BvhErrorKind) -> BvhError {
        self.error_at(self.pos, kind)
    }

    /// Skips whitespace (space, tab, CR, LF, form feed, vertical tab), counting lines.
    pub fn skip_whitespace(&mut self) {
        while let Some(&b) = self.bytes.get(self.pos) {
            match b {
                b'\n' => {
                    self.pos += 1;
                    self.line += 1;
                    self.line_start = self.pos;
                }
                b' ' | b'\t' | b'\r' | 0x0B | 0x0C => self.pos += 1,
                _ => break,
            }
        }
    }

    /// Skips spaces and tabs on the current line only. Returns whether the line (or the text)
    /// ended there.
    pub fn skip_to_line_end(&mut self) -> bool {
        while let Some(&b) = self.bytes.get(self.pos) {
            match b {
                b' ' | b'\t' | b'\r' | 0x0B | 0x0C => self.pos += 1,
                b'\n' => return true,
                _ => return false,
            }
        }
        true
    }

    /// The next whitespace-separated word, or `None` at the end of the text.
    pub fn word(&mut self) -> Option<Word<'a>> {
        self.skip_whitespace();
        if self.pos >= self.bytes.len() {
            return None;
        }
        let start = self.pos;
        while self.pos < self.bytes.len() && !self.bytes[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        Some(Word {
            text: &self.bytes[start..self.pos],
            line: self.line,
            column: self.column_of(start),
        })
    }

    /// The rest of the current line after leading spaces, without the line end or trailing
    /// whitespace. The cursor stops before the line end.
    pub fn rest_of_line(&mut self) -> Word<'a> {
        self.skip_to_line_end();
        let start = self.pos;
        while self.pos < self.bytes.len() && self.bytes[self.pos] != b'\n' {
            self.pos += 1;
        }
        let mut end = self.pos;
        while end > start && self.bytes[end - 1].is_ascii_whitespace() {
            end -= 1;
        }
        Word {
            text: &self.bytes[start..end],
            line: self.line,
            column: self.column_of(start),
        }
    }

    /// Moves the cursor forward by `n` bytes that contain no line end.
    pub fn advance(&mut self, n: usize) {
        self.pos += n;
    }
}
