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

/// On the default model's held-out takes (in-session), the forest beats the thesis's forest
/// (87.78% action / 77.78% style) and every method gets the actions right at least as often as
/// the thesis's NN (65.56%).
#[test]
fn held_out_accuracy_of_every_method() {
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
    for r in reports {
        println!(
            "{}: action {:.4}, style {:.4} over {} clips",
            r["method"], r["action_accuracy"], r["style_accuracy"], r["clips"]
        );
        assert_eq!(r["clips"], 82);
        assert!(
            r["action_accuracy"].as_f64().unwrap() > 0.6556,
            "{}",
            r["method"]
        );
    }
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
    // Held-out takes of the training sessions are familiar to their classes (1 of 82 styles
    // below the line measured; docs/RESULTS.md, "Familiarity"); only the HMMs report it.
    let familiar = &of("hmm")["familiarity"];
    println!("hmm familiarity: {familiar}");
    assert_eq!(familiar["clips"], 82);
    assert!(familiar["style_unfamiliar"].as_u64().unwrap() * 20 <= 82);
    assert!(familiar["action_unfamiliar"].as_u64().unwrap() * 20 <= 82);
    assert!(of("forest")["familiarity"].is_null());
    let forest = of("forest");
    assert!(forest["action_accuracy"].as_f64().unwrap() > 0.8778);
    assert!(forest["style_accuracy"].as_f64().unwrap() > 0.7778);
}

/// The thesis's NN segmentation on the padded held-out streams: pseudo-Euclidean and DTW find
/// boundaries nearer than the absolute difference does (as in the thesis's Table 7.2).
#[test]
fn nearest_neighbour_segmentation_errors_rank_as_in_the_thesis() {
    let Some(data) = common::shared_data() else {
        return;
    };
    let data = data.join("bandai-namco-research-motiondataset");
    let error = |method: &str| {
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
        let hits: Vec<&Value> = r["trials"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|t| t["detected"] == true)
            .collect();
        let mean = |k: &str| {
            hits.iter().map(|t| t[k].as_f64().unwrap()).sum::<f64>() / hits.len().max(1) as f64
        };
        let e = (mean("start_error") + mean("end_error")) / 2.0;
        println!(
            "{method}: {} detected, mean boundary error {e:.2} frames",
            hits.len()
        );
        (hits.len(), e)
    };
    let (abs_hits, abs) = error("knn-abs");
    let (euclid_hits, euclid) = error("knn-euclid");
    let (dtw_hits, dtw) = error("dtw");
    assert!(abs_hits >= 50 && euclid_hits >= 50 && dtw_hits >= 75);
    assert!(euclid < abs, "pseudo-Euclidean {euclid} vs absolute {abs}");
    assert!(dtw < abs, "DTW {dtw} vs absolute {abs}");
}
