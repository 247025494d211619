use nalgebra::{Matrix3, Vector3};

use super::*;
use crate::skeleton::kinematics::{ForwardKinematics, axis_rotation};
use crate::skeleton::{Axis, ChannelKind};

/// A root, a thigh with a rest frame (`axis 0 0 20`), a shin with none, and an arm with two
/// dofs in reverse order; CRLF, a Latin-1 comment and a comma.
const ASF: &[u8] = b"# \xfc comment\r\n:version 1.10\r\n:name test\r\n:units\r\n  mass 1.0\r\n  \
length 0.45\r\n  angle deg\r\n:documentation\r\n  :not a keyword? no: it starts a line\r\n\
:root\r\n   order TX TY TZ RX RY RZ\r\n   axis XYZ\r\n   position 0 0 0\r\n   \
orientation 0 0 0\r\n:bonedata\r\n  begin\r\n    id 1\r\n    name thigh\r\n    \
direction 0 -1 0\r\n    length 10\r\n    axis 0 0 20 XYZ\r\n    dof rx ry rz\r\n    \
limits (-160.0 20.0)\r\n           (-70.0 70.0)\r\n           (-inf inf)\r\n  end\r\n  \
begin\r\n    name shin\r\n    direction 0, -2, 0\r\n    length 8\r\n    axis 0 0 0 XYZ\r\n    \
dof rx\r\n  end\r\n  begin\r\n    name arm\r\n    direction 1 0 0\r\n    length 5\r\n    \
axis 0 0 0 XYZ\r\n    dof rz rx\r\n  end\r\n:hierarchy\r\n  begin\r\n    root thigh arm\r\n    \
thigh shin\r\n  end\r\n";

const AMC: &str = "#!OML:ASF test.asf\n:FULLY-SPECIFIED\n:DEGREES\n1\nroot 1 2 3 10 20 30\n\
thigh 30 -10 5\nSHIN 45\narm 90 10\n2\narm 0 0\nroot 0 0 0 0 0 0\nthigh 0 0 0\nshin 0\n";

const CM: f64 = 2.54 / 0.45;

#[test]
fn bones_become_joints_at_their_parents_end_with_raw_channels_where_the_frame_is_identity() {
    let (skeleton, motion) = read(ASF, AMC.as_bytes(), DEFAULT_FRAME_TIME).unwrap();
    let names: Vec<&str> = skeleton.joints().iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, ["root", "thigh", "shin", "arm"]);
    assert_eq!(motion.len(), 2);
    assert!((motion.fps() - 120.0).abs() < 1e-9);
    let joints = skeleton.joints();
    // The shin starts where the thigh ends; the direction was made a unit vector.
    assert!((joints[2].offset - Vector3::new(0.0, -10.0 * CM, 0.0)).norm() < 1e-12);
    assert!((joints[2].end_site.unwrap() - Vector3::new(0.0, -8.0 * CM, 0.0)).norm() < 1e-12);
    assert_eq!(joints[1].end_site, None);
    // Identity frames keep the AMC values, channels in reverse dof order.
    assert_eq!(
        joints[3].channels,
        [
            ChannelKind::Rotation(Axis::X),
            ChannelKind::Rotation(Axis::Z)
        ]
    );
    let arm = &motion.frame(0)[joints[3].channel_range()];
    assert_eq!(arm, [10.0, 90.0]);
    let root = &motion.frame(0)[joints[0].channel_range()];
    assert_eq!(&root[..3], [CM, 2.0 * CM, 3.0 * CM]);
    assert_eq!(&root[3..], [30.0, 20.0, 10.0]);
    // The thigh's rest frame makes its channels decomposed angles.
    assert_eq!(joints[1].channels.len(), 3);
}

