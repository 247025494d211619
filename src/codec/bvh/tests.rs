//! Unit tests for the BVH codec on small hand-written texts. Real files are tested in
//! `tests/bvh_corpus.rs`; malformed files in `tests/bvh_malformed.rs`.

use super::*;
use crate::frame::Motion;
use crate::skeleton::{Axis, ChannelKind};

const SMALL: &str = "HIERARCHY
ROOT Hips
{
\tOFFSET 0 0 0
\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
\tJOINT Leg
\t{
\t\tOFFSET 1.5 -2 0
\t\tCHANNELS 3 Zrotation Yrotation Xrotation
\t\tEnd Site
\t\t{
\t\t\tOFFSET 0 -3 0
\t\t}
\t}
}
MOTION
Frames: 2
Frame Time: 0.0333333
1 2 3 4 5 6 7 8 9
-1 -2 -3 -4 -5 -6 -7 -8 -9.5e-3
";

#[test]
fn reads_a_small_file() {
    let bvh = parse(SMALL).unwrap();
    let joints = bvh.skeleton.joints();
    assert_eq!(joints.len(), 2);
    assert_eq!(joints[1].name, "Leg");
    assert_eq!(joints[1].parent, Some(0));
    assert_eq!(joints[1].first_channel, 6);
    assert_eq!(joints[1].rotation_order(), vec![Axis::Z, Axis::Y, Axis::X]);
    assert_eq!(joints[1].end_site.unwrap().y, -3.0);
    assert_eq!(bvh.motion.len(), 2);
    assert_eq!(bvh.motion.frame(1)[8], -9.5e-3);
    assert_eq!(bvh.motion.frame_time(), 0.0333333);
    assert!(bvh.warnings.is_empty());
}

#[test]
fn accepts_what_real_exporters_write() {
    // BOM, CRLF, lower-case keywords and `end site`, a name with a space and a colon, `{` on the
    // name's line, a 0-channel joint, two roots, loose `Frames:`/`Frame Time:` spacing, a
    // leading-dot frame time, a wrapped row, and one row more than declared.
    let text = "\u{feff}hierarchy\r\nROOT mixamorig:Hips {\r\n  offset 0 0 0\r\n  \
        channels 3 xposition YPOSITION Zposition\r\n  JOINT Left Leg\r\n  {\r\n    OFFSET 1 0 0\r\n    \
        CHANNELS 0\r\n    end site\r\n    {\r\n      OFFSET 0 1 0\r\n    }\r\n  }\r\n}\r\n\
        ROOT Prop\r\n{\r\n OFFSET 0 0 0\r\n CHANNELS 1 Yrotation\r\n}\r\n\
        MOTION\r\nFrames:1\r\nFrame   Time:\t.0083333\r\n1 2\r\n3 4\r\n5 6 7 8\r\n";
    let bvh = parse(text).unwrap();
    let names: Vec<_> = bvh
        .skeleton
        .joints()
        .iter()
        .map(|j| j.name.as_str())
        .collect();
    assert_eq!(names, ["mixamorig:Hips", "Left Leg", "Prop"]);
    assert_eq!(bvh.skeleton.joints()[2].parent, None);
    assert_eq!(bvh.skeleton.channel_count(), 4);
    assert_eq!(bvh.motion.len(), 2);
    assert_eq!(bvh.motion.frame(0), &[1.0, 2.0, 3.0, 4.0]);
    assert_eq!(bvh.motion.frame_time(), 0.0083333);
    assert_eq!(
        bvh.warnings,
        vec![BvhWarning::FrameCountMismatch {
            line: 21,
            declared: 1,
            found: 2
        }]
    );
    assert_eq!(
        bvh.skeleton.joints()[0].channels,
        vec![
            ChannelKind::Position(Axis::X),
            ChannelKind::Position(Axis::Y),
            ChannelKind::Position(Axis::Z)
        ]
    );
}

