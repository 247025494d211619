//! `motif train`, `classify`, `eval classify` and `model show|export`, as the real binary, on
//! the clips shipped in `replay/` and the shipped default model (and the familiarity of an
//! edited clip, through the library).

mod common;

use std::process::{Command, Output};

use serde_json::Value;

fn motif(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_motif"))
        .args(args)
        .current_dir(common::repo())
        .output()
        .unwrap()
}

fn ok(out: &Output) -> String {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout.clone()).unwrap()
}

#[test]
fn train_classify_eval_show_and_export_a_tiny_model() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("tiny.motif");
    let model = model.to_str().unwrap();
    let summary = ok(&motif(&[
        "train",
        "--config",
        "tests/data/train/tiny.toml",
        "-o",
        model,
        "--quiet",
    ]));
    assert!(summary.contains("walk/masculine"), "{summary}");
    assert!(summary.contains("models from 3 clips"), "{summary}");

    let out = ok(&motif(&[
        "classify",
        "--model",
        model,
        "--json",
        "replay/bandai/dataset-2_walk_masculine_002.bvh.gz",
        "replay/bandai/dataset-1_dash_normal_001.bvh",
    ]));
    let lines: Vec<Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 2);
    assert_eq!(
        lines[0]["file"],
        "replay/bandai/dataset-2_walk_masculine_002.bvh.gz"
    );
    for key in [
        "action",
        "style",
        "action_scores",
        "style_scores",
        "confidence",
    ] {
        assert!(lines[0].get(key).is_some(), "missing {key}");
    }
    assert_eq!(
        (lines[0]["action"].as_str(), lines[1]["action"].as_str()),
        (Some("walk"), Some("run"))
    );
    assert!(
        lines[0]["action_scores"]["walk"].as_f64().unwrap()
            > lines[0]["action_scores"]["run"].as_f64().unwrap()
    );
    // The walk is the only walk (and walk/masculine) training clip: classified, it scores
    // exactly what training stored for it, so every stored score is at or below its own.
    assert_eq!(lines[0]["familiarity"], 1.0, "{}", lines[0]);
    assert_eq!(lines[0]["style_familiarity"], 1.0, "{}", lines[0]);

    let table = ok(&motif(&[
        "eval",
        "classify",
        "--model",
        model,
        "--data",
        "replay/bandai",
    ]));
    assert!(table.contains("overall"), "{table}");
    assert!(table.contains("action confusion"));
    let report: Value = serde_json::from_str(&ok(&motif(&[
        "eval",
        "classify",
        "--model",
        model,
        "--data",
        "replay/bandai",
        "--json",
    ])))
    .unwrap();
    assert_eq!(report["clips"], 3);

    let show = ok(&motif(&["model", "show", model]));
    assert!(
        show.contains("actions:    run, walk") && show.contains("states:     3"),
        "{show}"
    );
    let export: Value =
        serde_json::from_str(&ok(&motif(&["model", "export", model, "--json"]))).unwrap();
    assert_eq!(export["format"], "motif-model");
    assert_eq!(
        export["actions"]["walk"]["start"].as_array().unwrap().len(),
        3
    );
    assert!(export["styles"]["walk"]["masculine"]["emission"]["means"].is_array());
    let scores = &export["training_scores"];
    assert_eq!(scores["actions"]["run"].as_array().unwrap().len(), 2);
    assert_eq!(
        scores["styles"]["walk"]["masculine"][0],
        lines[0]["style_scores"]["masculine"]
    );

    // A damaged copy: clear errors, exit 2.
    let bytes = std::fs::read(model).unwrap();
    let damaged = dir.path().join("damaged.motif");
    let mut flipped = bytes.clone();
    let at = bytes.len() - 30;
    flipped[at] ^= 1;
    std::fs::write(&damaged, &flipped).unwrap();
    let out = motif(&[
        "classify",
        "--model",
        damaged.to_str().unwrap(),
        "replay/bandai/dataset-1_dash_normal_001.bvh",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("corrupted"));
    std::fs::write(&damaged, &bytes[..bytes.len() / 2]).unwrap();
    let out = motif(&["model", "show", damaged.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("truncated"));
    let out = motif(&[
        "model",
        "show",
        "replay/bandai/dataset-1_dash_normal_001.bvh",
    ]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("not a motif model file"));
}

#[test]
fn a_bad_training_config_lists_every_problem() {
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("bad.toml");
    let text = std::fs::read_to_string(common::repo().join("tests/data/train/tiny.toml"))
        .unwrap()
        .replace("states = 3", "states = 0")
        .replace("cutoff_hz = 6.0", "cutoff_hz = 60.0")
        .replace("[data]", "[data]\nholdout = 1.5");
    std::fs::write(&config, text).unwrap();
    let out = motif(&[
        "train",
        "--config",
        config.to_str().unwrap(),
        "-o",
        dir.path().join("x").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    for needle in ["model.states", "preprocess.filter", "data.holdout"] {
        assert!(stderr.contains(needle), "{needle}: {stderr}");
    }
}

/// `motif train --quiet` on config `text`, written as `dir/name.toml`, to `dir/name.motif`: the
/// process output and the model path.
fn train_config(
    dir: &std::path::Path,
    name: &str,
    text: &str,
) -> (std::process::Output, std::path::PathBuf) {
    let config = dir.join(format!("{name}.toml"));
    std::fs::write(&config, text).unwrap();
    let model = dir.join(format!("{name}.motif"));
    let out = motif(&[
        "train",
        "--config",
        config.to_str().unwrap(),
        "-o",
        model.to_str().unwrap(),
        "--quiet",
    ]);
    (out, model)
}

/// `model.action_joints`: the action models see fewer columns than the style models; a
/// selection with none of the features' joints, or a codebook (one symbol for every column),
/// is refused.
#[test]
fn action_joints_narrow_the_action_models_and_bad_selections_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let tiny = std::fs::read_to_string(common::repo().join("tests/data/train/tiny.toml")).unwrap();
    let train = |name: &str, text: String| train_config(dir.path(), name, &text);
    let (out, model) = train(
        "narrow",
        tiny.replace(r#"joints = "lower7""#, r#"joints = "all""#)
            .replace("[model]", "[model]\naction_joints = \"lower7\""),
    );
    ok(&out);
    let shown = ok(&motif(&["model", "show", model.to_str().unwrap()]));
    // Hips (6), six leg joints (18), root.* and body.* (4) of the 70 columns.
    assert!(
        shown.contains("action joints: Lower7 (28 of 70 columns)"),
        "{shown}"
    );
    let classified = ok(&motif(&[
        "classify",
        "--model",
        model.to_str().unwrap(),
        "--json",
        "replay/bandai/dataset-2_walk_masculine_002.bvh.gz",
    ]));
    let line: Value = serde_json::from_str(classified.trim()).unwrap();
    assert_eq!(line["action"], "walk", "{line}");

    let (out, _) = train(
        "none",
        tiny.replace(
            "[model]",
            "[model]\naction_joints = { list = [\"left_hand\"] }",
        ),
    );
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("selects none of the features' joints"),
        "{stderr}"
    );

    let (out, _) = train(
        "codebook",
        tiny.replace(
            r#"emission = { type = "gaussian" }"#,
            "emission = { type = \"codebook\", symbols = 8 }\naction_joints = \"lower7\"",
        ),
    );
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("model.action_joints"), "{stderr}");
}

/// `model.jitter`: the trained Gaussians are widened by the velocity variance of that
/// jitter (means and transitions as without it) and `model show` says so; a negative jitter,
/// or one with binned emissions, is refused.
#[test]
fn jitter_widens_the_trained_gaussians_and_bad_values_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let tiny = std::fs::read_to_string(common::repo().join("tests/data/train/tiny.toml")).unwrap();
    let train = |name: &str, text: String| train_config(dir.path(), name, &text);
    let (out, plain) = train("plain", tiny.clone());
    ok(&out);
    let (out, widened) = train("widened", tiny.replace("[model]", "[model]\njitter = 0.2"));
    ok(&out);
    let shown = ok(&motif(&["model", "show", widened.to_str().unwrap()]));
    assert!(
        shown.contains("jitter: 0.2 deg or cm a frame at 30 fps"),
        "{shown}"
    );
    assert!(ok(&motif(&["model", "show", plain.to_str().unwrap()])).contains("jitter: none"));
    // Same means and transitions; every variance at least as large, some larger.
    let export = |m: &std::path::Path| -> Value {
        serde_json::from_str(&ok(&motif(&[
            "model",
            "export",
            m.to_str().unwrap(),
            "--json",
        ])))
        .unwrap()
    };
    let (a, b) = (export(&plain), export(&widened));
    let walk = |v: &Value, key: &str| v["actions"]["walk"]["emission"][key].clone();
    assert_eq!(walk(&a, "means"), walk(&b, "means"));
    assert_eq!(
        a["actions"]["walk"]["transitions"],
        b["actions"]["walk"]["transitions"]
    );
    let flat = |v: Value| -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .flat_map(|r| r.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()))
            .collect()
    };
    let (va, vb) = (flat(walk(&a, "variances")), flat(walk(&b, "variances")));
    assert_eq!(va.len(), vb.len());
    assert!(va.iter().zip(&vb).all(|(x, y)| y >= x));
    assert!(va.iter().zip(&vb).any(|(x, y)| y > &(x + 1e-3)));

    let (out, _) = train(
        "negative",
        tiny.replace("[model]", "[model]\njitter = -1.0"),
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("model.jitter"));
    let (out, _) = train(
        "bins",
        tiny.replace(
            r#"emission = { type = "gaussian" }"#,
            "emission = { type = \"bins\", step = 3.0, max_bin = 10 }\njitter = 0.2",
        ),
    );
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("model.jitter needs gaussian"), "{stderr}");
}

