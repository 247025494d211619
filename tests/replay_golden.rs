//! The replay golden test: `replay/sessions/walk-run-dash-walk.bvh.gz` (shipped clips joined)
//! through `motif segment` with the shipped default model gives, event for event, the events in
//! `replay/sessions/walk-run-dash-walk.events.jsonl`: labels and frame numbers exactly, numbers
//! within 1e-9 (relative).
//!
//! When the model or the segmenter changes on purpose, regenerate the golden file and review
//! the diff:
//! `cargo run --release -- segment --model models/default.motif --json replay/sessions/walk-run-dash-walk.bvh.gz > replay/sessions/walk-run-dash-walk.events.jsonl`

mod common;

use serde_json::Value;

fn same(a: &Value, b: &Value, path: &str) -> Result<(), String> {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) if x.is_f64() || y.is_f64() => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            if (x - y).abs() <= 1e-9 * y.abs().max(1.0) {
                Ok(())
            } else {
                Err(format!("{path}: {x} vs {y}"))
            }
        }
        (Value::Object(x), Value::Object(y)) => {
            if x.keys().ne(y.keys()) {
                return Err(format!(
                    "{path}: keys {:?} vs {:?}",
                    x.keys().collect::<Vec<_>>(),
                    y.keys().collect::<Vec<_>>()
                ));
            }
            x.iter()
                .try_for_each(|(k, v)| same(v, &y[k], &format!("{path}.{k}")))
        }
        _ if a == b => Ok(()),
        _ => Err(format!("{path}: {a} vs {b}")),
    }
}

#[test]
fn the_replayed_session_gives_the_golden_events() {
    let root = common::repo();
    let got = common::motif_json_lines(&[
        "segment",
        "--model",
        "models/default.motif",
        "--json",
        "replay/sessions/walk-run-dash-walk.bvh.gz",
    ]);
    let golden =
        std::fs::read_to_string(root.join("replay/sessions/walk-run-dash-walk.events.jsonl"))
            .unwrap();
    let want: Vec<Value> = golden
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(got.len(), want.len(), "event count");
    assert!(want.iter().filter(|e| e["event"] == "segment").count() >= 3);
    for (i, (g, w)) in got.iter().zip(&want).enumerate() {
        if let Err(difference) = same(g, w, &format!("event {i}")) {
            panic!("{difference}");
        }
    }
}

/// The thesis's exhaustive search (`--method exhaustive`) finds the same actions in the session
/// as the online stage, each within a few frames of the joins.
#[test]
fn the_exhaustive_method_finds_the_same_actions_in_the_session() {
    let segments = common::motif_json_lines(&[
        "segment",
        "--model",
        "models/default.motif",
        "--method",
        "exhaustive",
        "--json",
        "replay/sessions/walk-run-dash-walk.bvh.gz",
    ]);
    let actions: Vec<&str> = segments
        .iter()
        .map(|s| s["action"].as_str().unwrap())
        .collect();
    assert_eq!(actions, ["walk", "run", "walk"]);
    // The pieces are walk 0–214, run 221–315, dash 322–341, walk 348–562 (six transition
    // frames between pieces; `replay/README.md`). The dash is shorter than any training run.
    let span = |s: &serde_json::Value| {
        (
            s["start_frame"].as_i64().unwrap(),
            s["end_frame"].as_i64().unwrap(),
        )
    };
    for (segment, (start, end)) in segments.iter().zip([(0, 214), (221, 315), (348, 562)]) {
        let (s, e) = span(segment);
        assert!(
            (s - start).abs() <= 2 && (e - end).abs() <= 2,
            "{s}–{e} vs {start}–{end}"
        );
    }
}
