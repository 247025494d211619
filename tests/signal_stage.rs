//! The signal stage on real clips: resampling, Euler velocities across ±180°, position
//! features that do not depend on the skeleton, and `motif features` on every skeleton.

mod common;

use std::path::Path;
use std::process::Command;

use motif::clip::Clip;
use motif::codec::bvh::{self, Precision, WriteOptions};
use motif::frame::Motion;
use motif::skeleton::canonical::{CanonicalMaps, CanonicalMapsConfig};
use motif::skeleton::euler::{from_matrix, to_matrix};
use motif::skeleton::kinematics::ForwardKinematics;
use motif::skeleton::{Axis, ChannelKind, Joint, Skeleton};
use motif::transforms::features::{FeatureConfig, FeatureExtractor, FeatureKind, JointSelection};
use motif::transforms::resample::resample;
use nalgebra::Vector3;

use common::features::{feature_rows, replay};

#[test]
fn bandai_30_to_120_fps_keeps_every_4th_frame_exactly() {
    for name in [
        "bandai/dataset-2_walk_masculine_002.bvh.gz",
        "bandai/dataset-1_dash_normal_001.bvh",
    ] {
        let clip = replay(name);
        let up = resample(&clip.skeleton, &clip.motion, 120.0).unwrap();
        assert_eq!(up.len(), (clip.motion.len() - 1) * 4 + 1, "{name}");
        assert_eq!(up.frame_time(), 1.0 / 120.0);
        for (i, original) in clip.motion.frames().enumerate() {
            assert_eq!(up.frame(4 * i), original, "{name}: frame {i}");
        }
        // In between, the joints move smoothly: no interpolated frame leaves its neighbours' range
        // by more than a few centimetres.
        let fk = ForwardKinematics::new(&clip.skeleton);
        let (mut a, mut b, mut m) = (fk.new_pose(), fk.new_pose(), fk.new_pose());
        for i in 0..clip.motion.len() - 1 {
            fk.solve(up.frame(4 * i), &mut a);
            fk.solve(up.frame(4 * i + 4), &mut b);
            fk.solve(up.frame(4 * i + 2), &mut m);
            for j in 0..clip.skeleton.len() {
                let mid = (a.positions[j] + b.positions[j]) / 2.0;
                assert!(
                    (m.positions[j] - mid).norm() < 3.0,
                    "{name}: frame {i} joint {j}"
                );
            }
        }
    }
}

/// Root-mean-square distance (cm) between the joints of two motions, over their common frames.
fn rms_cm(skeleton: &Skeleton, a: &Motion, b: &Motion, unit_cm: f64) -> f64 {
    let fk = ForwardKinematics::new(skeleton);
    let (mut pa, mut pb) = (fk.new_pose(), fk.new_pose());
    let (mut sum, mut n) = (0.0, 0usize);
    for (fa, fb) in a.frames().zip(b.frames()) {
        fk.solve(fa, &mut pa);
        fk.solve(fb, &mut pb);
        for (x, y) in pa.positions.iter().zip(&pb.positions) {
            sum += (x - y).norm_squared();
            n += 1;
        }
    }
    (sum / n as f64).sqrt() * unit_cm
}

#[test]
fn xia_120_to_30_and_back_stays_within_1_cm_rms() {
    let Some(data) = common::shared_data() else {
        return;
    };
    let files = common::bvh_files(&data.join("xia2015-style-cmu-skeleton"));
    let mut worst: f64 = 0.0;
    for file in &files {
        let clip = Clip::read(file).unwrap();
        let down = resample(&clip.skeleton, &clip.motion, 30.0).unwrap();
        let back = resample(&clip.skeleton, &down, 120.0).unwrap();
        assert!(back.len() + 3 >= clip.motion.len());
        // CMU units are inch / 0.45 = 5.644 cm.
        let rms = rms_cm(&clip.skeleton, &clip.motion, &back, 5.644);
        worst = worst.max(rms);
        assert!(rms < 1.0, "{}: {rms:.3} cm RMS", file.display());
    }
    println!(
        "Xia 120→30→120 fps over {} clips: worst joint-position RMS {worst:.3} cm",
        files.len()
    );
    // docs/RESULTS.md, "Signal stage": 0.42 cm over all 20 shared Xia clips.
    assert_eq!(files.len(), 20);
    common::figures::value(
        "Xia 120 → 30 → 120 fps, worst RMS (cm)",
        worst,
        "0.42",
        0.005,
    );
}