#[test]
fn the_default_model_loads_and_classifies_the_shipped_bandai_clips() {
    let out = ok(&motif(&[
        "classify",
        "--model",
        "models/default.motif",
        "--json",
        "replay/bandai/dataset-2_walk_masculine_002.bvh.gz",
        "replay/bandai/dataset-2_run_feminine_002.bvh.gz",
    ]));
    let lines: Vec<Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines[0]["action"], "walk");
    assert_eq!(lines[1]["action"], "run");
    // The shipped model stores its training clips' scores: these two takes' sessions are in
    // its training data, so they are not flagged as unlike it.
    for line in &lines {
        for key in ["familiarity", "style_familiarity"] {
            let f = line[key].as_f64().unwrap_or(-1.0);
            assert!((0.01..=1.0).contains(&f), "{key}: {line}");
        }
    }
    let text = ok(&motif(&[
        "classify",
        "--model",
        "models/default.motif",
        "replay/bandai/dataset-2_run_feminine_002.bvh.gz",
    ]));
    assert!(text.contains(", familiarity "), "{text}");
    assert!(!text.contains("unlike"), "{text}");
    let show = ok(&motif(&["model", "show", "models/default.motif"]));
    assert!(show.contains("feminine") && show.contains("neutral"));
    assert!(
        show.contains("familiar:   the scores of 326 training clips"),
        "{show}"
    );
}

