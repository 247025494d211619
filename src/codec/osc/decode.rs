//! Decoding motif's OSC input (`docs/PROTOCOL.md`) with `rosc`.
//!
//! `/motif/frame ,si f…`: performer, frame number, then one float per channel in the
//! performer's skeleton channel order; `/motif/markers ,si f…`: performer, frame number, then
//! x, y, z per marker in the order the performer's config names them. Bundles are taken message by message; a bundle's timetag,
//! when set (not "immediately"), is the capture time of its frames. Anything else is rejected
//! with a reason, and a bad message inside a bundle does not spoil the good ones beside it.

use rosc::{OscBundle, OscMessage, OscPacket, OscTime, OscType};

use super::style::StyleCommand;

/// The address of joint frames.
pub const FRAME_ADDRESS: &str = "/motif/frame";
/// The address of marker frames: performer, frame number, then x, y, z per marker.
pub const MARKERS_ADDRESS: &str = "/motif/markers";
/// The address of style requests: performer, from, to, weight.
pub const STYLE_ADDRESS: &str = "/motif/style";
/// The address of a performer's skeleton: performer, then its hierarchy as BVH or ASF text.
pub const SKELETON_ADDRESS: &str = "/motif/skeleton";

/// One joint frame as received.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameMessage {
    /// Who it is.
    pub performer: String,
    /// The sender's frame number.
    pub number: u64,
    /// Channel values.
    pub values: Vec<f64>,
    /// Capture time (seconds since the Unix epoch) from the enclosing bundle's timetag.
    pub capture_time: Option<f64>,
    /// A `/motif/markers` frame (x, y, z per marker) rather than joint channels.
    pub markers: bool,
}

/// A performer's skeleton as received: the text of a BVH hierarchy or an ASF file, not yet read.
#[derive(Debug, Clone, PartialEq)]
pub struct SkeletonMessage {
    /// Whose it is.
    pub performer: String,
    /// The hierarchy's text.
    pub text: String,
}

/// Why a datagram or message was not taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Rejection {
    /// Not an OSC packet (or truncated).
    NotOsc,
    /// Longer than `limits.max_datagram`.
    Oversize,
    /// An address motif does not take.
    UnknownAddress,
    /// `/motif/markers` whose values are not x, y, z triples.
    Markers,
    /// `/motif/markers` for a performer not declared with `markers`, or `/motif/frame` for one
    /// that is.
    WrongKind,
    /// `/motif/frame` without a performer name and an integer frame number first.
    BadHeader,
    /// A channel value that is not a float (or not finite).
    BadValue,
    /// A negative frame number.
    NegativeNumber,
    /// `/motif/style` that is not `s performer s from s to f weight`.
    BadStyle,
    /// `/motif/skeleton` that is not `s performer` then `s text` (or `b` UTF-8 text).
    BadSkeleton,
}

impl Rejection {
    /// A short name for counters and logs.
    pub fn name(self) -> &'static str {
        match self {
            Rejection::NotOsc => "not_osc",
            Rejection::Oversize => "oversize",
            Rejection::UnknownAddress => "unknown_address",
            Rejection::Markers => "markers_not_triples",
            Rejection::WrongKind => "wrong_kind_for_performer",
            Rejection::BadHeader => "bad_header",
            Rejection::BadValue => "bad_value",
            Rejection::NegativeNumber => "negative_frame_number",
            Rejection::BadStyle => "bad_style_request",
            Rejection::BadSkeleton => "bad_skeleton_message",
        }
    }
}

/// Seconds between the NTP epoch (1900) and the Unix epoch (1970).
const NTP_UNIX: f64 = 2_208_988_800.0;

/// An OSC timetag as Unix seconds; `None` for "immediately" (0, 1).
pub fn timetag_seconds(t: OscTime) -> Option<f64> {
    if t.seconds == 0 && t.fractional <= 1 {
        return None;
    }
    Some(t.seconds as f64 - NTP_UNIX + t.fractional as f64 / 4_294_967_296.0)
}

/// Unix seconds as an OSC timetag.
pub fn seconds_timetag(unix: f64) -> OscTime {
    let ntp = unix + NTP_UNIX;
    let seconds = ntp.floor();
    OscTime {
        seconds: seconds as u32,
        fractional: ((ntp - seconds) * 4_294_967_296.0) as u32,
    }
}

