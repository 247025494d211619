//! Frames read in place from their datagram: no allocation per datagram.
//!
//! `rosc` builds an owned packet per datagram (a `String` per address and string argument, a
//! `Vec` of arguments per message, a `Vec` per bundle): at 64 performers × 120 fps, decoding
//! and its allocations and frees were about 15% of the engine's profile samples (perf). [`decode_with`] reads the
//! common datagram, a `/motif/frame` or `/motif/markers` message or a bundle of them, where it
//! lies, and gives each frame as a [`FrameRef`] that borrows its performer name and values from
//! the datagram; the caller copies the values where they go ([`FrameRef::values_into`]).
//!
//! The reading is strict: a datagram is read in place only if it is exactly what `rosc` would
//! take as nothing but valid frames (every message of a bundle a frame with finite values, a
//! non-negative number and a non-empty name; every size and padding regular). Anything else,
//! style requests and every malformed datagram included, goes through [`decode`] as before,
//! so what is taken, and every rejection and its reason, is the same as decoding with `rosc`
//! (`tests` compares the two on random and mutated datagrams).

use rosc::OscTime;

use super::decode::{
    FRAME_ADDRESS, FrameMessage, MARKERS_ADDRESS, Rejection, SkeletonMessage, decode,
    timetag_seconds,
};
use super::style::StyleCommand;

/// A frame's values: where they lie in the datagram, or already decoded.
#[derive(Debug, Clone, Copy)]
enum Values<'a> {
    /// Big-endian floats (`f`) and doubles (`d`), one per type tag.
    Wire {
        tags: &'a [u8],
        bytes: &'a [u8],
    },
    Decoded(&'a [f64]),
}

/// One joint or marker frame, borrowed from where it was read.
#[derive(Debug, Clone, Copy)]
pub struct FrameRef<'a> {
    /// Who it is.
    pub performer: &'a str,
    /// The sender's frame number.
    pub number: u64,
    /// Capture time (seconds since the Unix epoch) from the enclosing bundle's timetag.
    pub capture_time: Option<f64>,
    /// A `/motif/markers` frame (x, y, z per marker) rather than joint channels.
    pub markers: bool,
    values: Values<'a>,
}

impl<'a> FrameRef<'a> {
    /// A frame of values decoded already (a Vicon frame, a replayed one).
    pub fn decoded(
        performer: &'a str,
        number: u64,
        values: &'a [f64],
        capture_time: Option<f64>,
        markers: bool,
    ) -> FrameRef<'a> {
        FrameRef {
            performer,
            number,
            capture_time,
            markers,
            values: Values::Decoded(values),
        }
    }

    /// The frame of a decoded message.
    pub fn of(message: &'a FrameMessage) -> FrameRef<'a> {
        FrameRef::decoded(
            &message.performer,
            message.number,
            &message.values,
            message.capture_time,
            message.markers,
        )
    }

    /// The number of values.
    pub fn len(&self) -> usize {
        match self.values {
            Values::Wire { tags, .. } => tags.len(),
            Values::Decoded(v) => v.len(),
        }
    }

    /// Whether it has no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Replaces `out`'s contents with the values.
    pub fn values_into(&self, out: &mut Vec<f64>) {
        out.clear();
        match self.values {
            Values::Wire { tags, bytes } if bytes.len() == 4 * tags.len() => {
                // All floats (`f`), the common case.
                out.extend(
                    bytes
                        .chunks_exact(4)
                        .map(|b| f64::from(f32::from_be_bytes([b[0], b[1], b[2], b[3]]))),
                );
            }
            Values::Wire { tags, bytes } => {
                out.reserve(tags.len());
                let mut at = 0;
                for &tag in tags {
                    let (value, size) = wire_value(tag, &bytes[at..]);
                    out.push(value);
                    at += size;
                }
            }
            Values::Decoded(v) => out.extend_from_slice(v),
        }
    }

    /// The frame as an owned message.
    pub fn to_message(&self) -> FrameMessage {
        let mut values = Vec::new();
        self.values_into(&mut values);
        FrameMessage {
            performer: self.performer.to_string(),
            number: self.number,
            values,
            capture_time: self.capture_time,
            markers: self.markers,
        }
    }
}

/// One part of a datagram as [`decode_with`] gives it.
#[derive(Debug, Clone)]
pub enum Part<'a> {
    /// A frame.
    Frame(FrameRef<'a>),
    /// A style request.
    Style(StyleCommand),
    /// A performer's skeleton.
    Skeleton(SkeletonMessage),
    /// A part that was not taken, and why.
    Rejected(Rejection),
}