/// A walk with its arm swing doubled is still a walk, but its style is unlike every style
/// model's training clips, and the familiarity says so; and so it does through the 0.2° of
/// capture jitter the model is built for, which leaves the walk as captured familiar.
#[test]
fn a_walk_with_doubled_arm_swing_is_flagged_as_unlike_the_style_training_clips() {
    use motif::clip::Clip;
    use motif::recognizer::{Recognizer, UNFAMILIAR};
    use motif::skeleton::canonical::CanonicalMaps;

    let repo = common::repo();
    let model = Recognizer::load(&repo.join("models/default.motif")).unwrap();
    let maps = CanonicalMaps::builtin();
    let clip = Clip::read(repo.join("replay/bandai/dataset-2_walk_masculine_002.bvh.gz")).unwrap();
    let swung = common::walk_with_doubled_arm_swing();
    let as_is = model.classify(&clip, &maps).unwrap();
    let swung_as = model.classify(&swung, &maps).unwrap();
    println!(
        "as captured: {:?} / {:?}; arm swing doubled: {:?} / {:?}, confidence {:?}",
        as_is.familiarity,
        as_is.style_familiarity,
        swung_as.familiarity,
        swung_as.style_familiarity,
        swung_as.style_confidence
    );
    assert_eq!(swung_as.action, "walk");
    assert!(as_is.style_familiarity.unwrap() >= UNFAMILIAR);
    assert!(swung_as.style_familiarity.unwrap() < UNFAMILIAR);
    for seed in 0..3 {
        let noisy = |c: &Clip| Clip {
            motion: common::jittered(&c.motion, 0.2, seed),
            ..c.clone()
        };
        let (a, b) = (
            model.classify(&noisy(&clip), &maps).unwrap(),
            model.classify(&noisy(&swung), &maps).unwrap(),
        );
        println!(
            "jitter 0.2, seed {seed}: {:?} and {:?}",
            a.style_familiarity, b.style_familiarity
        );
        assert!(a.style_familiarity.unwrap() >= UNFAMILIAR);
        assert!(b.style_familiarity.unwrap() < UNFAMILIAR);
    }
}

