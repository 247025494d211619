use proptest::prelude::*;
use rosc::{OscBundle, OscMessage, OscPacket, OscTime, OscType};

use super::*;
use crate::codec::osc::{
    SKELETON_ADDRESS, STYLE_ADDRESS, encode_frame, encode_markers, encode_skeleton, encode_style,
    seconds_timetag,
};

/// What a datagram gave, in order: rejections, skeletons, frames (owned), style requests.
fn parts(bytes: &[u8], max: usize) -> Vec<String> {
    let mut out = Vec::new();
    decode_with(bytes, max, |p| {
        out.push(match p {
            Part::Frame(f) => format!("{:?}", f.to_message()),
            Part::Style(s) => format!("{s:?}"),
            Part::Skeleton(s) => format!("{s:?}"),
            Part::Rejected(r) => format!("{r:?}"),
        })
    });
    out
}

/// The same from `rosc` alone.
fn reference(bytes: &[u8], max: usize) -> Vec<String> {
    let d = decode(bytes, max);
    let mut out: Vec<String> = d.rejected.iter().map(|r| format!("{r:?}")).collect();
    out.extend(d.skeletons.iter().map(|s| format!("{s:?}")));
    out.extend(d.frames.iter().map(|f| format!("{f:?}")));
    out.extend(d.styles.iter().map(|s| format!("{s:?}")));
    out
}

/// Whether the datagram was read in place (not through `rosc`).
fn in_place(bytes: &[u8]) -> bool {
    read(bytes, Check::Values, &mut |_| {})
}

#[test]
fn what_motif_sends_is_read_in_place_as_rosc_reads_it() {
    let values = [1.5, -2.0, 3.25, 1e-30, -0.0];
    for bytes in [
        encode_frame("alice", 42, &values, Some(1_700_000_000.25)),
        encode_frame("bob", 0, &values, None),
        encode_frame("ü", 1 << 30, &[], None),
        encode_markers("carol", 7, &[1.0, 2.0, 3.0], None),
    ] {
        assert!(in_place(&bytes));
        assert_eq!(parts(&bytes, 65_507), reference(&bytes, 65_507));
        assert!(!parts(&bytes, 65_507)[0].starts_with("Not"));
    }
    // A bare message and a bundle of two performers' frames, with doubles and a long number.
    let message = |name: &str, number: OscType| OscMessage {
        addr: FRAME_ADDRESS.into(),
        args: vec![
            OscType::String(name.into()),
            number,
            OscType::Float(0.5),
            OscType::Double(-1e300),
        ],
    };
    let bare = rosc::encoder::encode(&OscPacket::Message(message("a", OscType::Int(3)))).unwrap();
    let bundle = rosc::encoder::encode(&OscPacket::Bundle(OscBundle {
        timetag: seconds_timetag(1_800_000_000.5),
        content: vec![
            OscPacket::Message(message("a", OscType::Int(3))),
            OscPacket::Message(message("bb", OscType::Long(1 << 40))),
        ],
    }))
    .unwrap();
    for bytes in [bare, bundle] {
        assert!(in_place(&bytes));
        let got = parts(&bytes, 65_507);
        assert_eq!(got, reference(&bytes, 65_507));
        assert!(got.iter().all(|p| p.starts_with("FrameMessage")), "{got:?}");
    }
    // A style request and an oversize frame go through rosc, with the same answers.
    let style = encode_style(&StyleCommand {
        performer: "alice".into(),
        from: "masculine".into(),
        to: "feminine".into(),
        weight: 0.5,
    });
    assert!(!in_place(&style));
    assert_eq!(parts(&style, 65_507), reference(&style, 65_507));
    let frame = encode_frame("alice", 1, &values, None);
    assert_eq!(parts(&frame, 16), vec!["Oversize".to_string()]);
}

#[test]
fn irregular_frames_go_through_rosc_and_get_its_answers() {
    let s = |t: &str| OscType::String(t.into());
    let message = |addr: &str, args: Vec<OscType>| {
        OscPacket::Message(OscMessage {
            addr: addr.into(),
            args,
        })
    };
    let cases = [
        message(
            FRAME_ADDRESS,
            vec![s("a"), OscType::Int(-1), OscType::Float(1.0)],
        ),
        message(
            FRAME_ADDRESS,
            vec![s(""), OscType::Int(1), OscType::Float(1.0)],
        ),
        message(
            FRAME_ADDRESS,
            vec![s("a"), OscType::Int(1), OscType::Float(f32::NAN)],
        ),
        message(
            FRAME_ADDRESS,
            vec![s("a"), OscType::Int(1), OscType::Double(f64::INFINITY)],
        ),
        message(
            FRAME_ADDRESS,
            vec![s("a"), OscType::Int(1), OscType::Int(2)],
        ),
        message(FRAME_ADDRESS, vec![s("a"), OscType::Float(1.0)]),
        message(
            MARKERS_ADDRESS,
            vec![s("a"), OscType::Int(1), OscType::Float(1.0)],
        ),
        message("/motif/other", vec![s("a"), OscType::Int(1)]),
        // A bundle in a bundle, and a frame beside a style request.
        OscPacket::Bundle(OscBundle {
            timetag: OscTime {
                seconds: 0,
                fractional: 1,
            },
            content: vec![
                OscPacket::Bundle(OscBundle {
                    timetag: seconds_timetag(1_700_000_000.0),
                    content: vec![message(
                        FRAME_ADDRESS,
                        vec![s("a"), OscType::Int(1), OscType::Float(1.0)],
                    )],
                }),
                message(
                    STYLE_ADDRESS,
                    vec![s("a"), s("b"), s("c"), OscType::Float(1.0)],
                ),
                message(
                    FRAME_ADDRESS,
                    vec![s("a"), OscType::Int(2), OscType::Float(1.0)],
                ),
            ],
        }),
    ];
    for packet in cases {
        let bytes = rosc::encoder::encode(&packet).unwrap();
        assert!(!in_place(&bytes), "{packet:?}");
        assert_eq!(
            parts(&bytes, 65_507),
            reference(&bytes, 65_507),
            "{packet:?}"
        );
    }
}