#[test]
fn forward_kinematics_follows_c_m_c_inverse() {
    let (skeleton, motion) = read(ASF, AMC.as_bytes(), DEFAULT_FRAME_TIME).unwrap();
    let fk = ForwardKinematics::new(&skeleton);
    let mut pose = fk.new_pose();
    fk.solve(motion.frame(0), &mut pose);
    // By hand: rotations about fixed axes in listed order, x first.
    let r = |x: f64, y: f64, z: f64| {
        axis_rotation(Axis::Z, z) * axis_rotation(Axis::Y, y) * axis_rotation(Axis::X, x)
    };
    let root: Matrix3<f64> = r(10.0, 20.0, 30.0);
    let c = axis_rotation(Axis::Z, 20.0);
    let thigh = root * c * r(30.0, -10.0, 5.0) * c.transpose();
    let shin = thigh * axis_rotation(Axis::X, 45.0);
    let origin = Vector3::new(1.0, 2.0, 3.0) * CM;
    let knee = origin + thigh * Vector3::new(0.0, -10.0, 0.0) * CM;
    let ankle = knee + shin * Vector3::new(0.0, -8.0, 0.0) * CM;
    assert!(
        (pose.positions[2] - knee).norm() < 1e-9,
        "{} {}",
        pose.positions[2],
        knee
    );
    assert!((pose.end_sites[0] - ankle).norm() < 1e-9);
    // The arm's dofs are `rz rx`: z first, then x.
    let arm = root * axis_rotation(Axis::X, 10.0) * axis_rotation(Axis::Z, 90.0);
    let hand = origin + arm * Vector3::new(5.0, 0.0, 0.0) * CM;
    assert!((pose.end_sites[1] - hand).norm() < 1e-9);
}

#[test]
fn radians_in_the_asf_or_the_amc_are_read_as_such() {
    let asf = String::from_utf8_lossy(ASF).replace("angle deg", "angle rad");
    let amc = AMC.replace(":DEGREES\n", "").replace("SHIN 45", "SHIN 1");
    let (skeleton, motion) = read(asf.as_bytes(), amc.as_bytes(), 0.01).unwrap();
    let shin = skeleton.joints()[2].first_channel;
    assert!((motion.frame(0)[shin] - 1f64.to_degrees()).abs() < 1e-12);
    let amc = AMC
        .replace(":DEGREES", ":RADIANS")
        .replace("SHIN 45", "SHIN 1");
    let (_, motion) = read(ASF, amc.as_bytes(), 0.01).unwrap();
    assert!((motion.frame(0)[shin] - 1f64.to_degrees()).abs() < 1e-12);
}

fn amc_error(amc: &str) -> AcclaimError {
    read(ASF, amc.as_bytes(), DEFAULT_FRAME_TIME).unwrap_err()
}

#[test]
fn malformed_amc_gives_typed_errors_with_line_and_column() {
    let e = amc_error(&AMC.replace("SHIN 45", "shin 45 46"));
    assert_eq!((e.file, e.line, e.column), (AcclaimFile::Amc, 7, 1));
    assert!(matches!(
        e.kind,
        AcclaimErrorKind::ValueCount {
            expected: 1,
            found: 2,
            ..
        }
    ));
    let e = amc_error(&AMC.replace("SHIN 45", "knee 45"));
    assert!(
        matches!(e.kind, AcclaimErrorKind::UnknownBone { .. }),
        "{e}"
    );
    let e = amc_error(&AMC.replace("SHIN 45", "shin nan"));
    assert_eq!((e.line, e.column), (7, 6));
    assert!(matches!(e.kind, AcclaimErrorKind::NonFinite { .. }));
    let e = amc_error(&AMC.replace("SHIN 45", "shin 4x5"));
    assert!(matches!(e.kind, AcclaimErrorKind::InvalidNumber { .. }));
    let e = amc_error(&AMC.replace("SHIN 45\n", ""));
    assert_eq!(e.line, 4);
    assert!(
        matches!(e.kind, AcclaimErrorKind::MissingBone { frame: 1, .. }),
        "{e}"
    );
    let e = amc_error(&AMC.replace("\n2\n", "\n3\n"));
    assert!(matches!(
        e.kind,
        AcclaimErrorKind::FrameNumber {
            previous: 1,
            found: 3
        }
    ));
    let e = amc_error(&AMC.replace("arm 0 0", "arm 0 0\narm 0 0"));
    assert!(matches!(
        e.kind,
        AcclaimErrorKind::BoneTwice { frame: 2, .. }
    ));
    let e = amc_error("root 0 0 0 0 0 0\n");
    assert!(matches!(e.kind, AcclaimErrorKind::ValuesBeforeFrame));
    assert_eq!(
        e.to_string(),
        "1:1: bone values before the first frame number"
    );
    // The last frame is checked too.
    let e = amc_error(&AMC.replace("shin 0\n", ""));
    assert!(matches!(
        e.kind,
        AcclaimErrorKind::MissingBone { frame: 2, .. }
    ));
}

