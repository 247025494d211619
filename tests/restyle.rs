//! Re-stylisation on real takes: `motif restyle` with the shipped default model writes a BVH of
//! the input's skeleton, rate and length that changes what it should and nothing else; bad
//! requests get clear errors; and, with the real data, `motif eval restyle` meets the figures
//! `docs/RESULTS.md` gives.

mod common;

use std::process::Command;

use motif::clip::Clip;

const WALK: &str = "replay/bandai/dataset-2_walk_masculine_002.bvh.gz";

fn restyle(extra: &[&str], out: &std::path::Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_motif"))
        .args(["restyle", "--model", "models/default.motif", WALK])
        .args(extra)
        .arg("-o")
        .arg(out)
        .current_dir(common::repo())
        .output()
        .unwrap()
}

#[test]
fn a_masculine_walk_becomes_feminine_with_the_inputs_skeleton_rate_and_length() {
    let dir = tempfile::tempdir().unwrap();
    let input = Clip::read(common::repo().join(WALK)).unwrap();
    let width = input.motion.channels();
    for space in ["euler", "rotation"] {
        let path = dir.path().join(format!("{space}.bvh"));
        let out = restyle(
            &["--from", "masculine", "--to", "feminine", "--space", space],
            &path,
        );
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let output = Clip::read(&path).unwrap();
        assert!(output.skeleton.same_layout(&input.skeleton));
        for (a, b) in output.skeleton.joints().iter().zip(input.skeleton.joints()) {
            assert!((a.offset - b.offset).norm() < 1e-5, "{}", a.name);
        }
        assert_eq!(output.motion.len(), input.motion.len());
        assert_eq!(output.motion.frame_time(), input.motion.frame_time());
        // Spine, arms and legs change; the head, neck and toes do not.
        let changed = |joint: &str| {
            let j = input.skeleton.find(joint).unwrap();
            let range = input.skeleton.joints()[j].channel_range();
            let rotations: Vec<usize> = input.skeleton.joints()[j]
                .rotation_channels()
                .into_iter()
                .map(|(_, c)| c)
                .collect();
            assert!(range.len() >= rotations.len());
            (0..input.motion.len())
                .flat_map(|t| rotations.iter().map(move |&c| (t, c)))
                .map(|(t, c)| {
                    (output.motion.values()[t * width + c] - input.motion.values()[t * width + c])
                        .abs()
                })
                .fold(0.0, f64::max)
        };
        assert!(
            changed("UpperArm_L") > 1.0,
            "{space}: the left upper arm did not change"
        );
        assert!(
            changed("UpperLeg_R") > 0.5,
            "{space}: the right thigh did not change"
        );
        assert!(changed("Head") < 1e-4, "{space}: the head changed");
        assert!(changed("Toes_L") < 1e-4, "{space}: the toes changed");
    }
    // Weight 0 is the input, to the file's six decimals.
    let path = dir.path().join("zero.bvh");
    let out = restyle(
        &["--from", "masculine", "--to", "feminine", "--weight", "0"],
        &path,
    );
    assert!(out.status.success());
    let zero = Clip::read(&path).unwrap();
    for (a, b) in zero.motion.values().iter().zip(input.motion.values()) {
        assert!((a - b).abs() < 1e-5);
    }
}

