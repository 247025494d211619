//! The cross-session configs (`config/train/cross-session.toml`, `one-session.toml`) trained
//! on dataset-2 and scored on dataset-1, another capture session (issue 4, docs/RESULTS.md).
//! HMMs only: the configs' nearest-neighbour and forest parts are left out to keep this quick.

mod common;

use std::path::Path;

use serde_json::Value;

/// The shipped config at `name`, with its data folders under `data` and only the HMM parts.
fn hmm_config(name: &str, data: &Path) -> String {
    let path = common::repo().join("config/train").join(name);
    let mut config: toml::Table = toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    config.remove("knn");
    config.remove("forest");
    let folders = config["data"]["folders"].as_array().unwrap().clone();
    let moved = folders
        .iter()
        .map(|f| {
            let f = f.as_str().unwrap();
            let rest = f
                .strip_prefix("../shared/data/")
                .expect("a shared data folder");
            toml::Value::String(data.join(rest).display().to_string())
        })
        .collect();
    config["data"]
        .as_table_mut()
        .unwrap()
        .insert("folders".into(), toml::Value::Array(moved));
    toml::to_string(&config).unwrap()
}

/// Trains `config` and scores it on dataset-1: (clips, actions right, styles right), and the
/// report's familiarity counts.
fn train_and_score(config: &str, data: &Path) -> (u64, u64, u64, Value) {
    let dir = tempfile::tempdir().unwrap();
    let (file, model) = (dir.path().join("c.toml"), dir.path().join("c.motif"));
    std::fs::write(&file, hmm_config(config, data)).unwrap();
    let (file, model) = (file.to_str().unwrap(), model.to_str().unwrap());
    common::motif_stdout(&["train", "--config", file, "-o", model, "--quiet"]);
    let d1 = data.join(
        "bandai-namco-research-motiondataset/dataset/Bandai-Namco-Research-Motiondataset-1/data",
    );
    let report: Value = serde_json::from_slice(&common::motif_stdout(&[
        "eval",
        "classify",
        "--model",
        model,
        "--data",
        d1.to_str().unwrap(),
        "--method",
        "hmm",
        "--json",
    ]))
    .unwrap();
    let sum = |key: &str| -> u64 {
        report["rows"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r[key].as_u64().unwrap())
            .sum()
    };
    (
        sum("clips"),
        sum("action_correct"),
        sum("style_correct"),
        report["familiarity"].clone(),
    )
}

/// Issue 4's cross-session action target (≥ 95%), met by the action models on the lower 7
/// joints: 21/21. The style figure is 8/21 (target 60%, missed; a classifier that looks only at
/// walking speed gets 6/21), and the familiarity flags 20 of the 21 styles, 12 of the 13 wrong
/// ones; each figure exactly as `docs/RESULTS.md` states it (training is seeded).
#[test]
fn cross_session_figures_are_as_documented() {
    let Some(data) = common::shared_data() else {
        return;
    };
    let (clips, actions, styles, familiar) = train_and_score("cross-session.toml", &data);
    println!("cross-session: {actions}/{clips} actions, {styles}/{clips} styles");
    assert_eq!(clips, 21, "walk, run and dash in seven styles");
    common::figures::share("cross-session actions", actions as usize, 21, "21/21");
    common::figures::share("cross-session styles", styles as usize, 21, "8/21");
    // The performers are new to the style models, and the familiarity says so (20 of 21
    // measured, 12 of the 13 wrong styles), where held-out takes of the training sessions are
    // flagged 1 time in 82 (tests/classifiers.rs).
    println!("familiarity: {familiar}");
    let count = |key: &str| familiar[key].as_u64().unwrap();
    assert_eq!(count("clips"), clips);
    assert_eq!(count("action_unfamiliar"), 4, "{familiar}");
    assert_eq!(count("style_unfamiliar"), 20, "{familiar}");
    assert_eq!(
        (count("style_wrong"), count("style_wrong_unfamiliar")),
        (13, 12),
        "{familiar}"
    );
    common::figures::stated_phrase(
        "`cross-session.toml`, dataset-1 walk/run/dash (other sessions) | 21 | 4 | 20 | 12 of 13 wrong",
    );
}

/// The three styles that each dataset captured in one session: 9/9 actions and 6/9 styles, as
/// `docs/RESULTS.md` states; speed alone gets 4/9 (docs/experiments/one_session_styles.py) and
/// chance is 3/9.
#[test]
fn one_session_figures_are_as_documented() {
    let Some(data) = common::shared_data() else {
        return;
    };
    let (clips, actions, styles, _) = train_and_score("one-session.toml", &data);
    println!("one-session: {actions}/{clips} actions, {styles}/{clips} styles");
    assert_eq!(clips, 9, "walk, run and dash in three styles");
    assert_eq!(actions, clips);
    common::figures::share("one-session styles", styles as usize, 9, "6/9");
}
