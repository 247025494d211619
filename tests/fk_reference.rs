//! Forward kinematics against an independent implementation (`tests/reference/fk_reference.py`:
//! the PyPI `bvh` reader + SciPy rotations + numpy), on 10 files of each skeleton in
//! `../shared/data` and on a hand-built file with every rotation order, every frame, every
//! joint position, joint rotation and end site. Tolerance: |a − b| ≤ 1e-6 · max(|b|, 1).

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use motif::clip::Clip;
use motif::skeleton::kinematics::ForwardKinematics;

const TOLERANCE: f64 = 1e-6;

/// `n` files spread evenly over `files` (sorted), always including `must`.
fn spread(files: &[PathBuf], n: usize, must: &[&str]) -> Vec<PathBuf> {
    let mut chosen: Vec<PathBuf> = files
        .iter()
        .filter(|p| must.iter().any(|m| p.to_string_lossy().contains(m)))
        .cloned()
        .collect();
    let step = files.len() as f64 / (n - chosen.len()) as f64;
    let mut i = 0.0;
    while chosen.len() < n && (i as usize) < files.len() {
        let candidate = &files[i as usize];
        if !chosen.contains(candidate) {
            chosen.push(candidate.clone());
        }
        i += step;
    }
    chosen
}

#[derive(serde::Deserialize)]
struct Shape {
    file: String,
    frames: usize,
    joints: usize,
    end_sites: usize,
    names: Vec<String>,
}

/// Largest relative error seen, per quantity.
#[derive(Default, Debug)]
struct Worst {
    position: f64,
    rotation: f64,
    end_site: f64,
}

fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1.0)
}

fn compare(path: &Path, shape: &Shape, reference: &[f64], worst: &mut Worst) {
    let clip = Clip::read(path).unwrap();
    let names: Vec<&str> = clip
        .skeleton
        .joints()
        .iter()
        .map(|j| j.name.as_str())
        .collect();
    assert_eq!(names, shape.names, "{}", shape.file);
    assert_eq!(
        (clip.motion.len(), clip.skeleton.end_site_count()),
        (shape.frames, shape.end_sites)
    );
    let (f, j, e) = (shape.frames, shape.joints, shape.end_sites);
    assert_eq!(
        reference.len(),
        f * j * 3 + f * j * 9 + f * e * 3,
        "{}",
        shape.file
    );
    let (positions, rest) = reference.split_at(f * j * 3);
    let (rotations, ends) = rest.split_at(f * j * 9);
    let fk = ForwardKinematics::new(&clip.skeleton);
    let mut pose = fk.new_pose();
    for (frame_index, frame) in clip.motion.frames().enumerate() {
        fk.solve(frame, &mut pose);
        for joint in 0..j {
            for axis in 0..3 {
                let b = positions[(frame_index * j + joint) * 3 + axis];
                worst.position = worst.position.max(relative(pose.positions[joint][axis], b));
            }
            for row in 0..3 {
                for col in 0..3 {
                    let b = rotations[((frame_index * j + joint) * 3 + row) * 3 + col];
                    worst.rotation = worst
                        .rotation
                        .max(relative(pose.rotations[joint][(row, col)], b));
                }
            }
        }
        for site in 0..e {
            for axis in 0..3 {
                let b = ends[(frame_index * e + site) * 3 + axis];
                worst.end_site = worst.end_site.max(relative(pose.end_sites[site][axis], b));
            }
        }
    }
}

fn run_reference(python: &Path, files: &[PathBuf]) -> (tempfile::TempDir, Vec<Shape>) {
    let out = tempfile::tempdir().unwrap();
    let script = common::repo().join("tests/reference/fk_reference.py");
    let output = Command::new(python)
        .arg(&script)
        .arg(out.path())
        .args(files)
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "reference failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let shapes = String::from_utf8(output.stdout)
        .unwrap()
        .lines()
        .map(|line| serde_json::from_str(line).unwrap())
        .collect();
    (out, shapes)
}

fn check_against_reference(files: &[PathBuf]) -> Worst {
    let python = common::reference_python().expect("checked by the caller");
    let (out, shapes) = run_reference(&python, files);
    assert_eq!(shapes.len(), files.len());
    let mut worst = Worst::default();
    for (i, (path, shape)) in files.iter().zip(&shapes).enumerate() {
        let bytes = std::fs::read(out.path().join(format!("{i}.f64"))).unwrap();
        let reference: Vec<f64> = bytes
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        compare(path, shape, &reference, &mut worst);
    }
    worst
}

fn assert_within(worst: &Worst, what: &str) {
    println!("{what}: worst relative error {worst:?}");
    for value in [worst.position, worst.rotation, worst.end_site] {
        assert!(value <= TOLERANCE, "{what}: {worst:?} exceeds {TOLERANCE}");
    }
}

#[test]
fn hand_built_rotation_orders_agree_with_the_reference() {
    if common::reference_python().is_none() {
        return;
    }
    let file = common::repo().join("tests/data/fk/rotation_orders.bvh");
    let worst = check_against_reference(&[file]);
    assert_within(&worst, "rotation_orders.bvh");
}

#[test]
fn ten_files_of_each_skeleton_agree_with_the_reference() {
    let Some(data) = common::shared_data() else {
        return;
    };
    if common::reference_python().is_none() {
        return;
    }
    let bandai = common::bvh_files(&data.join("bandai-namco-research-motiondataset"));
    let xia = common::bvh_files(&data.join("xia2015-style-cmu-skeleton"));
    let cc = common::bvh_files(&data.join("cmu-mocap-iclone-cc-skeleton"));
    // The three Bandai clips whose motion is in joint_Root, and the CC clip under RL_BoneRoot.
    let root_moves = [
        "dataset-1_dash_normal_001",
        "dataset-1_run_normal_001",
        "dataset-1_walk-back_normal_001",
    ];
    for (name, files, must) in [
        ("bandai", spread(&bandai, 10, &root_moves), &root_moves[..]),
        ("xia / cmu-31", spread(&xia, 10, &[]), &[][..]),
        (
            "character-creator",
            spread(&cc, 10, &["007_01"]),
            &["007_01"][..],
        ),
    ] {
        assert_eq!(files.len(), 10, "{name}");
        assert!(
            must.iter()
                .all(|m| files.iter().any(|f| f.to_string_lossy().contains(m)))
        );
        let worst = check_against_reference(&files);
        assert_within(&worst, name);
    }
}
