//! The BVH reader: `HIERARCHY` into a [`Skeleton`], `MOTION` into a [`Motion`].
//!
//! The hierarchy is read with an explicit stack rather than recursion, so a file nested
//! 10,000 levels deep gets [`BvhErrorKind::TooDeep`], not a stack overflow. Motion values are
//! read as one stream of numbers cut into rows of the skeleton's channel count; a row may wrap
//! across lines but must end at a line end, which is what catches a row with a value missing
//! or one too many at the line where it happens.

use std::collections::HashSet;

use nalgebra::Vector3;

use super::cursor::Cursor;
use super::document::{Bvh, FrameCountPolicy, ParseOptions};
use super::error::{BvhError, BvhErrorKind, BvhWarning, quote};
use super::motion::{motion_header, motion_values};
use super::words::{eq_keyword, expected, number, word_error};
use crate::frame::Motion;
use crate::skeleton::{ChannelKind, Joint, Skeleton};

/// A joint still being read: its index and what it has declared so far.
struct Open {
    index: usize,
    has_offset: bool,
    has_channels: bool,
}

struct HierarchyReader<'c, 'a> {
    cursor: &'c mut Cursor<'a>,
    options: &'c ParseOptions,
    joints: Vec<Joint>,
    stack: Vec<Open>,
    /// Names seen so far, to warn about duplicates in O(1).
    names: HashSet<String>,
    channel_count: usize,
    warnings: Vec<BvhWarning>,
}

impl HierarchyReader<'_, '_> {
    /// Attaches the innermost open joint's name to an error.
    fn in_joint(&self, mut error: BvhError) -> BvhError {
        if error.joint.is_none()
            && let Some(open) = self.stack.last()
        {
            error.joint = Some(self.joints[open.index].name.clone());
        }
        error
    }

    /// Reads `ROOT name` or `JOINT name` (the keyword already consumed) and its `{`.
    fn open_joint(&mut self) -> Result<(), BvhError> {
        if self.stack.len() >= self.options.max_depth {
            let err = self.cursor.error(BvhErrorKind::TooDeep {
                max: self.options.max_depth,
            });
            return Err(self.in_joint(err));
        }
        let line = self.cursor.rest_of_line();
        let mut name = line.text;
        let mut brace = false;
        if let Some(stripped) = name.strip_suffix(b"{") {
            name = stripped.trim_ascii_end();
            brace = true;
        }
        if name.is_empty() {
            return Err(self.in_joint(word_error(&line, BvhErrorKind::MissingName)));
        }
        if name.ends_with(b"{") {
            // `JOINT a{ {`: the name cannot be written back unambiguously.
            return Err(self.in_joint(word_error(&line, BvhErrorKind::BraceInName)));
        }
        let name = String::from_utf8_lossy(name).into_owned();
        if !self.names.insert(name.clone()) {
            self.warnings.push(BvhWarning::DuplicateJointName {
                line: line.line,
                name: name.clone(),
            });
        }
        if !brace {
            let word = self.cursor.word();
            if word.is_none_or(|w| w.text != b"{") {
                return Err(self.in_joint(expected(word, self.cursor, "{")));
            }
        }
        self.joints.push(Joint {
            name,
            parent: self.stack.last().map(|o| o.index),
            offset: Vector3::zeros(),
            channels: Vec::new(),
            first_channel: self.channel_count,
            end_site: None,
        });
        self.stack.push(Open {
            index: self.joints.len() - 1,
            has_offset: false,
            has_channels: false,
        });
        Ok(())
    }

    fn offset(&mut self) -> Result<Vector3<f64>, BvhError> {
        let mut v = Vector3::zeros();
        for i in 0..3 {
            let word = self.cursor.word();
            v[i] = number(word, self.cursor, "an OFFSET value").map_err(|e| self.in_joint(e))?;
        }
        Ok(v)
    }

