//! The Vicon Tracker UDP object stream (what Tracker sends to port 51001): bytes in, a checked
//! packet that borrows from them out; objects in, bytes out. Written by hand: it is a small
//! fixed binary layout with no published crate. No I/O.
//!
//! Little-endian: `u32 frame_number`, `u8 items`, then per item `u8 id`, `u16 size` (bytes of the
//! item after this field, at least 72), `char[24] name` (NUL-padded), `f64` translation x, y, z
//! in mm and `f64` rotation x, y, z in rad; bytes of an item beyond 72 are skipped. Rotations
//! are taken as intrinsic X, then Y, then Z (Tracker's Euler XYZ).
//!
//! [`decode`] checks the whole datagram (sizes, trailing bytes, finite values) once and returns a
//! [`ViconPacket`] over it; [`ViconPacket::objects`] then reads each object in place, so decoding
//! allocates nothing.

use std::borrow::Cow;

/// One tracked object, its name borrowed from the datagram.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViconObject<'a> {
    /// Item id.
    pub id: u8,
    /// Object name: the bytes before the first NUL of its 24.
    pub name: &'a [u8],
    /// Translation, mm.
    pub translation_mm: [f64; 3],
    /// Rotation, rad (x, y, z).
    pub rotation_rad: [f64; 3],
}

impl ViconObject<'_> {
    /// The name as text (bytes that are not UTF-8 become U+FFFD).
    pub fn name(&self) -> Cow<'_, str> {
        String::from_utf8_lossy(self.name)
    }
}

/// One checked packet, read in place.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViconPacket<'a> {
    /// Tracker's frame number.
    pub frame_number: u32,
    items: usize,
    /// The bytes after the header (the items).
    body: &'a [u8],
}

impl<'a> ViconPacket<'a> {
    /// How many objects it holds.
    pub fn len(&self) -> usize {
        self.items
    }

    /// Whether it holds none.
    pub fn is_empty(&self) -> bool {
        self.items == 0
    }

    /// Its objects, in order.
    pub fn objects(&self) -> impl Iterator<Item = ViconObject<'a>> + 'a {
        let body = self.body;
        let mut at = 0;
        (0..self.items).map(move |_| {
            // `decode` checked every size and value, so these reads are in range.
            let size = u16::from_le_bytes([body[at + 1], body[at + 2]]) as usize;
            let object = object(body[at], &body[at + 3..at + 3 + size]);
            at += 3 + size;
            object
        })
    }
}

/// Why a packet was rejected.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum ViconError {
    /// Shorter than its header or its items say.
    #[error("truncated packet")]
    Truncated,
    /// An item's size is below the 72 bytes of name, translation and rotation.
    #[error("item size {0} is below 72")]
    ItemSize(u16),
    /// Bytes left after the last item.
    #[error("{0} bytes after the last item")]
    Trailing(usize),
    /// A non-finite number.
    #[error("a non-finite translation or rotation")]
    NonFinite,
}

impl ViconError {
    /// A short name for counters and logs.
    pub fn name(self) -> &'static str {
        match self {
            ViconError::Truncated => "vicon_truncated",
            ViconError::ItemSize(_) => "vicon_item_size",
            ViconError::Trailing(_) => "vicon_trailing_bytes",
            ViconError::NonFinite => "vicon_non_finite",
        }
    }
}

const HEADER: usize = 5;
const ITEM_BODY: usize = 24 + 6 * 8;

/// An item's object from its id and its body (at least [`ITEM_BODY`] bytes).
fn object(id: u8, body: &[u8]) -> ViconObject<'_> {
    let name = &body[..24];
    let end = name.iter().position(|b| *b == 0).unwrap_or(24);
    let f = |k: usize| {
        let s = 24 + 8 * k;
        let mut word = [0; 8];
        word.copy_from_slice(&body[s..s + 8]);
        f64::from_le_bytes(word)
    };
    ViconObject {
        id,
        name: &name[..end],
        translation_mm: [f(0), f(1), f(2)],
        rotation_rad: [f(3), f(4), f(5)],
    }
}

/// Checks one datagram and returns the packet it holds.
pub fn decode(bytes: &[u8]) -> Result<ViconPacket<'_>, ViconError> {
    let take = |at: usize, n: usize| bytes.get(at..at + n).ok_or(ViconError::Truncated);
    let head = take(0, HEADER)?;
    let frame_number = u32::from_le_bytes([head[0], head[1], head[2], head[3]]);
    let items = head[4] as usize;
    let mut at = HEADER;
    for _ in 0..items {
        let item = take(at, 3)?;
        let size = u16::from_le_bytes([item[1], item[2]]);
        if (size as usize) < ITEM_BODY {
            return Err(ViconError::ItemSize(size));
        }
        let o = object(item[0], take(at + 3, size as usize)?);
        if o.translation_mm
            .iter()
            .chain(&o.rotation_rad)
            .any(|v| !v.is_finite())
        {
            return Err(ViconError::NonFinite);
        }
        at += 3 + size as usize;
    }
    if at != bytes.len() {
        return Err(ViconError::Trailing(bytes.len() - at));
    }
    Ok(ViconPacket {
        frame_number,
        items,
        body: &bytes[HEADER..],
    })
}

