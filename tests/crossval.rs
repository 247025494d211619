//! Cross-validation on the real data (`motif eval classify --train`): Bandai dataset-2 walk and
//! run, 5 folds by take. Every take is held out once. With the joint action decision the mean
//! over folds meets the bar (action ≥ 99.5%, style ≥ 98%) and the elderly runs, which
//! the hierarchy loses to walk, come out as run.

mod common;

use serde_json::Value;

#[test]
fn five_folds_of_dataset_2_hold_every_take_out_once_and_the_joint_decision_keeps_old_runs() {
    if common::shared_data().is_none() {
        return;
    }
    let config = common::repo().join("config/train/dataset-2.toml");
    let out = common::motif_stdout(&[
        "eval",
        "classify",
        "--train",
        config.to_str().unwrap(),
        "--folds",
        "5",
        "--method",
        "hmm,hmm-joint",
        "--json",
    ]);
    let cv: Value = serde_json::from_slice(&out).unwrap();
    let folds = cv["folds"].as_array().unwrap();
    assert_eq!(folds.len(), 5);
    let mut held: Vec<String> = folds
        .iter()
        .flat_map(|f| f["reports"][0]["verdicts"].as_array().unwrap().clone())
        .map(|v| v["file"].as_str().unwrap().to_string())
        .collect();
    let n = held.len();
    held.sort();
    held.dedup();
    assert_eq!(held.len(), n, "a take was held out twice");
    assert!(n > 350, "{n} takes");
    let summary = |method: &str| {
        cv["summaries"]
            .as_array()
            .unwrap()
            .iter()
            .find(|s| s["method"] == method)
            .unwrap()
            .clone()
    };
    let joint = summary("hmm-joint");
    let (action, style) = (
        joint["action_mean"].as_f64().unwrap(),
        joint["style_mean"].as_f64().unwrap(),
    );
    println!("hmm-joint: action {action:.4}, style {style:.4}");
    assert!(
        action >= 0.995 && style >= 0.98,
        "action {action}, style {style}"
    );
    let old_runs = |s: &Value| {
        let rows = s["pooled"]["rows"].as_array().unwrap();
        let row = rows
            .iter()
            .find(|r| r["action"] == "run" && r["style"] == "old")
            .unwrap();
        (
            row["action_correct"].as_u64().unwrap(),
            row["clips"].as_u64().unwrap(),
        )
    };
    let (right, clips) = old_runs(&joint);
    assert_eq!(right, clips, "held-out elderly runs named walk");
    // The hierarchy alone loses some of them: the reason for the joint decision.
    let (hierarchy_right, _) = old_runs(&summary("hmm"));
    assert!(hierarchy_right < clips, "{hierarchy_right} of {clips}");
}

#[test]
fn leaving_each_hdm05_actor_out_names_nine_in_ten_actions_right() {
    if common::shared_data().is_none() {
        return;
    }
    let config = common::repo().join("config/train/hdm05.toml");
    let out = common::motif_stdout(&[
        "eval",
        "classify",
        "--train",
        config.to_str().unwrap(),
        "--leave-out",
        "performer",
        "--json",
    ]);
    let cv: Value = serde_json::from_slice(&out).unwrap();
    let folds = cv["folds"].as_array().unwrap();
    let held: Vec<&str> = folds
        .iter()
        .map(|f| f["held_out"].as_str().unwrap())
        .collect();
    assert_eq!(held, ["performer bd", "performer bk", "performer dg"]);
    for fold in folds {
        let actor = &fold["held_out"].as_str().unwrap()["performer ".len()..];
        let verdicts = fold["reports"][0]["verdicts"].as_array().unwrap();
        assert!(verdicts.iter().all(|v| {
            v["file"]
                .as_str()
                .unwrap()
                .contains(&format!("HDM_{actor}_"))
        }));
    }
    let mean = cv["summaries"][0]["action_mean"].as_f64().unwrap();
    println!("HDM05 leave-one-actor-out: action {mean:.4}");
    assert!(mean >= 0.9, "{mean}");
}

/// `eval segment --train`: the default config's HMMs and background, trained on four folds of
/// five, segment the fifth fold's clips padded with its own held-out distractors. Every action
/// clip is held out once, and the means over folds are the ones `docs/RESULTS.md` states.
#[test]
fn five_folds_of_the_default_config_segment_as_documented() {
    if common::shared_data().is_none() {
        return;
    }
    let out = common::motif_stdout(&[
        "eval",
        "segment",
        "--train",
        "config/train/default.toml",
        "--folds",
        "5",
        "--json",
    ]);
    let cv: Value = serde_json::from_slice(&out).unwrap();
    assert_eq!(cv["folds"].as_array().unwrap().len(), 5);
    let trials = cv["pooled"]["trials"].as_array().unwrap();
    let mut files: Vec<&str> = trials.iter().map(|t| t["file"].as_str().unwrap()).collect();
    files.sort();
    files.dedup();
    assert_eq!(files.len(), trials.len(), "a clip was held out twice");
    let segmentation = common::figures::segmentation(&cv["pooled"]);
    common::figures::share(
        "cross-validated segmentation, detected",
        segmentation.detected,
        segmentation.trials,
        "405/408",
    );
    let summary = &cv["summary"];
    let mean = |k: &str| summary[k][0].as_f64().unwrap();
    common::figures::value(
        "detected, mean over folds",
        100.0 * mean("detected"),
        "99.27%",
        0.005,
    );
    common::figures::value(
        "start error, mean over folds",
        mean("start_error"),
        "1.36",
        0.005,
    );
    common::figures::value(
        "end error, mean over folds",
        mean("end_error"),
        "0.54",
        0.005,
    );
    let false_rate = summary["false_per_5_min"].as_f64().unwrap();
    assert!(false_rate <= 1.0, "{false_rate} false segments per 5 min");
}

/// Runs motif from the repository root and expects it to fail.
fn motif_fails(args: &[&str]) -> std::process::Output {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_motif"))
        .args(args)
        .current_dir(common::repo())
        .output()
        .unwrap();
    assert!(!out.status.success(), "motif {args:?} succeeded");
    out
}

/// Cross-validation that cannot hold anything out, segmentation cross-validation without a
/// background, or an "unseen" folder the model saw, is a clear error, not an empty table.
#[test]
fn cross_validation_without_folds_or_background_is_refused() {
    // The tiny config's cells hold one clip each: no fold by take holds one out and trains on
    // the rest.
    let out = motif_fails(&[
        "eval",
        "classify",
        "--train",
        "tests/data/train/tiny.toml",
        "--folds",
        "2",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("no fold both holds out clips"), "{stderr}");
    let out = motif_fails(&["eval", "segment", "--train", "tests/data/train/tiny.toml"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("background model"), "{stderr}");
    // --unseen refuses a folder holding a clip the model trained on.
    let (model, data) = ("models/default.motif", "replay/bandai");
    let out = motif_fails(&[
        "eval", "segment", "--model", model, "--data", data, "--unseen",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("--unseen, but the model trained on"),
        "{stderr}"
    );
}
