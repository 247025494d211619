//! The thesis's other classifiers on real clips with the shipped default model: nearest
//! neighbour (absolute, pseudo-Euclidean, DTW) and the neural forest, beside the HMMs; and,
//! with the real data, their accuracy and segmentation figures as `docs/RESULTS.md` states them.

mod common;

use serde_json::Value;

fn motif_json(args: &[&str]) -> Value {
    serde_json::from_slice(&common::motif_stdout(args)).unwrap()
}

/// Every method of the shipped model classifies the shipped walk and run clips by action.
#[test]
fn every_method_of_the_default_model_classifies_the_shipped_clips() {
    for method in ["hmm", "knn-abs", "knn-euclid", "dtw", "forest"] {
        let out = common::motif_json_lines(&[
            "classify",
            "--model",
            "models/default.motif",
            "--method",
            method,
            "--json",
            "replay/bandai/dataset-2_walk_masculine_002.bvh.gz",
            "replay/bandai/dataset-2_run_feminine_002.bvh.gz",
        ]);
        assert_eq!(out[0]["action"], "walk", "{method}: {out:?}");
        assert_eq!(out[1]["action"], "run", "{method}: {out:?}");
        for line in &out {
            let c = line["confidence"].as_f64().unwrap();
            assert!((0.0..=1.0).contains(&c), "{method}: {line}");
            assert!(line["style"].is_string(), "{method}: {line}");
        }
    }
}

/// On the default model's held-out takes (in-session), every method's action and style accuracy
/// is what `docs/RESULTS.md` states ("The thesis's other classifiers": HMM 98.78% / 96.34%, NN
/// abs 95.12% / 45.12%, NN euclid 95.12% / 43.90%, DTW 100% / 85.37%, forest 100% / 98.78%, to
/// the page's rounding, over 82 clips); so the forest beats the thesis's forest (87.78% /
/// 77.78%) and every method the thesis's NN on actions (65.56%).
#[test]
fn held_out_accuracy_of_every_method_is_as_documented() {
    let Some(data) = common::shared_data() else {
        return;
    };
    let data = data.join("bandai-namco-research-motiondataset");
    let reports = motif_json(&[
        "eval",
        "classify",
        "--model",
        "models/default.motif",
        "--data",
        data.to_str().unwrap(),
        "--validation",
        "--method",
        "hmm,knn-abs,knn-euclid,dtw,forest",
        "--json",
    ]);
    let reports = reports.as_array().unwrap();
    assert_eq!(reports.len(), 5);
    let of = |m: &str| reports.iter().find(|r| r["method"] == m).unwrap();
    let right = |r: &Value, key: &str| {
        (r[key].as_f64().unwrap() * r["clips"].as_f64().unwrap()).round() as usize
    };
    for (method, action, style) in [
        ("hmm", "98.78%", "96.34%"),
        ("knn-abs", "95.12%", "45.12%"),
        ("knn-euclid", "95.12%", "43.90%"),
        ("dtw", "100%", "85.37%"),
        ("forest", "100%", "98.78%"),
    ] {
        let r = of(method);
        assert_eq!(r["clips"], 82, "{method}");
        let what = format!("default model, held out, {method}");
        common::figures::share(
            &format!("{what}, action"),
            right(r, "action_accuracy"),
            82,
            action,
        );
        common::figures::share(
            &format!("{what}, style"),
            right(r, "style_accuracy"),
            82,
            style,
        );
        assert!(r["action_accuracy"].as_f64().unwrap() > 0.6556, "{method}");
    }
    common::figures::stated_phrase(
        "HMM 98.78% / 96.34%, NN abs 95.12% / 45.12%, NN euclid 95.12% / 43.90%, DTW 100% / 85.37%, forest 100% / 98.78%",
    );
    let greedy = motif_json(&[
        "eval",
        "classify",
        "--model",
        "models/default.motif",
        "--data",
        data.to_str().unwrap(),
        "--validation",
        "--method",
        "knn-euclid",
        "--greedy",
        "--json",
    ]);
    assert_eq!(greedy["clips"], 82);
    assert!(greedy["action_accuracy"].as_f64().unwrap() > 0.6556);
    // Held-out takes of the training sessions are familiar to their classes: 0 actions and 1
    // style of 82 below the line, 1 of the 3 wrong styles among them (docs/RESULTS.md,
    // "Familiarity"); only the HMMs report it.
    let familiar = &of("hmm")["familiarity"];
    println!("hmm familiarity: {familiar}");
    let count = |key: &str| familiar[key].as_u64().unwrap();
    assert_eq!(count("clips"), 82);
    assert_eq!(
        [
            count("action_unfamiliar"),
            count("style_unfamiliar"),
            count("style_wrong"),
            count("style_wrong_unfamiliar")
        ],
        [0, 1, 3, 1],
        "{familiar}"
    );
    common::figures::stated_phrase(
        "default model (`jitter = 0.2`), its 82 held-out takes | 82 | 0 | 1 | 1 of 3 wrong",
    );
    assert!(of("forest")["familiarity"].is_null());
    let forest = of("forest");
    assert!(forest["action_accuracy"].as_f64().unwrap() > 0.8778);
    assert!(forest["style_accuracy"].as_f64().unwrap() > 0.7778);
}