/// Decodes one datagram, giving each part to `each`: its rejections first, then its skeletons
/// (so frames beside a skeleton in one bundle are read with it), then its frames in order, then
/// its style requests.
pub fn decode_with(bytes: &[u8], max_datagram: usize, mut each: impl FnMut(Part<'_>)) {
    // Checked whole first, so a datagram that must go through rosc has given nothing yet.
    if bytes.len() <= max_datagram && read(bytes, Check::Values, &mut |_| {}) {
        read(bytes, Check::Checked, &mut |f| each(Part::Frame(f)));
        return;
    }
    let decoded = decode(bytes, max_datagram);
    for r in decoded.rejected {
        each(Part::Rejected(r));
    }
    for s in decoded.skeletons {
        each(Part::Skeleton(s));
    }
    for f in &decoded.frames {
        each(Part::Frame(FrameRef::of(f)));
    }
    for s in decoded.styles {
        each(Part::Style(s));
    }
}

/// Whether [`read`] checks that every value is finite (the first reading of a datagram) or
/// knows it (the second).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Check {
    Values,
    Checked,
}

/// Reads `bytes` as frames only, giving each to `frame`; false (at the first irregular part,
/// perhaps after giving some) if it is anything else.
fn read<'a>(bytes: &'a [u8], check: Check, frame: &mut impl FnMut(FrameRef<'a>)) -> bool {
    if bytes.len() % 4 != 0 {
        return false;
    }
    if !bytes.starts_with(b"#bundle\0") {
        return message(bytes, 0, bytes.len(), None, check)
            .map(frame)
            .is_some();
    }
    let Some(timetag) = bytes.get(8..16) else {
        return false;
    };
    let time = timetag_seconds(OscTime {
        seconds: be_u32(&timetag[..4]),
        fractional: be_u32(&timetag[4..]),
    });
    let mut at = 16;
    while at < bytes.len() {
        let Some(size) = bytes.get(at..at + 4).map(be_u32) else {
            return false;
        };
        let (start, size) = (at + 4, size as usize);
        let end = start.saturating_add(size);
        if size % 4 != 0 || end > bytes.len() {
            return false;
        }
        match message(bytes, start, end, time, check) {
            Some(f) => frame(f),
            None => return false,
        }
        at = end;
    }
    true
}

/// The frame message in `bytes[start..end]` (offsets in the whole datagram, to which OSC's
/// padding is aligned), if it is one with nothing irregular about it.
fn message(
    bytes: &[u8],
    start: usize,
    end: usize,
    time: Option<f64>,
    check: Check,
) -> Option<FrameRef<'_>> {
    let part = &bytes[..end];
    let (address, at) = string(part, start)?;
    let markers = match address {
        FRAME_ADDRESS => false,
        MARKERS_ADDRESS => true,
        _ => return None,
    };
    let (tags, at) = string(part, at)?;
    let tags = tags.as_bytes();
    let (b',', [b's', number_tag, values @ ..]) = (*tags.first()?, &tags[1..]) else {
        return None;
    };
    let (performer, at) = string(part, at)?;
    if performer.is_empty() {
        return None;
    }
    let (number, at) = match number_tag {
        b'i' => (i64::from(be_u32(part.get(at..at + 4)?) as i32), at + 4),
        b'h' => (
            i64::from_be_bytes(part.get(at..at + 8)?.try_into().ok()?),
            at + 8,
        ),
        _ => return None,
    };
    let number = u64::try_from(number).ok()?;
    let floats = values.iter().all(|&t| t == b'f');
    let size = if floats {
        4 * values.len()
    } else {
        values
            .iter()
            .map(|&t| match t {
                b'f' => Some(4),
                b'd' => Some(8),
                _ => None,
            })
            .sum::<Option<usize>>()?
    };
    if at + size != end || (markers && values.len() % 3 != 0) {
        return None;
    }
    let wire = &part[at..end];
    if check == Check::Values {
        let finite = if floats {
            // An f32 is finite unless its exponent bits are all set.
            wire.chunks_exact(4)
                .all(|b| b[0] & 0x7f != 0x7f || b[1] & 0x80 == 0)
        } else {
            let mut at = 0;
            values.iter().all(|&tag| {
                let (value, size) = wire_value(tag, &wire[at..]);
                at += size;
                value.is_finite()
            })
        };
        if !finite {
            return None;
        }
    }
    Some(FrameRef {
        performer,
        number,
        capture_time: time,
        markers,
        values: Values::Wire {
            tags: values,
            bytes: wire,
        },
    })
}

/// The OSC string at `at` (up to its NUL, valid UTF-8) and the offset after its padding.
fn string(bytes: &[u8], at: usize) -> Option<(&str, usize)> {
    let rest = bytes.get(at..)?;
    let nul = rest.iter().position(|&b| b == 0)?;
    let next = (at + nul + 1).next_multiple_of(4);
    if next > bytes.len() {
        return None;
    }
    Some((std::str::from_utf8(&rest[..nul]).ok()?, next))
}

fn be_u32(b: &[u8]) -> u32 {
    u32::from_be_bytes([b[0], b[1], b[2], b[3]])
}

/// The value of type tag `tag` (`f` or `d`) at the start of `bytes`, and its size.
#[inline]
fn wire_value(tag: u8, bytes: &[u8]) -> (f64, usize) {
    if tag == b'f' {
        (f64::from(f32::from_bits(be_u32(bytes))), 4)
    } else {
        let mut b = [0; 8];
        b.copy_from_slice(&bytes[..8]);
        (f64::from_be_bytes(b), 8)
    }
}

#[cfg(test)]
mod tests;