#[test]
fn manual_offsets_and_interpolation_work_and_bad_requests_say_why() {
    let dir = tempfile::tempdir().unwrap();
    let input = Clip::read(common::repo().join(WALK)).unwrap();
    let offsets = dir.path().join("offsets.toml");
    std::fs::write(&offsets, "Head = [5.0, 0.0, -2.5]\n").unwrap();
    let path = dir.path().join("offsets.bvh");
    let out = restyle(
        &[
            "--from",
            "masculine",
            "--to",
            "feminine",
            "--weight",
            "0",
            "--offsets",
        ],
        &path,
    );
    assert!(!out.status.success(), "--offsets needs its file");
    let out = restyle(
        &[
            "--from",
            "masculine",
            "--to",
            "feminine",
            "--weight",
            "0",
            "--offsets",
            offsets.to_str().unwrap(),
        ],
        &path,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let shifted = Clip::read(&path).unwrap();
    let head = input.skeleton.find("Head").unwrap();
    let channels = input.skeleton.joints()[head].rotation_channels();
    let w = input.motion.channels();
    for t in [0, 100] {
        for ((_, c), d) in channels.iter().zip([5.0, 0.0, -2.5]) {
            let got = shifted.motion.values()[t * w + c] - input.motion.values()[t * w + c];
            assert!((got - d).abs() < 1e-5, "frame {t} channel {c}: {got}");
        }
    }
    // Interpolation halfway to a feminine take of another action keeps the length.
    let out = restyle(
        &[
            "--from",
            "masculine",
            "--to",
            "feminine",
            "--method",
            "interp",
            "--weight",
            "0.5",
            "--target",
            "replay/bandai/dataset-2_run_feminine_002.bvh.gz",
        ],
        &dir.path().join("interp.bvh"),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        Clip::read(dir.path().join("interp.bvh"))
            .unwrap()
            .motion
            .len(),
        input.motion.len()
    );
    // Styles combine: a second difference added on top changes the output again, and a
    // malformed one is refused.
    let single = dir.path().join("single.bvh");
    let both = dir.path().join("both.bvh");
    assert!(
        restyle(&["--from", "masculine", "--to", "feminine"], &single)
            .status
            .success()
    );
    let out = restyle(
        &[
            "--from",
            "masculine",
            "--to",
            "feminine",
            "--add",
            "young:old:0.5",
        ],
        &both,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (a, b) = (Clip::read(&single).unwrap(), Clip::read(&both).unwrap());
    assert_eq!(a.motion.len(), b.motion.len());
    let differ = a
        .motion
        .values()
        .iter()
        .zip(b.motion.values())
        .filter(|(x, y)| (*x - *y).abs() > 0.1)
        .count();
    assert!(differ > 1000, "{differ} values differ");
    for bad in ["young", "young:old:lots", "a:b:c:d"] {
        let out = restyle(
            &["--from", "masculine", "--to", "feminine", "--add", bad],
            &both,
        );
        assert_eq!(out.status.code(), Some(2), "{bad}");
        assert!(
            String::from_utf8_lossy(&out.stderr).contains("--add"),
            "{bad}"
        );
    }
    // A pair the model does not have, and a joint the skeleton does not have.
    let out = restyle(
        &["--from", "masculine", "--to", "robotic"],
        &dir.path().join("x.bvh"),
    );
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("no style difference masculine → robotic"),
        "{stderr}"
    );
    assert!(stderr.contains("masculine → feminine"), "{stderr}");
    std::fs::write(&offsets, "Tail = [1.0, 2.0, 3.0]\n").unwrap();
    let out = restyle(
        &[
            "--from",
            "masculine",
            "--to",
            "feminine",
            "--offsets",
            offsets.to_str().unwrap(),
        ],
        &dir.path().join("y.bvh"),
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no joint \"Tail\""));
}

/// What `motif eval restyle` gives on the default model's held-out takes with `extra`
/// arguments.
struct Restyled {
    trials: usize,
    pcc: usize,
    style: usize,
    action: usize,
    skate_before: f64,
    skate_after: f64,
}

fn held_out(data: &std::path::Path, extra: &[&str]) -> Restyled {
    let out = Command::new(env!("CARGO_BIN_EXE_motif"))
        .args([
            "eval",
            "restyle",
            "--model",
            "models/default.motif",
            "--json",
        ])
        .args(extra)
        .arg("--data")
        .arg(data.join("bandai-namco-research-motiondataset"))
        .current_dir(common::repo())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let trials = report["trials"].as_array().unwrap();
    let count = |f: &dyn Fn(&serde_json::Value) -> bool| trials.iter().filter(|t| f(t)).count();
    let mean = |key: &str| {
        trials.iter().map(|t| t[key].as_f64().unwrap()).sum::<f64>() / trials.len() as f64
    };
    let r = Restyled {
        trials: trials.len(),
        pcc: count(&|t| t["rho_target"].as_f64() > t["rho_source"].as_f64()),
        style: count(&|t| t["classified_style"] == t["to"]),
        action: count(&|t| t["classified_action"] == t["action"]),
        skate_before: mean("skate_before"),
        skate_after: mean("skate_after"),
    };
    println!(
        "{extra:?}: {} trials: PCC {}, style {}, action {}, skate {:.1} -> {:.1}",
        r.trials, r.pcc, r.style, r.action, r.skate_before, r.skate_after
    );
    r
}