/// The thesis's NN segmentation on the padded held-out streams, each method's row of
/// `docs/RESULTS.md` ("Segmentation with nearest neighbour"): detected clips and extra and false
/// segments exactly, start and end errors within 0.005 frames (the page's rounding); so
/// pseudo-Euclidean and DTW find boundaries nearer than the absolute difference does (as in the
/// thesis's Table 7.2).
#[test]
fn nearest_neighbour_segmentation_is_as_documented_and_ranks_as_in_the_thesis() {
    let Some(data) = common::shared_data() else {
        return;
    };
    let data = data.join("bandai-namco-research-motiondataset");
    let measure = |method: &str| {
        let r = motif_json(&[
            "eval",
            "segment",
            "--model",
            "models/default.motif",
            "--data",
            data.to_str().unwrap(),
            "--method",
            method,
            "--json",
        ]);
        let s = common::figures::segmentation(&r);
        (
            s.detected,
            s.trials,
            s.start_error,
            s.end_error,
            s.extra,
            s.false_segments,
        )
    };
    let mut boundary = Vec::new();
    for (method, detected, start, end, extra, false_segments) in [
        ("knn-abs", "64/82", "23.36", "23.02", 37, 131),
        ("knn-euclid", "64/82", "21.47", "22.34", 39, 132),
        ("dtw", "82/82", "5.96", "6.98", 19, 79),
    ] {
        let (hits, trials, s, e, x, f) = measure(method);
        let what = format!("NN segmentation, {method}");
        common::figures::share(&format!("{what}, detected"), hits, trials, detected);
        common::figures::value(&format!("{what}, start error"), s, start, 0.005);
        common::figures::value(&format!("{what}, end error"), e, end, 0.005);
        assert_eq!(
            (x, f),
            (extra, false_segments),
            "{what}: extra and false segments"
        );
        boundary.push((s + e) / 2.0);
    }
    let [abs, euclid, dtw] = boundary[..] else {
        unreachable!()
    };
    assert!(euclid < abs, "pseudo-Euclidean {euclid} vs absolute {abs}");
    assert!(dtw < abs, "DTW {dtw} vs absolute {abs}");
}

/// The marker model (position features, for `/motif/markers` performers) on the default model's
/// 82 held-out takes, as `docs/RESULTS.md` states ("The marker model"): 97.56% action / 96.34%
/// style with the hierarchy (`--method hmm`); on the segmentation protocol 82/82 detected, start / end errors 1.89 / 1.30 frames
/// (within 0.005), 0 false segments and 1 extra segment.
#[test]
fn marker_model_figures_are_as_documented() {
    let Some(data) = common::shared_data() else {
        return;
    };
    let data = data.join("bandai-namco-research-motiondataset");
    let classified = motif_json(&[
        "eval",
        "classify",
        "--model",
        "models/markers.motif",
        "--data",
        data.to_str().unwrap(),
        "--validation",
        "--method",
        "hmm",
        "--json",
    ]);
    let clips = classified["clips"].as_u64().unwrap() as usize;
    assert_eq!(clips, 82);
    let right = |key: &str| (classified[key].as_f64().unwrap() * clips as f64).round() as usize;
    common::figures::share(
        "marker model, action",
        right("action_accuracy"),
        clips,
        "97.56%",
    );
    common::figures::share(
        "marker model, style",
        right("style_accuracy"),
        clips,
        "96.34%",
    );
    let r = motif_json(&[
        "eval",
        "segment",
        "--model",
        "models/markers.motif",
        "--data",
        data.to_str().unwrap(),
        "--json",
    ]);
    let s = common::figures::segmentation(&r);
    common::figures::share("marker model, detected", s.detected, s.trials, "82/82");
    common::figures::value("marker model, start error", s.start_error, "1.89", 0.005);
    common::figures::value("marker model, end error", s.end_error, "1.30", 0.005);
    assert_eq!((s.false_segments, s.extra), (0, 1), "false and extra");
}