fn asf_error(asf: &str) -> AcclaimError {
    parse_asf(asf.as_bytes()).unwrap_err()
}

#[test]
fn malformed_asf_gives_typed_errors_with_line_and_column() {
    let text = String::from_utf8_lossy(ASF).replace('\r', "");
    let e = asf_error(&text.replace("dof rx\n", "dof rx l\n"));
    assert_eq!(e.file, AcclaimFile::Asf);
    assert!(
        matches!(e.kind, AcclaimErrorKind::UnsupportedDof { .. }),
        "{e}"
    );
    assert_eq!(e.column, 12);
    let e = asf_error(&text.replace("dof rz rx", "dof rz rz"));
    assert!(matches!(e.kind, AcclaimErrorKind::Repeated { .. }));
    let e = asf_error(&text.replace("name shin", "name THIGH"));
    assert!(matches!(e.kind, AcclaimErrorKind::DuplicateBone { .. }));
    let e = asf_error(&text.replace("    length 8\n", ""));
    assert!(
        matches!(
            e.kind,
            AcclaimErrorKind::MissingField {
                field: "length",
                ..
            }
        ),
        "{e}"
    );
    let e = asf_error(&text.replace("thigh shin", "thigh shin thigh"));
    assert!(matches!(e.kind, AcclaimErrorKind::SecondParent { .. }));
    let e = asf_error(&text.replace("thigh shin", "thigh foot"));
    assert!(matches!(e.kind, AcclaimErrorKind::UnknownBone { .. }));
    let e = asf_error(&text.replace("0 0 20 XYZ", "0 0 20 XXZ"));
    assert!(matches!(e.kind, AcclaimErrorKind::AxisOrder { .. }));
    let e = asf_error(&text.replace("angle deg", "angle grad"));
    assert!(matches!(e.kind, AcclaimErrorKind::AngleUnit { .. }));
    let e = asf_error(&text.replace("length 0.45", "length -1"));
    assert!(matches!(e.kind, AcclaimErrorKind::LengthUnit { .. }));
    let e = asf_error(&text.replace("length 10", "length inf"));
    assert!(matches!(e.kind, AcclaimErrorKind::NonFinite { .. }));
    let e = asf_error(&text.replace(":root", ":rooted"));
    assert!(matches!(
        e.kind,
        AcclaimErrorKind::MissingSection { section: ":root" }
    ));
    let e = asf_error(&text.replace(":hierarchy", ":hierarch"));
    assert!(matches!(e.kind, AcclaimErrorKind::MissingSection { .. }));
    let e = asf_error(&text[..text.find("  end").unwrap()]);
    assert!(matches!(
        e.kind,
        AcclaimErrorKind::Expected {
            expected: "end",
            ..
        }
    ));
    let e = parse_asf(&[0xff, 0xfe, b':', 0]).unwrap_err();
    assert!(matches!(e.kind, AcclaimErrorKind::Utf16));
}

#[test]
fn bones_not_attached_to_the_root_are_left_out() {
    let text = String::from_utf8_lossy(ASF).replace("root thigh arm", "root thigh");
    let asf = parse_asf(text.as_bytes()).unwrap();
    let skeleton = convert::skeleton(&asf).unwrap();
    assert_eq!(skeleton.len(), 3);
    // Its AMC lines are still read and checked.
    let amc = parse_amc(AMC.as_bytes(), &asf).unwrap();
    let (skeleton, motion) = convert::to_motion(&asf, &amc, 0.01).unwrap();
    assert_eq!(motion.channels(), skeleton.channel_count());
}

#[test]
fn a_bad_frame_time_is_an_error_not_a_panic() {
    let e = read(ASF, AMC.as_bytes(), 0.0).unwrap_err();
    assert!(matches!(e.kind, AcclaimErrorKind::Invalid { .. }));
}

#[test]
fn a_second_hierarchy_section_cannot_close_a_loop() {
    // Found by fuzzing: the second section used to forget the first's parents, so `shin thigh`
    // made thigh → shin → thigh and the reader looped.
    let text = String::from_utf8_lossy(ASF).into_owned() + ":hierarchy\nbegin\nshin thigh\nend\n";
    let e = parse_asf(text.as_bytes()).unwrap_err();
    assert!(
        matches!(e.kind, AcclaimErrorKind::SecondParent { .. }),
        "{e}"
    );
}