/// What one datagram held.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Decoded {
    /// Frames, in order.
    pub frames: Vec<FrameMessage>,
    /// Style requests, in order.
    pub styles: Vec<StyleCommand>,
    /// Skeletons, in order.
    pub skeletons: Vec<SkeletonMessage>,
    /// A rejection for each part that was not taken.
    pub rejected: Vec<Rejection>,
}

/// Decodes one datagram: the frames and style requests it holds, and a rejection for each part
/// that was not taken.
pub fn decode(bytes: &[u8], max_datagram: usize) -> Decoded {
    let mut out = Decoded::default();
    if bytes.len() > max_datagram {
        out.rejected.push(Rejection::Oversize);
        return out;
    }
    match rosc::decoder::decode_udp(bytes) {
        Ok(([], packet)) => walk(&packet, None, &mut out),
        _ => out.rejected.push(Rejection::NotOsc),
    }
    out
}

fn walk(packet: &OscPacket, time: Option<f64>, out: &mut Decoded) {
    match packet {
        OscPacket::Message(m) if m.addr == STYLE_ADDRESS => match style(m) {
            Some(s) => out.styles.push(s),
            None => out.rejected.push(Rejection::BadStyle),
        },
        OscPacket::Message(m) if m.addr == SKELETON_ADDRESS => match skeleton(m) {
            Some(s) => out.skeletons.push(s),
            None => out.rejected.push(Rejection::BadSkeleton),
        },
        OscPacket::Message(m) => match message(m, time) {
            Ok(f) => out.frames.push(f),
            Err(r) => out.rejected.push(r),
        },
        OscPacket::Bundle(OscBundle { timetag, content }) => {
            let time = timetag_seconds(*timetag).or(time);
            for p in content {
                walk(p, time, out);
            }
        }
    }
}

/// `/motif/style ,sssf`: performer, from, to, weight (a float, double or integer).
fn style(m: &OscMessage) -> Option<StyleCommand> {
    let text = |i: usize| match m.args.get(i) {
        Some(OscType::String(s)) if !s.is_empty() => Some(s.clone()),
        _ => None,
    };
    let weight = match m.args.get(3) {
        Some(OscType::Float(f)) => f64::from(*f),
        Some(OscType::Double(f)) => *f,
        Some(OscType::Int(i)) => f64::from(*i),
        _ => return None,
    };
    (m.args.len() == 4 && weight.is_finite()).then_some(())?;
    Some(StyleCommand {
        performer: text(0)?,
        from: text(1)?,
        to: text(2)?,
        weight,
    })
}

/// `/motif/skeleton ,ss` (or `,sb`): performer, then the hierarchy's text.
fn skeleton(m: &OscMessage) -> Option<SkeletonMessage> {
    let [OscType::String(performer), text] = m.args.as_slice() else {
        return None;
    };
    let text = match text {
        OscType::String(t) => t.clone(),
        OscType::Blob(b) => String::from_utf8(b.clone()).ok()?,
        _ => return None,
    };
    (!performer.is_empty() && !text.trim().is_empty()).then(|| SkeletonMessage {
        performer: performer.clone(),
        text,
    })
}

