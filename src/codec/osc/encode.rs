//! Encoding motif's OSC messages into a caller's buffer, allocating nothing once the buffer has
//! grown to the largest message: what `motif replay` and the restyle stage send per frame.
//!
//! Written by hand for the few fixed shapes motif sends (a bundle around `/motif/frame` or
//! `/motif/markers ,si f…`, and `/motif/style ,sssf`) because `rosc`'s encoder takes an owned
//! packet, which costs a `String` and a `Vec` of arguments per frame; the tests check the bytes
//! against `rosc`'s encoder.

use super::decode::{
    FRAME_ADDRESS, MARKERS_ADDRESS, SKELETON_ADDRESS, STYLE_ADDRESS, seconds_timetag,
};
use super::style::StyleCommand;

/// Appends an OSC string: its bytes, a NUL, and NULs to a multiple of 4.
fn string(out: &mut Vec<u8>, s: &str) {
    out.extend_from_slice(s.as_bytes());
    let pad = 4 - s.len() % 4;
    out.extend(std::iter::repeat_n(0u8, pad));
}

/// Appends a type tag string: `,`, then `head`, then `count` times `repeat`.
fn type_tags(out: &mut Vec<u8>, head: &[u8], repeat: u8, count: usize) {
    let len = 1 + head.len() + count;
    out.push(b',');
    out.extend_from_slice(head);
    out.extend(std::iter::repeat_n(repeat, count));
    out.extend(std::iter::repeat_n(0u8, 4 - len % 4));
}

/// Clears `out` and writes one frame as a bundle with the capture time as its timetag (what
/// `motif replay` sends); `None` is "immediately".
pub fn encode_frame_into(
    out: &mut Vec<u8>,
    performer: &str,
    number: u64,
    values: &[f64],
    capture_time: Option<f64>,
) {
    encode_into(out, FRAME_ADDRESS, performer, number, values, capture_time);
}

/// [`encode_frame_into`] for a marker frame (x, y, z per marker).
pub fn encode_markers_into(
    out: &mut Vec<u8>,
    performer: &str,
    number: u64,
    positions: &[f64],
    capture_time: Option<f64>,
) {
    encode_into(
        out,
        MARKERS_ADDRESS,
        performer,
        number,
        positions,
        capture_time,
    );
}

fn encode_into(
    out: &mut Vec<u8>,
    address: &str,
    performer: &str,
    number: u64,
    values: &[f64],
    capture_time: Option<f64>,
) {
    out.clear();
    out.extend_from_slice(b"#bundle\0");
    let (seconds, fractional) = capture_time.map_or((0, 1), |t| {
        let tag = seconds_timetag(t);
        (tag.seconds, tag.fractional)
    });
    out.extend_from_slice(&seconds.to_be_bytes());
    out.extend_from_slice(&fractional.to_be_bytes());
    let size_at = out.len();
    out.extend_from_slice(&[0; 4]);
    string(out, address);
    type_tags(out, b"si", b'f', values.len());
    string(out, performer);
    // The frame number as OSC's 32-bit integer (it wraps past 2³¹ − 1, as rosc's does).
    out.extend_from_slice(&(number as i32).to_be_bytes());
    for v in values {
        out.extend_from_slice(&(*v as f32).to_be_bytes());
    }
    let size = (out.len() - size_at - 4) as u32;
    out[size_at..size_at + 4].copy_from_slice(&size.to_be_bytes());
}

/// Clears `out` and writes a style request (what a controller sends).
pub fn encode_style_into(out: &mut Vec<u8>, command: &StyleCommand) {
    out.clear();
    string(out, STYLE_ADDRESS);
    type_tags(out, b"sssf", 0, 0);
    for s in [&command.performer, &command.from, &command.to] {
        string(out, s);
    }
    out.extend_from_slice(&(command.weight as f32).to_be_bytes());
}

/// A performer's skeleton message: its name, then the hierarchy's text (`/motif/skeleton ,ss`).
pub fn encode_skeleton(performer: &str, text: &str) -> Vec<u8> {
    let mut out = Vec::new();
    string(&mut out, SKELETON_ADDRESS);
    type_tags(&mut out, b"ss", 0, 0);
    string(&mut out, performer);
    string(&mut out, text);
    out
}

