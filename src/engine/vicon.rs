//! The Vicon Tracker UDP object stream (what Tracker sends to port 51001), decoded by hand: it is
//! a small fixed binary layout with no published crate.
//!
//! Little-endian: `u32 frame_number`, `u8 items`, then per item `u8 id`, `u16 size` (bytes of the
//! item after this field, at least 72), `char[24] name` (NUL-padded), `f64` translation x, y, z
//! in mm and `f64` rotation x, y, z in rad; bytes of an item beyond 72 are skipped.

/// One tracked object.
#[derive(Debug, Clone, PartialEq)]
pub struct ViconObject {
    /// Item id.
    pub id: u8,
    /// Object name.
    pub name: String,
    /// Translation, mm.
    pub translation_mm: [f64; 3],
    /// Rotation, rad (x, y, z).
    pub rotation_rad: [f64; 3],
}

/// One packet.
#[derive(Debug, Clone, PartialEq)]
pub struct ViconPacket {
    /// Tracker's frame number.
    pub frame_number: u32,
    /// The objects in it.
    pub objects: Vec<ViconObject>,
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

const ITEM_BODY: usize = 24 + 6 * 8;

/// Decodes one datagram.
pub fn decode(bytes: &[u8]) -> Result<ViconPacket, ViconError> {
    let take = |at: usize, n: usize| bytes.get(at..at + n).ok_or(ViconError::Truncated);
    let frame_number =
        u32::from_le_bytes(take(0, 4)?.try_into().map_err(|_| ViconError::Truncated)?);
    let items = take(4, 1)?[0];
    let mut at = 5;
    let mut objects = Vec::with_capacity(items as usize);
    for _ in 0..items {
        let id = take(at, 1)?[0];
        let size = u16::from_le_bytes([take(at + 1, 1)?[0], take(at + 2, 1)?[0]]);
        if (size as usize) < ITEM_BODY {
            return Err(ViconError::ItemSize(size));
        }
        let body = take(at + 3, size as usize)?;
        let name_bytes = &body[..24];
        let end = name_bytes.iter().position(|b| *b == 0).unwrap_or(24);
        let name = String::from_utf8_lossy(&name_bytes[..end]).into_owned();
        let f = |k: usize| {
            let s = 24 + 8 * k;
            f64::from_le_bytes(body[s..s + 8].try_into().unwrap_or([0; 8]))
        };
        let translation_mm = [f(0), f(1), f(2)];
        let rotation_rad = [f(3), f(4), f(5)];
        if translation_mm
            .iter()
            .chain(&rotation_rad)
            .any(|v| !v.is_finite())
        {
            return Err(ViconError::NonFinite);
        }
        objects.push(ViconObject {
            id,
            name,
            translation_mm,
            rotation_rad,
        });
        at += 3 + size as usize;
    }
    if at != bytes.len() {
        return Err(ViconError::Trailing(bytes.len() - at));
    }
    Ok(ViconPacket {
        frame_number,
        objects,
    })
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
        assert_eq!(p.objects.len(), 2);
        assert_eq!(p.objects[0].name, "Hips");
        assert_eq!(p.objects[0].translation_mm, [10.0, 20.0, 930.5]);
        assert_eq!(p.objects[0].rotation_rad, [0.1, -0.2, 3.0]);
        assert_eq!(
            (p.objects[1].id, p.objects[1].name.as_str()),
            (1, "LeftFoot")
        );
        // Larger items: the extra bytes are skipped.
        let p = decode(&packet(3, &[(4, "Wand", [0.0; 6])], 8)).unwrap();
        assert_eq!(p.objects[0].name, "Wand");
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
        // Random bytes never panic.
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
            let _ = decode(&bytes);
        }
    }
}