/// Clears `out` and writes a packet of `objects` (at most 255; names cut at 24 bytes) in the
/// same layout, for simulators and tests.
pub fn encode_into(frame_number: u32, objects: &[ViconObject<'_>], out: &mut Vec<u8>) {
    out.clear();
    out.extend_from_slice(&frame_number.to_le_bytes());
    out.push(objects.len().min(255) as u8);
    for o in objects.iter().take(255) {
        out.push(o.id);
        out.extend_from_slice(&(ITEM_BODY as u16).to_le_bytes());
        let mut name = [0u8; 24];
        let n = o.name.len().min(24);
        name[..n].copy_from_slice(&o.name[..n]);
        out.extend_from_slice(&name);
        for v in o.translation_mm.iter().chain(&o.rotation_rad) {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
}

/// [`encode_into`] a new buffer.
pub fn encode(frame_number: u32, objects: &[ViconObject<'_>]) -> Vec<u8> {
    let mut out = Vec::new();
    encode_into(frame_number, objects, &mut out);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A packet built byte by byte from the documented layout.
    fn packet(frame: u32, objects: &[(u8, &str, [f64; 6])], extra: usize) -> Vec<u8> {
        let mut b = frame.to_le_bytes().to_vec();
        b.push(objects.len() as u8);
        for (id, name, values) in objects {
            b.push(*id);
            b.extend_from_slice(&((ITEM_BODY + extra) as u16).to_le_bytes());
            let mut n = [0u8; 24];
            n[..name.len()].copy_from_slice(name.as_bytes());
            b.extend_from_slice(&n);
            for v in values {
                b.extend_from_slice(&v.to_le_bytes());
            }
            b.extend(std::iter::repeat_n(0xAB, extra));
        }
        b
    }

    #[test]
    fn packets_decode_from_their_byte_layout() {
        let bytes = packet(
            7_001,
            &[
                (0, "Hips", [10.0, 20.0, 930.5, 0.1, -0.2, 3.0]),
                (1, "LeftFoot", [1.0, 2.0, 3.0, 0.0, 0.0, 0.0]),
            ],
            0,
        );
        assert_eq!(bytes.len(), 5 + 2 * 75);
        let p = decode(&bytes).unwrap();
        assert_eq!(p.frame_number, 7_001);
        let objects: Vec<ViconObject> = p.objects().collect();
        assert_eq!((p.len(), objects.len()), (2, 2));
        assert_eq!(objects[0].name, b"Hips");
        assert_eq!(objects[0].translation_mm, [10.0, 20.0, 930.5]);
        assert_eq!(objects[0].rotation_rad, [0.1, -0.2, 3.0]);
        assert_eq!((objects[1].id, objects[1].name().as_ref()), (1, "LeftFoot"));
        // Larger items: the extra bytes are skipped.
        let bytes = packet(3, &[(4, "Wand", [0.0; 6]), (5, "Hat", [1.0; 6])], 8);
        let p = decode(&bytes).unwrap();
        let names: Vec<_> = p.objects().map(|o| o.name().into_owned()).collect();
        assert_eq!(names, ["Wand", "Hat"]);
        // What is encoded decodes to the same objects.
        let objects: Vec<ViconObject> = p.objects().collect();
        let again = encode(9, &objects);
        let q = decode(&again).unwrap();
        assert_eq!(q.frame_number, 9);
        assert!(q.objects().eq(objects.iter().copied()));
    }

    #[test]
    fn malformed_packets_are_errors() {
        let good = packet(1, &[(0, "Hips", [0.0; 6])], 0);
        for cut in [0, 3, 4, 5, 40, good.len() - 1] {
            assert_eq!(
                decode(&good[..cut]),
                Err(ViconError::Truncated),
                "cut {cut}"
            );
        }
        let mut long = good.clone();
        long.push(0);
        assert_eq!(decode(&long), Err(ViconError::Trailing(1)));
        let mut small = good.clone();
        small[6..8].copy_from_slice(&10u16.to_le_bytes());
        assert_eq!(decode(&small), Err(ViconError::ItemSize(10)));
        let nan = packet(1, &[(0, "Hips", [f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0])], 0);
        assert_eq!(decode(&nan), Err(ViconError::NonFinite));
        // Random bytes never panic, and what decodes reads in full.
        let mut x = 0x1234_5678_u32;
        for n in 0..2_000 {
            let bytes: Vec<u8> = (0..(n % 300))
                .map(|_| {
                    x ^= x << 13;
                    x ^= x >> 17;
                    x ^= x << 5;
                    x as u8
                })
                .collect();
            if let Ok(p) = decode(&bytes) {
                assert_eq!(p.objects().count(), p.len());
            }
        }
    }
}