    fn channels(&mut self) -> Result<Vec<ChannelKind>, BvhError> {
        let word = self
            .cursor
            .word()
            .ok_or_else(|| expected(None, self.cursor, "a channel count"))?;
        let count: usize = std::str::from_utf8(word.text)
            .ok()
            .and_then(|s| s.parse().ok())
            .filter(|n| *n <= 6)
            .ok_or_else(|| {
                word_error(
                    &word,
                    BvhErrorKind::ChannelCount {
                        text: quote(word.text),
                    },
                )
            })?;
        let mut channels = Vec::with_capacity(count);
        for _ in 0..count {
            let word = self.cursor.word();
            let w = word.ok_or_else(|| expected(None, self.cursor, "a channel name"))?;
            let is_keyword = ["JOINT", "End", "OFFSET", "CHANNELS", "}", "MOTION", "ROOT"]
                .iter()
                .any(|k| eq_keyword(&w, k));
            if is_keyword {
                return Err(word_error(
                    &w,
                    BvhErrorKind::TooFewChannelNames {
                        declared: count,
                        found: channels.len(),
                        next: quote(w.text),
                    },
                ));
            }
            let kind = std::str::from_utf8(w.text)
                .ok()
                .and_then(ChannelKind::from_bvh_name)
                .ok_or_else(|| {
                    word_error(
                        &w,
                        BvhErrorKind::UnknownChannel {
                            name: quote(w.text),
                        },
                    )
                })?;
            if channels.contains(&kind) {
                return Err(word_error(
                    &w,
                    BvhErrorKind::DuplicateChannel {
                        name: kind.bvh_name(),
                    },
                ));
            }
            channels.push(kind);
        }
        Ok(channels)
    }

    /// Reads `End Site { OFFSET x y z }` after the word `End`.
    fn end_site(&mut self) -> Result<Vector3<f64>, BvhError> {
        let site = self.cursor.word();
        if !site.is_some_and(|w| eq_keyword(&w, "Site")) {
            return Err(expected(site, self.cursor, "Site (in End Site)"));
        }
        let brace = self.cursor.word();
        if brace.is_none_or(|w| w.text != b"{") {
            return Err(expected(brace, self.cursor, "{"));
        }
        let mut offset = None;
        loop {
            let word = self.cursor.word();
            match word {
                Some(w) if eq_keyword(&w, "OFFSET") => {
                    if offset.is_some() {
                        return Err(word_error(&w, BvhErrorKind::Repeated { keyword: "OFFSET" }));
                    }
                    offset = Some(self.offset()?);
                }
                Some(w) if w.text == b"}" => {
                    return offset.ok_or_else(|| word_error(&w, BvhErrorKind::MissingOffset));
                }
                _ => return Err(expected(word, self.cursor, "OFFSET or } in End Site")),
            }
        }
    }

    /// Reads joint bodies until the stack of open joints is empty.
    fn body(&mut self) -> Result<(), BvhError> {
        while let Some(top) = self.stack.len().checked_sub(1) {
            let index = self.stack[top].index;
            let word = self.cursor.word();
            let result = match word {
                Some(w) if eq_keyword(&w, "OFFSET") => {
                    if std::mem::replace(&mut self.stack[top].has_offset, true) {
                        Err(word_error(&w, BvhErrorKind::Repeated { keyword: "OFFSET" }))
                    } else {
                        self.offset().map(|v| self.joints[index].offset = v)
                    }
                }
                Some(w) if eq_keyword(&w, "CHANNELS") => {
                    if std::mem::replace(&mut self.stack[top].has_channels, true) {
                        Err(word_error(
                            &w,
                            BvhErrorKind::Repeated {
                                keyword: "CHANNELS",
                            },
                        ))
                    } else if index + 1 != self.joints.len() {
                        // A row lists joints in file order; channels after a child are ambiguous.
                        Err(word_error(&w, BvhErrorKind::ChannelsAfterChild))
                    } else {
                        self.channels().map(|channels| {
                            self.channel_count += channels.len();
                            self.joints[index].channels = channels;
                        })
                    }
                }
                Some(w) if eq_keyword(&w, "JOINT") => self.open_joint(),
                Some(w) if eq_keyword(&w, "End") => {
                    if self.joints[index].end_site.is_some() {
                        Err(word_error(&w, BvhErrorKind::SecondEndSite))
                    } else {
                        self.end_site()
                            .map(|v| self.joints[index].end_site = Some(v))
                    }
                }
                Some(w) if w.text == b"}" => {
                    if !self.stack[top].has_offset {
                        Err(word_error(&w, BvhErrorKind::MissingOffset))
                    } else {
                        self.stack.pop();
                        Ok(())
                    }
                }
                _ => Err(expected(
                    word,
                    self.cursor,
                    "OFFSET, CHANNELS, JOINT, End Site or }",
                )),
            };
            result.map_err(|e| self.in_joint(e))?;
        }
        Ok(())
    }
}