#[test]
fn euler_velocity_has_no_spike_where_an_angle_crosses_180() {
    // Constructed: one joint turning steadily by 5° a frame through ±180°.
    let mut text = String::from(
        "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n",
    );
    let names = [
        "UpperLeg_L",
        "LowerLeg_L",
        "Foot_L",
        "UpperLeg_R",
        "LowerLeg_R",
        "Foot_R",
    ];
    for name in names {
        text += &format!(
            "JOINT {name}\n{{\nOFFSET 0 -10 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n}}\n"
        );
    }
    text += "}\nMOTION\nFrames: 9\nFrame Time: 0.0333333\n";
    for i in 0..9 {
        let yaw = nalgebra::wrap(160.0 + 5.0 * i as f64, -180.0, 180.0);
        text += &format!("0 90 0 0 0 {yaw}{}\n", " 0 0 0".repeat(6));
    }
    let clip = Clip::from_bvh(bvh::parse(&text).unwrap(), None);
    let mut config = FeatureConfig {
        joints: JointSelection::List(vec![motif::skeleton::canonical::CanonicalJoint::Hips]),
        ..Default::default()
    };
    config.root = false;
    config.body = false;
    let maps = CanonicalMapsConfig {
        maps: vec![motif::skeleton::canonical::CanonicalMapConfig {
            name: "t".into(),
            description: String::new(),
            length_unit_cm: 1.0,
            up: Default::default(),
            joints: [("hips", "Hips")]
                .into_iter()
                .map(|(c, n)| {
                    (
                        motif::skeleton::canonical::CanonicalJoint::from_name(c).unwrap(),
                        n.to_string(),
                    )
                })
                .collect(),
        }],
    }
    .build("t")
    .unwrap();
    let map = maps.resolve(&clip.skeleton).unwrap();
    let mut extractor = FeatureExtractor::new(&config, &clip.skeleton, &map, 30.0).unwrap();
    let mut row = vec![0.0; extractor.columns().len()];
    let yaw = extractor
        .columns()
        .iter()
        .position(|c| c.name == "hips.vel_yrot")
        .unwrap();
    let mut seen = 0;
    for frame in clip.motion.frames() {
        if extractor.process(frame, &mut row) {
            assert!((row[yaw] - 150.0).abs() < 1e-9, "{}", row[yaw]);
            seen += 1;
        }
    }
    assert_eq!(seen, 8);

    // Real: the first shared Bandai clip in which a lower-body Euler channel jumps by more than
    // 300° between frames; the velocity there must look like its neighbours, not like 300°·30.
    let Some(data) = common::shared_data() else {
        return;
    };
    let files = common::bvh_files(&data.join("bandai-namco-research-motiondataset"));
    let lower: Vec<&str> = vec![
        "Hips",
        "UpperLeg_L",
        "LowerLeg_L",
        "Foot_L",
        "UpperLeg_R",
        "LowerLeg_R",
        "Foot_R",
    ];
    let crossing = |clip: &Clip| {
        for joint in clip
            .skeleton
            .joints()
            .iter()
            .filter(|j| lower.contains(&j.name.as_str()))
        {
            for (axis, c) in joint.rotation_channels() {
                for t in 1..clip.motion.len() {
                    if (clip.motion.frame(t)[c] - clip.motion.frame(t - 1)[c]).abs() > 300.0 {
                        return Some((joint.name.clone(), axis, t));
                    }
                }
            }
        }
        None
    };
    let found = files.iter().find_map(|file| {
        let clip = Clip::read(file).ok()?;
        crossing(&clip).map(|(joint, axis, t)| (clip, joint, axis, t))
    });
    let Some((clip, joint, axis, t)) = found else {
        panic!("no ±180° crossing in the Bandai data")
    };
    let (names, rows) = feature_rows(&clip, &FeatureConfig::default());
    let canonical = CanonicalMaps::builtin().resolve(&clip.skeleton).unwrap();
    let index = clip.skeleton.find(&joint).unwrap();
    let cname = motif::skeleton::canonical::CanonicalJoint::ALL
        .into_iter()
        .find(|c| canonical.get(*c) == Some(index))
        .unwrap();
    let column = names
        .iter()
        .position(|n| *n == format!("{}.vel_{}rot", cname.name(), axis.letter()))
        .unwrap();
    let at = rows[t - 1][column].abs();
    let typical = rows.iter().map(|r| r[column].abs()).fold(0.0, f64::max);
    println!(
        "{}: {joint} {axis:?} crosses ±180° at frame {t}; velocity there {at:.1} deg/s, max in clip {typical:.1}",
        clip.file_name()
    );
    assert!(at < 1000.0, "spike of {at} deg/s at the crossing");
    // No spike: the velocity there is an ordinary one of the clip's, below its largest.
    assert!(
        at < typical,
        "{at} deg/s at the crossing, the clip's largest {typical}"
    );
    // docs/RESULTS.md, "Signal stage": 39.8 deg/s there, clip maximum 89.1.
    assert_eq!(clip.file_name(), "dataset-1_bow_active_001.bvh.gz");
    assert_eq!((joint.as_str(), t), ("UpperLeg_R", 27));
    common::figures::value("velocity at the ±180° crossing", at, "39.8", 0.05);
    common::figures::value("largest velocity of that column", typical, "89.1", 0.05);
}