/// A bundle of frames from generated performers, numbers and values.
fn frames() -> impl Strategy<Value = Vec<u8>> {
    let frame = (
        "[a-z]{0,6}",
        any::<i32>(),
        prop::collection::vec(
            prop_oneof![
                any::<f32>().prop_map(OscType::Float),
                Just(OscType::Double(2.5))
            ],
            0..8,
        ),
        any::<bool>(),
    )
        .prop_map(|(name, number, values, markers)| {
            let mut args = vec![OscType::String(name), OscType::Int(number)];
            args.extend(values);
            let addr = if markers {
                MARKERS_ADDRESS
            } else {
                FRAME_ADDRESS
            };
            OscPacket::Message(OscMessage {
                addr: addr.into(),
                args,
            })
        });
    (
        prop::collection::vec(frame, 1..4),
        any::<bool>(),
        any::<u32>(),
    )
        .prop_map(|(mut content, bare, seconds)| {
            let packet = if bare {
                content.swap_remove(0)
            } else {
                OscPacket::Bundle(OscBundle {
                    timetag: OscTime {
                        seconds,
                        fractional: 7,
                    },
                    content,
                })
            };
            rosc::encoder::encode(&packet).unwrap()
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2_000))]

    /// Generated frames, some bytes changed, perhaps cut short or lengthened: the parts are
    /// those `rosc` gives, whether read in place or not.
    #[test]
    fn every_datagram_gives_what_rosc_gives(
        bytes in frames(),
        changes in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 0..3),
        cut in any::<prop::sample::Index>(),
        cut_kind in 0u8..4,
    ) {
        let mut bytes = bytes;
        for (at, value) in changes {
            let i = at.index(bytes.len());
            bytes[i] = value;
        }
        match cut_kind {
            0 => bytes.truncate(cut.index(bytes.len() + 1)),
            1 => bytes.extend_from_slice(&[0, 0, 0, 0]),
            _ => {}
        }
        prop_assert_eq!(parts(&bytes, 65_507), reference(&bytes, 65_507));
    }
}

/// A skeleton in a bundle comes before the frames beside it, so they are read with it; a blob
/// of UTF-8 is taken as text; anything else at the address is a counted rejection.
#[test]
fn skeletons_come_before_their_bundle_s_frames_and_bad_ones_are_rejected() {
    let text = "HIERARCHY\nROOT Hips\n{\n}\n";
    let skeleton = |args: Vec<OscType>| {
        OscPacket::Message(OscMessage {
            addr: SKELETON_ADDRESS.into(),
            args,
        })
    };
    let frame = rosc::decoder::decode_udp(&encode_frame("alice", 1, &[0.5], None))
        .unwrap()
        .1;
    let bundle = OscPacket::Bundle(OscBundle {
        timetag: OscTime {
            seconds: 0,
            fractional: 1,
        },
        content: vec![
            frame,
            skeleton(vec![
                OscType::String("alice".into()),
                OscType::Blob(text.as_bytes().to_vec()),
            ]),
            skeleton(vec![OscType::String("alice".into()), OscType::Int(1)]),
            skeleton(vec![
                OscType::String("".into()),
                OscType::String(text.into()),
            ]),
            skeleton(vec![OscType::String("alice".into())]),
        ],
    });
    let bytes = rosc::encoder::encode(&bundle).unwrap();
    let got = parts(&bytes, 65_507);
    assert_eq!(got, reference(&bytes, 65_507));
    assert_eq!(got.len(), 5, "{got:?}");
    assert!(got[..3].iter().all(|p| p == "BadSkeleton"), "{got:?}");
    assert!(got[3].starts_with("SkeletonMessage"), "{got:?}");
    assert!(got[3].contains("ROOT Hips"), "{got:?}");
    assert!(got[4].contains("alice"), "{got:?}");
    let plain = encode_skeleton("bob", text);
    assert_eq!(
        decode(&plain, 65_507).skeletons,
        vec![SkeletonMessage {
            performer: "bob".into(),
            text: text.into()
        }]
    );
}
