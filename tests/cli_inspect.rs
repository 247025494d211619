//! `motif inspect`, run as the real binary: on shipped clips, on a plain and a gzipped file of
//! each skeleton in `../shared/data`, with a user label file, and on bad input (exit 2 with
//! `file:line:col: message`).

mod common;

use std::path::Path;
use std::process::{Command, Output};

use serde_json::Value;

fn motif(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_motif"))
        .args(args)
        .current_dir(common::repo())
        .output()
        .expect("the motif binary runs")
}

fn inspect_json(file: &Path) -> Value {
    let out = motif(&["inspect", "--json", file.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON object")
}

#[test]
fn shipped_clips_report_counts_rate_duration_and_label() {
    let repo = common::repo();
    let walk = inspect_json(&repo.join("replay/bandai/dataset-2_walk_masculine_002.bvh.gz"));
    for key in [
        "joints",
        "channels",
        "frames",
        "frame_time",
        "fps",
        "duration_s",
        "label",
    ] {
        assert!(walk.get(key).is_some(), "missing key {key}");
    }
    assert_eq!(
        (walk["joints"].as_u64(), walk["channels"].as_u64()),
        (Some(22), Some(132))
    );
    assert_eq!(walk["fps"].as_f64(), Some(30.0));
    assert_eq!(walk["label"]["action"], "walk");
    assert_eq!(walk["label"]["style"], "masculine");
    assert_eq!(walk["label"]["take"], "002");
    let frames = walk["frames"].as_f64().unwrap();
    assert!((walk["duration_s"].as_f64().unwrap() - frames * 0.0333333).abs() < 1e-9);

    // Plain text; its forward motion is in joint_Root, which the root path must include.
    let dash = inspect_json(&repo.join("replay/bandai/dataset-1_dash_normal_001.bvh"));
    assert_eq!(dash["label"]["style"], "neutral");
    assert_eq!(dash["root_joint"], "Hips");
    assert!(dash["root_path_length"].as_f64().unwrap() > 100.0, "{dash}");

    let cmu = inspect_json(&repo.join("replay/cmu/007_01.bvh.gz"));
    assert_eq!(
        (cmu["joints"].as_u64(), cmu["fps"].as_f64()),
        (Some(101), Some(60.0))
    );
    assert_eq!(cmu["skeleton"], "character-creator");
    assert_eq!(cmu["label"]["action"], "walk");
    assert_eq!(cmu["label"]["style"], Value::Null);

    // A file no scheme matches has a null label; the text form says so.
    let orders = inspect_json(&repo.join("tests/data/fk/rotation_orders.bvh"));
    assert_eq!(orders["label"], Value::Null);
    let text = motif(&["inspect", "--joints", "tests/data/fk/rotation_orders.bvh"]);
    let text = String::from_utf8(text.stdout).unwrap();
    assert!(text.contains("label:       none"), "{text}");
    assert!(
        text.contains("OrderZYX  [Xposition Yposition Zposition Zrotation Yrotation Xrotation]")
    );
}

#[test]
fn plain_and_gzipped_files_of_each_skeleton_give_the_same_report() {
    let Some(data) = common::shared_data() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    for (file, joints, fps) in [
        (
            "bandai-namco-research-motiondataset/dataset/Bandai-Namco-Research-Motiondataset-1/data/dataset-1_run_old_001.bvh.gz",
            22,
            30.0,
        ),
        (
            "xia2015-style-cmu-skeleton/data/xia_test/strutting_01_000.bvh.gz",
            31,
            120.0,
        ),
        (
            "cmu-mocap-iclone-cc-skeleton/All_BVH/subjects/006/006_01.bvh.gz",
            100,
            60.0,
        ),
    ] {
        let gz = data.join(file);
        let plain = dir.path().join(gz.file_stem().unwrap());
        let bytes = motif::clip::read_maybe_gzipped(&gz).unwrap();
        std::fs::write(&plain, bytes).unwrap();
        let a = inspect_json(&gz);
        let b = inspect_json(&plain);
        assert_eq!(
            (a["joints"].as_u64(), a["fps"].as_f64()),
            (Some(joints), Some(fps)),
            "{file}"
        );
        for key in [
            "joints",
            "channels",
            "frames",
            "frame_time",
            "duration_s",
            "root_path_length",
        ] {
            assert_eq!(a[key], b[key], "{file}: {key}");
        }
        // The label comes from the name, with or without .gz (CMU's needs its CSV index, which
        // the temporary copy has no folder above it to find).
        assert_eq!(a["label"]["take"], b["label"]["take"], "{file}");
    }
}

#[test]
fn a_user_label_file_adds_a_scheme_and_overrides_the_style_map() {
    let dir = tempfile::tempdir().unwrap();
    let labels = dir.path().join("labels.toml");
    std::fs::write(
        &labels,
        "[styles]\nfeminine = \"graceful\"\n[[scheme]]\nname = \"orders\"\n\
         pattern = '^rotation_(?P<action>[a-z]+)\\.bvh$'\n",
    )
    .unwrap();
    let out = motif(&[
        "inspect",
        "--json",
        "--labels",
        labels.to_str().unwrap(),
        "tests/data/fk/rotation_orders.bvh",
    ]);
    let report: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["label"]["action"], "orders");
    assert_eq!(report["label"]["scheme"], "orders");
    let out = motif(&[
        "inspect",
        "--json",
        "--labels",
        labels.to_str().unwrap(),
        "replay/bandai/dataset-2_run_feminine_002.bvh.gz",
    ]);
    let report: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["label"]["style"], "graceful");

    std::fs::write(&labels, "[[scheme]]\nname = \"x\"\npattern = '('\n").unwrap();
    let out = motif(&[
        "inspect",
        "--labels",
        labels.to_str().unwrap(),
        "tests/data/fk/rotation_orders.bvh",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("pattern does not compile"));
}

#[test]
fn bad_input_prints_file_line_col_and_exits_2() {
    let out = motif(&["inspect", "tests/data/bad/nan_value.bvh"]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert_eq!(
        stderr.trim_end(),
        "tests/data/bad/nan_value.bvh:19:20: \"NaN\" is not a finite number"
    );

    // Good files are still reported when another file in the same call is bad.
    let out = motif(&[
        "inspect",
        "--json",
        "tests/data/bad/empty.bvh",
        "replay/bandai/dataset-1_dash_normal_001.bvh",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(String::from_utf8(out.stdout).unwrap().lines().count(), 1);

    let out = motif(&["inspect", "no/such/file.bvh"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).starts_with("no/such/file.bvh: "));
}

/// A reader that stops early (`motif features FILE | head`) ends the command as it ends `cat`:
/// no panic on the closed pipe. The 108 KB of feature rows are more than a pipe holds, so the
/// command is still writing when the pipe closes.
#[test]
fn a_closed_pipe_ends_an_offline_command_quietly() {
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_motif"))
        .args([
            "features",
            "replay/bandai/dataset-2_walk_masculine_002.bvh.gz",
        ])
        .current_dir(common::repo())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = [0u8; 16];
    let mut stdout = child.stdout.take().unwrap();
    std::io::Read::read_exact(&mut stdout, &mut first).unwrap();
    drop(stdout);
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    let by_signal = std::os::unix::process::ExitStatusExt::signal(&out.status);
    assert_eq!(by_signal, Some(libc::SIGPIPE), "{:?}: {stderr}", out.status);
}
