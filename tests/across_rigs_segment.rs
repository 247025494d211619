//! `config/train/two-parts.toml` segments padded streams of Bandai's held-out takes and of two
//! sources it never saw (Xia's CMU skeleton, HDM05's actors), as `docs/RESULTS.md` states ("A
//! model in two parts"). Needs `../shared`; trains the model (about a minute).

mod common;

use common::figures;
use serde_json::Value;

fn segment(model: &str, data: &std::path::Path, unseen: bool) -> figures::Segmentation {
    let mut args = vec![
        "eval",
        "segment",
        "--model",
        model,
        "--data",
        data.to_str().unwrap(),
        "--json",
    ];
    if unseen {
        args.push("--unseen");
    }
    let report: Value = serde_json::from_slice(&common::motif_stdout(&args)).unwrap();
    figures::segmentation(&report)
}

#[test]
fn the_two_parts_model_segments_bandai_xia_and_hdm05_as_documented() {
    let Some(shared) = common::shared_data() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("two-parts.motif");
    let model = model.to_str().unwrap();
    common::motif_stdout(&[
        "train",
        "--config",
        "config/train/two-parts.toml",
        "-o",
        model,
    ]);
    let cases = [
        (
            "Bandai",
            "bandai-namco-research-motiondataset",
            false,
            "82/82",
        ),
        ("Xia", "xia2015-style-cmu-skeleton", true, "10/12"),
        ("HDM05", "hdm05-cut-clips", true, "40/40"),
    ];
    let mut found = Vec::new();
    for (name, folder, unseen, detected) in cases {
        let s = segment(model, &shared.join(folder), unseen);
        figures::share(
            &format!("two-parts, {name} detected"),
            s.detected,
            s.trials,
            detected,
        );
        found.push(s);
    }
    // The means are over the detected clips, rounded to two decimals on the page.
    figures::value(
        "two-parts, Bandai start error",
        found[0].start_error,
        "0.60",
        0.005,
    );
    figures::value(
        "two-parts, Bandai end error",
        found[0].end_error,
        "3.24",
        0.005,
    );
    figures::value(
        "two-parts, HDM05 start error",
        found[2].start_error,
        "4.60",
        0.005,
    );
    assert_eq!(found[0].false_segments, 1, "Bandai false segments");
}