/// On the default model's held-out takes, each re-stylisation's row of `docs/RESULTS.md`
/// ("Re-stylisation"): 69 transformations; PCC success, style agreement and actions kept to the
/// page's rounding; foot skate within 0.05 cm/s. The additive model meets the PCC target (≥ 90%)
/// and keeps every action, plain and retimed; its style agreement (53.6%, 56.5% retimed) falls
/// short of 80% (see there). The ANN transfer moves the takes towards the target style far more often than
/// leaving them does (0%), if less often than the additive model (as in the thesis).
#[test]
fn held_out_restyling_is_as_documented() {
    let Some(data) = common::shared_data() else {
        return;
    };
    for (extra, pcc, style, action, skate) in [
        (
            &["--space", "rotation"][..],
            "98.6%",
            "53.6%",
            "100%",
            "133.4",
        ),
        (
            &["--space", "rotation", "--retime"],
            "98.6%",
            "56.5%",
            "100%",
            "127.7",
        ),
        (&["--method", "forest"], "56.5%", "17.4%", "72.5%", "534.5"),
    ] {
        let r = held_out(&data, extra);
        let what = format!("restyle {extra:?}");
        assert_eq!(r.trials, 69, "{what}: transformations");
        common::figures::share(&format!("{what}, PCC success"), r.pcc, r.trials, pcc);
        common::figures::share(&format!("{what}, style = target"), r.style, r.trials, style);
        common::figures::share(&format!("{what}, action kept"), r.action, r.trials, action);
        common::figures::value(
            &format!("{what}, skate before"),
            r.skate_before,
            "96.1",
            0.05,
        );
        common::figures::value(&format!("{what}, skate after"), r.skate_after, skate, 0.05);
    }
}

/// The ANN transfer on the shipped walk: the model file's networks (one per action and style
/// of the pairs) turn it into a BVH of the same skeleton and length whose changed joints moved,
/// weight 0 gives the input, and a model without networks says how to get them.
#[test]
fn forest_transfer_restyles_the_walk_and_a_model_without_networks_says_why() {
    use motif::recognizer::Recognizer;
    let model = Recognizer::load(&common::repo().join("models/default.motif")).unwrap();
    let forest = model.restyle_forest.as_ref().expect("transfer networks");
    assert_eq!(
        forest.styles("walk").len(),
        6,
        "{:?}",
        forest.styles("walk")
    );
    let clip = Clip::read(common::repo().join(WALK)).unwrap();
    let same = forest
        .transfer(&clip.skeleton, &clip.motion, "walk", "feminine", 0.0)
        .unwrap();
    for (a, b) in same.values().iter().zip(clip.motion.values()) {
        assert!(
            (a - b).abs() < 1e-6 || ((a - b).abs() - 360.0).abs() < 1e-6,
            "{a} {b}"
        );
    }
    let e = forest
        .transfer(&clip.skeleton, &clip.motion, "walk", "zombie", 1.0)
        .unwrap_err();
    assert!(e.to_string().contains("walk zombie"), "{e}");

    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("feminine.bvh");
    let run = restyle(
        &[
            "--from",
            "masculine",
            "--to",
            "feminine",
            "--method",
            "forest",
        ],
        &out,
    );
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let written = Clip::read(&out).unwrap();
    assert!(written.skeleton.same_layout(&clip.skeleton));
    assert_eq!(written.motion.len(), clip.motion.len());
    let joints: Vec<usize> = forest
        .joints
        .iter()
        .map(|j| clip.skeleton.find(&j.name).unwrap())
        .collect();
    let moved = clip
        .skeleton
        .rotation_channels_of(&joints)
        .iter()
        .map(|&c| {
            (1..clip.motion.len())
                .map(|t| (written.motion.frame(t)[c] - clip.motion.frame(t)[c]).abs())
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max);
    assert!(moved > 1.0, "the changed joints moved at most {moved}°");

    let mut bare = model.clone();
    bare.restyle_forest = None;
    let path = dir.path().join("bare.motif");
    bare.write_to(std::fs::File::create(&path).unwrap())
        .unwrap();
    let run = Command::new(env!("CARGO_BIN_EXE_motif"))
        .args(["restyle", "--model"])
        .arg(&path)
        .args([
            "--from",
            "masculine",
            "--to",
            "feminine",
            "--method",
            "forest",
            "-o",
        ])
        .arg(dir.path().join("x.bvh"))
        .arg(common::repo().join(WALK))
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&run.stderr).contains("forest = true"),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
}