fn message(m: &OscMessage, capture_time: Option<f64>) -> Result<FrameMessage, Rejection> {
    let markers = match m.addr.as_str() {
        FRAME_ADDRESS => false,
        MARKERS_ADDRESS => true,
        _ => return Err(Rejection::UnknownAddress),
    };
    let (performer, number) = match (m.args.first(), m.args.get(1)) {
        (Some(OscType::String(p)), Some(OscType::Int(n))) if !p.is_empty() => {
            (p.clone(), i64::from(*n))
        }
        (Some(OscType::String(p)), Some(OscType::Long(n))) if !p.is_empty() => (p.clone(), *n),
        _ => return Err(Rejection::BadHeader),
    };
    let number = u64::try_from(number).map_err(|_| Rejection::NegativeNumber)?;
    let values = m.args[2..]
        .iter()
        .map(|a| match a {
            OscType::Float(f) if f.is_finite() => Ok(f64::from(*f)),
            OscType::Double(f) if f.is_finite() => Ok(*f),
            _ => Err(Rejection::BadValue),
        })
        .collect::<Result<Vec<f64>, Rejection>>()?;
    if markers && values.len() % 3 != 0 {
        return Err(Rejection::Markers);
    }
    Ok(FrameMessage {
        performer,
        number,
        values,
        capture_time,
        markers,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::codec::osc::{encode_frame, encode_style};

    #[test]
    fn frames_round_trip_and_bad_parts_are_rejected_with_reasons() {
        let bytes = encode_frame("alice", 42, &[1.5, -2.0, 3.25], Some(1_700_000_000.25));
        let Decoded {
            frames, rejected, ..
        } = decode(&bytes, 65_507);
        assert!(rejected.is_empty());
        assert_eq!(frames.len(), 1);
        let f = &frames[0];
        assert_eq!((f.performer.as_str(), f.number), ("alice", 42));
        assert_eq!(f.values, vec![1.5, -2.0, 3.25]);
        assert!((f.capture_time.unwrap() - 1_700_000_000.25).abs() < 1e-6);

        // A bundle with one good and three bad messages.
        let good = OscMessage {
            addr: FRAME_ADDRESS.into(),
            args: vec![
                OscType::String("bob".into()),
                OscType::Int(1),
                OscType::Float(0.5),
            ],
        };
        let wrong_type = OscMessage {
            addr: FRAME_ADDRESS.into(),
            args: vec![
                OscType::String("bob".into()),
                OscType::Int(2),
                OscType::Int(7),
            ],
        };
        let no_number = OscMessage {
            addr: FRAME_ADDRESS.into(),
            args: vec![OscType::String("bob".into()), OscType::Float(2.0)],
        };
        let elsewhere = OscMessage {
            addr: "/other".into(),
            args: vec![],
        };
        let bundle = OscPacket::Bundle(OscBundle {
            timetag: OscTime {
                seconds: 0,
                fractional: 1,
            },
            content: [good, wrong_type, no_number, elsewhere]
                .into_iter()
                .map(OscPacket::Message)
                .collect(),
        });
        let bytes = rosc::encoder::encode(&bundle).unwrap();
        let Decoded {
            frames, rejected, ..
        } = decode(&bytes, 65_507);
        assert_eq!(frames.len(), 1);
        assert_eq!(frames[0].capture_time, None);
        assert_eq!(
            rejected,
            vec![
                Rejection::BadValue,
                Rejection::BadHeader,
                Rejection::UnknownAddress
            ]
        );
        // Truncated, random and oversize datagrams.
        assert_eq!(
            decode(&bytes[..bytes.len() - 3], 65_507).rejected,
            vec![Rejection::NotOsc]
        );
        assert_eq!(
            decode(b"\x01\x02garbage", 65_507).rejected,
            vec![Rejection::NotOsc]
        );
        assert_eq!(decode(&bytes, 16).rejected, vec![Rejection::Oversize]);
    }

    #[test]
    fn style_requests_round_trip_and_malformed_ones_are_rejected() {
        let command = StyleCommand {
            performer: "alice".into(),
            from: "masculine".into(),
            to: "feminine".into(),
            weight: 0.75,
        };
        let d = decode(&encode_style(&command), 65_507);
        assert_eq!(
            (d.styles, d.frames.len(), d.rejected.len()),
            (vec![command], 0, 0)
        );
        let bad = |args: Vec<OscType>| {
            let packet = OscPacket::Message(OscMessage {
                addr: STYLE_ADDRESS.into(),
                args,
            });
            decode(&rosc::encoder::encode(&packet).unwrap(), 65_507).rejected
        };
        let s = |t: &str| OscType::String(t.into());
        for args in [
            vec![s("alice"), s("masculine"), s("feminine")],
            vec![s("alice"), s("masculine"), s("feminine"), s("1")],
            vec![s(""), s("masculine"), s("feminine"), OscType::Float(1.0)],
            vec![
                s("alice"),
                s("masculine"),
                s("feminine"),
                OscType::Float(f32::NAN),
            ],
            vec![
                s("a"),
                s("b"),
                s("c"),
                OscType::Float(1.0),
                OscType::Float(1.0),
            ],
        ] {
            assert_eq!(bad(args.clone()), vec![Rejection::BadStyle], "{args:?}");
        }
        // An integer weight is a weight.
        let d = decode(
            &rosc::encoder::encode(&OscPacket::Message(OscMessage {
                addr: STYLE_ADDRESS.into(),
                args: vec![s("a"), s("b"), s("c"), OscType::Int(1)],
            }))
            .unwrap(),
            65_507,
        );
        assert_eq!(d.styles[0].weight, 1.0);
    }
}