/// `motif plot` draws the shipped session: the segments it labels are those `motif segment`
/// finds, each class has a curve, and a file name that is not `.svg` is refused.
#[test]
fn plot_draws_the_segments_that_segment_finds() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("session.svg");
    let session = "replay/sessions/walk-run-dash-walk.bvh.gz";
    let model = "models/default.motif";
    ok(&motif(&[
        "plot",
        session,
        "--model",
        model,
        "-o",
        out.to_str().unwrap(),
    ]));
    let svg = std::fs::read_to_string(&out).unwrap();
    assert!(svg.starts_with("<svg"), "{}", &svg[..100.min(svg.len())]);
    let segments = ok(&motif(&["segment", "--model", model, session, "--json"]));
    let labels: Vec<String> = segments
        .lines()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap())
        .filter(|e| e["event"] == "segment")
        .map(|e| {
            format!(
                "{} · {}",
                e["action"].as_str().unwrap(),
                e["style"].as_str().unwrap()
            )
        })
        .collect();
    assert_eq!(labels.len(), 3, "{labels:?}");
    // The text of every <text> element.
    let texts: Vec<&str> = svg
        .split("</text>")
        .filter_map(|piece| piece.rsplit_once('>').map(|(_, t)| t.trim()))
        .collect();
    let drawn: Vec<&str> = texts
        .iter()
        .copied()
        .filter(|t| t.contains(" · "))
        .collect();
    assert_eq!(drawn, labels, "segments drawn");
    for class in ["background", "walk", "run"] {
        assert!(texts.contains(&class), "no legend for {class}");
    }
    let refused = motif(&["plot", session, "--model", model, "-o", "session.png"]);
    assert_eq!(refused.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("SVG"));
}

/// A clip whose skeleton lists its rotation channels in another order (the shipped CMU clip:
/// Z Y X, where the default model's Bandai clips have Z X Y) gives Euler velocities of other
/// quantities under the same names: `classify` and `segment` refuse it, saying so, instead of
/// answering from the wrong columns.
#[test]
fn a_skeleton_with_another_rotation_order_is_refused_not_misread() {
    for command in ["classify", "segment"] {
        let out = motif(&[
            command,
            "--model",
            "models/default.motif",
            "replay/cmu/007_01.bvh.gz",
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{command}: {err}");
        assert!(
            err.contains("column 2 is hips.vel_yrot where the model has hips.vel_xrot")
                && err.contains("another order"),
            "{command}: {err}"
        );
    }
}