#[test]
fn frame_count_policy_decides_between_warning_and_error() {
    // Two rows short is within the tolerance (at least 2 frames); three is not.
    assert_eq!(
        parse(&SMALL.replace("Frames: 2", "Frames: 4"))
            .unwrap()
            .warnings
            .len(),
        1
    );
    let short = SMALL.replace("Frames: 2", "Frames: 5");
    let err = parse(&short).unwrap_err();
    assert_eq!(
        err.kind,
        BvhErrorKind::MissingFrames {
            declared: 5,
            found: 2
        }
    );
    assert_eq!(err.line, 17);
    let accept = ParseOptions {
        frame_count: FrameCountPolicy::AcceptRows,
        ..Default::default()
    };
    assert_eq!(
        parse_with(short.as_bytes(), &accept).unwrap().motion.len(),
        2
    );
    let off_by_one = SMALL.replace("Frames: 2", "Frames: 3");
    assert_eq!(parse(&off_by_one).unwrap().warnings.len(), 1);
    let strict = ParseOptions {
        frame_count: FrameCountPolicy::Strict,
        ..Default::default()
    };
    assert!(parse_with(off_by_one.as_bytes(), &strict).is_err());
}

fn error_of(text: &str) -> BvhError {
    parse(text).expect_err("should fail")
}

#[test]
fn errors_name_line_column_and_joint() {
    let err = error_of(&SMALL.replace(
        "Zrotation Yrotation Xrotation",
        "Zrotation Wrotation Xrotation",
    ));
    assert_eq!(
        (err.line, err.column, err.joint.as_deref()),
        (9, 24, Some("Leg"))
    );
    assert!(matches!(err.kind, BvhErrorKind::UnknownChannel { .. }));
    assert_eq!(
        err.to_string(),
        "9:24: unknown channel \"Wrotation\" (expected Xposition … Zrotation) (in joint \"Leg\")"
    );

    let err = error_of(&SMALL.replace("1.5 -2 0", "1.5 nan 0"));
    assert_eq!((err.line, err.column), (8, 14));
    assert!(matches!(err.kind, BvhErrorKind::NonFinite { .. }));

    let err = error_of(&SMALL.replace("5 6 7 8 9\n", "5 6 7 8\n"));
    assert!(
        matches!(
            err.kind,
            BvhErrorKind::RowOverrun {
                row: 1,
                started_line: 19,
                channels: 9
            }
        ),
        "{err}"
    );
    assert_eq!(err.line, 20);

    let err = error_of(&SMALL.replace("7 8 9\n", "7 8 9 10\n"));
    assert_eq!((err.line, err.column), (19, 19));

    let err = error_of(&SMALL.replace("-8 -9.5e-3\n", "-8\n"));
    assert!(matches!(
        err.kind,
        BvhErrorKind::TruncatedRow {
            row: 2,
            values: 8,
            channels: 9
        }
    ));

    let err = error_of(&SMALL.replace("-4 -5", "-4 -5x"));
    assert!(matches!(err.kind, BvhErrorKind::InvalidNumber { .. }));
    assert_eq!((err.line, err.column), (20, 13));
}

#[test]
fn round_trips_exactly_and_at_six_decimals() {
    let bvh = parse(SMALL).unwrap();
    let exact = to_string(
        &bvh.skeleton,
        &bvh.motion,
        &WriteOptions {
            precision: Precision::Exact,
        },
    );
    assert_eq!(parse(&exact).unwrap(), bvh);

    let awkward = Motion::new(
        1.0 / 120.0,
        9,
        vec![
            1.0 / 3.0,
            -2.0 / 3.0,
            5.1072e-6,
            1e-7,
            0.0,
            -0.0,
            123456.7890125,
            9.0,
            1e-300,
        ],
    )
    .unwrap();
    let exact = to_string(
        &bvh.skeleton,
        &awkward,
        &WriteOptions {
            precision: Precision::Exact,
        },
    );
    let back = parse(&exact).unwrap();
    assert_eq!(back.motion, awkward);
    assert!(
        back.motion
            .values()
            .iter()
            .zip(awkward.values())
            .all(|(a, b)| a.to_bits() == b.to_bits())
    );

    let six = to_string(&bvh.skeleton, &awkward, &WriteOptions::default());
    let back = parse(&six).unwrap();
    assert_eq!(
        back.motion.frame_time(),
        1.0 / 120.0,
        "frame time is written in full"
    );
    for (a, b) in back.motion.values().iter().zip(awkward.values()) {
        // Half a unit in the sixth decimal, plus the rounding of the f64s themselves.
        assert!(
            (a - b).abs() <= 0.5e-6 + 4.0 * f64::EPSILON * b.abs(),
            "{a} vs {b}"
        );
    }
    assert_eq!(back.motion.values()[0], 0.333333);
    // Writing what was read back changes nothing more.
    assert_eq!(
        to_string(&back.skeleton, &back.motion, &WriteOptions::default()),
        six
    );
}