/// Reads `HIERARCHY` … up to and including the word `MOTION`.
fn hierarchy(
    cursor: &mut Cursor,
    options: &ParseOptions,
) -> Result<(Skeleton, Vec<BvhWarning>), BvhError> {
    let word = cursor.word();
    if !word.is_some_and(|w| eq_keyword(&w, "HIERARCHY")) {
        return Err(expected(word, cursor, "HIERARCHY"));
    }
    let mut reader = HierarchyReader {
        cursor,
        options,
        joints: Vec::new(),
        stack: Vec::new(),
        names: HashSet::new(),
        channel_count: 0,
        warnings: Vec::new(),
    };
    loop {
        let word = reader.cursor.word();
        match word {
            Some(w) if eq_keyword(&w, "ROOT") => {
                reader.open_joint()?;
                reader.body()?;
            }
            Some(w) if eq_keyword(&w, "MOTION") && !reader.joints.is_empty() => break,
            _ if reader.joints.is_empty() => return Err(expected(word, reader.cursor, "ROOT")),
            _ => return Err(expected(word, reader.cursor, "ROOT or MOTION")),
        }
    }
    let HierarchyReader {
        joints, warnings, ..
    } = reader;
    // The reader lays channels out joint after joint and rejects repeats, so this holds.
    let skeleton = Skeleton::new(joints).expect("the reader builds a consistent skeleton");
    Ok((skeleton, warnings))
}

/// Parses BVH bytes (see [`super::parse_with`]).
pub(super) fn parse(bytes: &[u8], options: &ParseOptions) -> Result<Bvh, BvhError> {
    if bytes.starts_with(&[0xFF, 0xFE]) || bytes.starts_with(&[0xFE, 0xFF]) {
        return Err(BvhError {
            line: 1,
            column: 1,
            joint: None,
            kind: BvhErrorKind::Utf16,
        });
    }
    let bytes = bytes.strip_prefix(&[0xEF, 0xBB, 0xBF]).unwrap_or(bytes);
    let mut cursor = Cursor::new(bytes);
    let (skeleton, mut warnings) = hierarchy(&mut cursor, options)?;
    let (declared, frames_line, frame_time) = motion_header(&mut cursor)?;
    let header_end_line = cursor.line();
    let values = motion_values(&mut cursor, skeleton.channel_count(), declared)?;
    let found = values
        .len()
        .checked_div(skeleton.channel_count())
        .unwrap_or(0);
    if declared != found as u64 {
        let missing = declared.saturating_sub(found as u64);
        let accepted = match options.frame_count {
            FrameCountPolicy::Strict => false,
            FrameCountPolicy::AcceptRows => true,
            FrameCountPolicy::Tolerant {
                max_missing_fraction,
            } => {
                let allowed = (declared as f64 * max_missing_fraction).ceil().max(2.0);
                (missing as f64) <= allowed
            }
        };
        if !accepted {
            return Err(BvhError {
                line: frames_line,
                column: 1,
                joint: None,
                kind: BvhErrorKind::MissingFrames { declared, found },
            });
        }
        warnings.push(BvhWarning::FrameCountMismatch {
            line: frames_line,
            declared,
            found,
        });
    }
    let motion = Motion::new(frame_time, skeleton.channel_count(), values).map_err(|e| {
        // Unreachable: the reader checked the frame time, the row shape and every value.
        BvhError {
            line: header_end_line,
            column: 1,
            joint: None,
            kind: BvhErrorKind::Expected {
                expected: "valid motion",
                found: e.to_string(),
            },
        }
    })?;
    Ok(Bvh {
        skeleton,
        motion,
        warnings,
    })
}
