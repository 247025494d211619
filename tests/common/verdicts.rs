//! `motif eval classify --json` from the integration tests: one method's report, and its
//! verdicts counted by true action.

use std::collections::BTreeMap;

use serde_json::Value;

/// (right, total) by true action in one report's `verdicts`.
pub fn per_action(report: &Value) -> BTreeMap<String, (usize, usize)> {
    let mut out: BTreeMap<String, (usize, usize)> = BTreeMap::new();
    for v in report["verdicts"].as_array().unwrap() {
        let e = out
            .entry(v["action"].as_str().unwrap().to_string())
            .or_default();
        e.1 += 1;
        e.0 += usize::from(v["action"] == v["predicted_action"]);
    }
    out
}

/// The `hmm-joint` report of `motif eval classify --model model --data data` with `extra`.
pub fn joint_report(model: &str, data: &str, extra: &[&str]) -> Value {
    let mut args = vec![
        "eval",
        "classify",
        "--model",
        model,
        "--data",
        data,
        "--method",
        "hmm-joint",
        "--json",
    ];
    args.extend(extra);
    let out = super::motif_stdout(&args);
    let value: Value = serde_json::from_slice(&out).unwrap();
    match value {
        Value::Array(mut reports) => reports.remove(0),
        report => report,
    }
}
