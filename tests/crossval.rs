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
