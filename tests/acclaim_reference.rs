//! ASF/AMC forward kinematics against an independent implementation
//! (`tests/reference/acclaim_fk.py`: a reader written from the format's documentation, SciPy
//! rotations, numpy), on the hand-written exotic skeleton (radians, interleaved root order,
//! every axis and dof order), the shipped HDM05 excerpt, and one clip of each HDM05 motion
//! class for each of the three actors in `../shared/data`. Every frame, every bone: its global
//! rotation and the position of its end. Tolerance: |a − b| ≤ 1e-6 · max(|b|, 1).

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use motif::clip::Clip;
use motif::skeleton::kinematics::ForwardKinematics;

const TOLERANCE: f64 = 1e-6;

#[derive(serde::Deserialize)]
struct Shape {
    frames: usize,
    bones: Vec<String>,
}

fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1.0)
}

/// The worst relative error of motif's reading of `amc` (with `asf`) against the reference
/// values for it.
fn compare(asf: &Path, amc: &Path, shape: &Shape, reference: &[f64]) -> f64 {
    let clip = Clip::read_acclaim(amc, asf, 1.0 / 120.0).unwrap();
    let skeleton = &clip.skeleton;
    assert_eq!(clip.motion.len(), shape.frames, "{}", amc.display());
    let (f, b) = (shape.frames, shape.bones.len());
    assert_eq!(reference.len(), f * b * 12 + f * 3, "{}", amc.display());
    let fk = ForwardKinematics::new(skeleton);
    let site_of = |joint: usize| fk.end_site_joints().iter().position(|&j| j == joint);
    let joints: Vec<usize> = shape
        .bones
        .iter()
        .map(|name| {
            skeleton
                .find(name)
                .unwrap_or_else(|| panic!("no joint {name}"))
        })
        .collect();
    let mut pose = fk.new_pose();
    let mut worst: f64 = 0.0;
    for (frame_index, frame) in clip.motion.frames().enumerate() {
        fk.solve(frame, &mut pose);
        for (bone, &joint) in joints.iter().enumerate() {
            let at = (frame_index * b + bone) * 12;
            let expected = &reference[at..at + 12];
            for row in 0..3 {
                for col in 0..3 {
                    let e = expected[row * 3 + col];
                    worst = worst.max(relative(pose.rotations[joint][(row, col)], e));
                }
            }
            // A bone ends at its end site, or where its children start.
            let end = match site_of(joint) {
                Some(site) => pose.end_sites[site],
                None => {
                    let child = skeleton
                        .children(joint)
                        .next()
                        .expect("a joint with no end site has children");
                    pose.positions[child]
                }
            };
            for axis in 0..3 {
                worst = worst.max(relative(end[axis], expected[9 + axis]));
            }
        }
        let root = &reference[f * b * 12 + frame_index * 3..][..3];
        for (axis, &expected) in root.iter().enumerate() {
            worst = worst.max(relative(pose.positions[0][axis], expected));
        }
    }
    worst
}

fn check(pairs: &[(PathBuf, PathBuf)]) -> f64 {
    let python = common::reference_python().expect("checked by the caller");
    let out = tempfile::tempdir().unwrap();
    let script = common::repo().join("tests/reference/acclaim_fk.py");
    let mut command = Command::new(python);
    command.arg(&script).arg(out.path());
    for (asf, amc) in pairs {
        command.arg(asf).arg(amc);
    }
    let output = command.output().unwrap();
    assert!(
        output.status.success(),
        "reference failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let shapes: Vec<Shape> = String::from_utf8(output.stdout)
        .unwrap()
        .lines()
        .map(|line| serde_json::from_str(line).unwrap())
        .collect();
    assert_eq!(shapes.len(), pairs.len());
    let mut worst: f64 = 0.0;
    for (i, ((asf, amc), shape)) in pairs.iter().zip(&shapes).enumerate() {
        let bytes = std::fs::read(out.path().join(format!("{i}.f64"))).unwrap();
        let reference: Vec<f64> = bytes
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        let error = compare(asf, amc, shape, &reference);
        println!("{}: worst relative error {error:e}", amc.display());
        worst = worst.max(error);
    }
    worst
}

#[test]
fn the_fixtures_agree_with_the_reference() {
    if common::reference_python().is_none() {
        return;
    }
    let data = common::repo().join("tests/data");
    let pairs = [
        (
            data.join("acclaim/exotic.asf"),
            data.join("acclaim/exotic.amc"),
        ),
        (
            data.join("hdm05/HDM_dg.asf"),
            data.join("hdm05/HDM_dg_hop_excerpt_120.amc.gz"),
        ),
    ];
    let worst = check(&pairs);
    assert!(worst <= TOLERANCE, "worst relative error {worst}");
}

#[test]
fn a_clip_of_every_hdm05_class_and_actor_agrees_with_the_reference() {
    let Some(data) = common::shared_data() else {
        return;
    };
    if common::reference_python().is_none() {
        return;
    }
    let root = data.join("hdm05-cut-clips");
    let index = std::fs::read_to_string(root.join("clips.csv")).unwrap();
    let mut seen = std::collections::BTreeSet::new();
    let mut pairs = Vec::new();
    for line in index.lines().skip(1) {
        let fields: Vec<&str> = line.split(',').collect();
        let (file, asf, actor, class) = (fields[0], fields[1], fields[2], fields[3]);
        if seen.insert((actor.to_string(), class.to_string())) {
            pairs.push((root.join(asf), root.join(file)));
        }
    }
    assert_eq!(pairs.len(), 33, "11 classes × 3 actors");
    let worst = check(&pairs);
    assert!(worst <= TOLERANCE, "worst relative error {worst}");
}