/// A clip rebuilt on another skeleton: joints renamed to the CMU names, every length × 1.37, every
/// joint's rotation order changed from ZXY to XZY, and the whole scene turned 73° about the
/// vertical and moved (100, 0, −50) through the dummy root. Position features must not change.
fn constructed_twin(clip: &Clip) -> Clip {
    let builtin = CanonicalMapsConfig::builtin();
    let bandai = builtin.maps.iter().find(|m| m.name == "bandai").unwrap();
    let cmu = builtin.maps.iter().find(|m| m.name == "cmu").unwrap();
    let rename = |name: &str| {
        bandai
            .joints
            .iter()
            .find(|(_, n)| n.as_str() == name)
            .map(|(c, _)| cmu.joints[c].clone())
            .unwrap_or_else(|| format!("Extra_{name}"))
    };
    let scale = 1.37;
    let old_axes = [Axis::Z, Axis::X, Axis::Y];
    let new_axes = [Axis::X, Axis::Z, Axis::Y];
    let heading = to_matrix(&[Axis::Y], &[73.0]);
    let shift = Vector3::new(100.0, 0.0, -50.0);
    let mut joints = Vec::new();
    for joint in clip.skeleton.joints() {
        assert_eq!(joint.rotation_order(), old_axes);
        let mut channels: Vec<ChannelKind> = joint
            .channels
            .iter()
            .copied()
            .filter(|c| matches!(c, ChannelKind::Position(_)))
            .collect();
        channels.extend(new_axes.map(ChannelKind::Rotation));
        joints.push(Joint {
            name: rename(&joint.name),
            parent: joint.parent,
            offset: joint.offset * scale,
            channels,
            first_channel: joint.first_channel,
            end_site: joint.end_site.map(|e| e * scale),
        });
    }
    let skeleton = Skeleton::new(joints).unwrap();
    let mut values = Vec::with_capacity(clip.motion.values().len());
    for frame in clip.motion.frames() {
        for (j, joint) in clip.skeleton.joints().iter().enumerate() {
            let range = joint.channel_range();
            let f = &frame[range];
            // Bandai: 6 channels, positions first (x, y, z), then Z X Y rotations.
            let mut position = Vector3::new(f[0], f[1], f[2]) * scale;
            let mut rotation = to_matrix(&old_axes, &f[3..6]);
            if j == 0 {
                position = heading * position + shift;
                rotation = heading * rotation;
            }
            values.extend(position.iter());
            values.extend(from_matrix(&new_axes, &rotation));
        }
    }
    let motion = Motion::new(clip.motion.frame_time(), skeleton.channel_count(), values).unwrap();
    // Through the BVH text and back, so the twin is a real file's worth of data.
    let text = bvh::to_string(
        &skeleton,
        &motion,
        &WriteOptions {
            precision: Precision::Exact,
        },
    );
    Clip::from_bvh(bvh::parse(&text).unwrap(), None)
}

#[test]
fn position_features_are_the_same_on_a_constructed_twin_skeleton() {
    let clip = replay("bandai/dataset-2_walk_masculine_002.bvh.gz");
    let twin = constructed_twin(&clip);
    let maps = CanonicalMaps::builtin();
    assert_eq!(maps.resolve(&clip.skeleton).unwrap().name, "bandai");
    assert_eq!(maps.resolve(&twin.skeleton).unwrap().name, "cmu");
    for kind in [FeatureKind::Position, FeatureKind::Velocity] {
        let config = FeatureConfig {
            kind,
            joints: JointSelection::All,
            root: true,
            body: true,
            heading: Default::default(),
        };
        let (names_a, rows_a) = feature_rows(&clip, &config);
        let (names_b, rows_b) = feature_rows(&twin, &config);
        assert_eq!(names_a, names_b);
        assert_eq!(rows_a.len(), rows_b.len());
        let mut worst: f64 = 0.0;
        for (a, b) in rows_a.iter().zip(&rows_b) {
            for (x, y) in a.iter().zip(b) {
                worst = worst.max((x - y).abs() / y.abs().max(1.0));
            }
        }
        println!(
            "{kind:?} features, Bandai clip vs its constructed twin: worst relative difference {worst:.1e}"
        );
        assert!(worst < 1e-6, "{kind:?}: {worst}");
    }
    // The thesis features do see the change of rotation order: the invariance is not vacuous.
    let (_, thesis_a) = feature_rows(&clip, &FeatureConfig::default());
    let (_, thesis_b) = feature_rows(&twin, &FeatureConfig::default());
    let differs = thesis_a
        .iter()
        .zip(&thesis_b)
        .any(|(a, b)| a.iter().zip(b).any(|(x, y)| (x - y).abs() > 1e-3));
    assert!(differs);
}