/// One frame's datagram ([`encode_frame_into`] into a new buffer).
pub fn encode_frame(
    performer: &str,
    number: u64,
    values: &[f64],
    capture_time: Option<f64>,
) -> Vec<u8> {
    let mut out = Vec::new();
    encode_frame_into(&mut out, performer, number, values, capture_time);
    out
}

/// One marker frame's datagram ([`encode_markers_into`] into a new buffer).
pub fn encode_markers(
    performer: &str,
    number: u64,
    positions: &[f64],
    capture_time: Option<f64>,
) -> Vec<u8> {
    let mut out = Vec::new();
    encode_markers_into(&mut out, performer, number, positions, capture_time);
    out
}

/// A style request's datagram ([`encode_style_into`] into a new buffer).
pub fn encode_style(command: &StyleCommand) -> Vec<u8> {
    let mut out = Vec::new();
    encode_style_into(&mut out, command);
    out
}

#[cfg(test)]
mod tests {
    use rosc::{OscBundle, OscMessage, OscPacket, OscTime, OscType};

    use super::*;

    /// What rosc's encoder makes of the same frame: the reference for the hand encoder.
    fn rosc_frame(
        address: &str,
        performer: &str,
        number: u64,
        values: &[f64],
        time: Option<f64>,
    ) -> Vec<u8> {
        let mut args = vec![
            OscType::String(performer.to_string()),
            OscType::Int(number as i32),
        ];
        args.extend(values.iter().map(|v| OscType::Float(*v as f32)));
        let timetag = time.map_or(
            OscTime {
                seconds: 0,
                fractional: 1,
            },
            seconds_timetag,
        );
        let message = OscPacket::Message(OscMessage {
            addr: address.to_string(),
            args,
        });
        rosc::encoder::encode(&OscPacket::Bundle(OscBundle {
            timetag,
            content: vec![message],
        }))
        .unwrap()
    }

    #[test]
    fn frames_are_the_bytes_rosc_encodes() {
        let mut out = Vec::new();
        for performer in ["", "a", "ab", "abc", "abcd", "alice", "performer-7"] {
            for n in 0..7 {
                let values: Vec<f64> = (0..n).map(|k| k as f64 * 1.25 - 3.0).collect();
                for (number, time) in [
                    (0, None),
                    (42, Some(1_700_000_000.25)),
                    (u64::from(u32::MAX) + 5, Some(0.5)),
                ] {
                    encode_frame_into(&mut out, performer, number, &values, time);
                    let reference = rosc_frame(FRAME_ADDRESS, performer, number, &values, time);
                    assert_eq!(out, reference, "{performer:?} {n} {number}");
                    encode_markers_into(&mut out, performer, number, &values, time);
                    let reference = rosc_frame(MARKERS_ADDRESS, performer, number, &values, time);
                    assert_eq!(out, reference, "markers {performer:?} {n} {number}");
                }
            }
        }
    }

    #[test]
    fn style_requests_are_the_bytes_rosc_encodes() {
        let mut out = Vec::new();
        for (performer, from, to) in [("a", "masculine", "feminine"), ("alice", "old", "young")] {
            let command = StyleCommand {
                performer: performer.into(),
                from: from.into(),
                to: to.into(),
                weight: 0.75,
            };
            encode_style_into(&mut out, &command);
            let reference = rosc::encoder::encode(&OscPacket::Message(OscMessage {
                addr: STYLE_ADDRESS.into(),
                args: vec![
                    OscType::String(performer.into()),
                    OscType::String(from.into()),
                    OscType::String(to.into()),
                    OscType::Float(0.75),
                ],
            }))
            .unwrap();
            assert_eq!(out, reference);
        }
    }

    #[test]
    fn a_reused_buffer_does_not_grow_after_the_largest_frame() {
        let mut out = Vec::new();
        let values = [0.5; 66];
        encode_frame_into(&mut out, "alice", 1, &values, Some(10.0));
        let capacity = out.capacity();
        for n in 0..100 {
            encode_frame_into(&mut out, "alice", n, &values, Some(10.0 + n as f64));
        }
        assert_eq!(out.capacity(), capacity);
    }
}