fn motif(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_motif"))
        .args(args)
        .current_dir(common::repo())
        .output()
        .unwrap()
}

/// Runs `motif features` and returns its CSV rows (header included).
fn features_csv(file: &Path, extra: &[&str]) -> Vec<String> {
    let mut args = vec!["features", file.to_str().unwrap()];
    args.extend_from_slice(extra);
    let out = motif(&args);
    assert!(
        out.status.success(),
        "{}: {}",
        file.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(String::from)
        .collect()
}

#[test]
fn features_cli_runs_on_every_skeleton_plain_and_gzipped() {
    let mut files = vec![
        common::repo().join("replay/bandai/dataset-2_walk_masculine_002.bvh.gz"),
        common::repo().join("replay/bandai/dataset-1_dash_normal_001.bvh"),
        common::repo().join("replay/cmu/007_01.bvh.gz"),
    ];
    let dir = tempfile::tempdir().unwrap();
    if let Some(data) = common::shared_data() {
        for file in [
            "xia2015-style-cmu-skeleton/data/xia_test/angry_16_000.bvh.gz",
            "cmu-mocap-iclone-cc-skeleton/All_BVH/subjects/005/005_01.bvh.gz",
            "bandai-namco-research-motiondataset/dataset/Bandai-Namco-Research-Motiondataset-2/data/dataset-2_run_elderly_002.bvh.gz",
        ] {
            let gz = data.join(file);
            let plain = dir.path().join(gz.file_stem().unwrap());
            std::fs::write(&plain, motif::clip::read_maybe_gzipped(&gz).unwrap()).unwrap();
            files.push(gz);
            files.push(plain);
        }
    }
    for file in &files {
        let clip = Clip::read(file).unwrap();
        for (kind, filter) in [
            ("thesis", "butter4:6"),
            ("rotvec", "oneeuro:1,0.007"),
            ("position", "none"),
            ("velocity", "none"),
        ] {
            let rows = features_csv(
                file,
                &["--features", kind, "--filter", filter, "--joints", "all"],
            );
            assert!(rows[0].starts_with("frame,time,"), "{}", rows[0]);
            assert_eq!(
                rows.len(),
                clip.motion.len(),
                "{}: header + one row per frame but the first",
                file.display()
            );
            let width = rows[0].split(',').count();
            assert!(rows[1..].iter().all(|r| r.split(',').count() == width));
            assert!(rows[1..].iter().all(|r| {
                r.split(',')
                    .skip(2)
                    .all(|v| v.parse::<f64>().is_ok_and(f64::is_finite))
            }));
        }
        let json = motif(&[
            "features",
            file.to_str().unwrap(),
            "--format",
            "json",
            "--zero-phase",
            "--filter",
            "butter2:5",
            "--quantize",
            "3",
        ]);
        assert!(json.status.success());
        let first: serde_json::Value = serde_json::from_str(
            String::from_utf8(json.stdout)
                .unwrap()
                .lines()
                .next()
                .unwrap(),
        )
        .unwrap();
        assert_eq!(first["frame"], 1);
        assert!(first["hips.vel_xpos"].is_i64(), "{first}");
    }
    // Plain and gzipped copies give the same rows.
    if files.len() > 3 {
        assert_eq!(features_csv(&files[3], &[]), features_csv(&files[4], &[]));
    }
}

#[test]
fn features_cli_reports_bad_input_and_exits_2() {
    for (args, needle) in [
        (
            vec!["features", "tests/data/bad/truncated_row.bvh"],
            "truncated_row.bvh:20:1: the last row",
        ),
        (
            vec!["features", "tests/data/fk/rotation_orders.bvh"],
            "no canonical joint map fits",
        ),
        (
            vec![
                "features",
                "replay/cmu/007_01.bvh.gz",
                "--filter",
                "butter4:31",
            ],
            "below the Nyquist frequency 30 Hz",
        ),
        (
            vec!["features", "replay/cmu/007_01.bvh.gz", "--fps", "0"],
            "positive",
        ),
        (
            vec!["features", "replay/cmu/007_01.bvh.gz", "--quantize=-1"],
            "--quantize",
        ),
    ] {
        let out = motif(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
    }
    for bad in [
        ["--filter", "median:3"],
        ["--features", "quaternion"],
        ["--joints", "tail"],
    ] {
        let out = motif(&["features", "replay/cmu/007_01.bvh.gz", bad[0], bad[1]]);
        assert_eq!(out.status.code(), Some(2), "{bad:?}");
    }
}
