//! Each part's `fit` checks its own settings before any work: with no clips at all, each of
//! these fits would otherwise succeed with an empty part, so the error shows the check ran
//! first. Every problem is listed, not only the first.

use super::error::TrainError;
use super::{forest, hmms, knn, restyle};
use crate::model::forest::ForestConfig;
use crate::skeleton::canonical::CanonicalMaps;

/// The part and the number of problems of a [`TrainError::Params`].
fn params<T: std::fmt::Debug>(result: Result<T, TrainError>) -> (&'static str, Vec<String>) {
    match result {
        Err(TrainError::Params { part, problems }) => (part, problems),
        other => panic!("expected a settings error, got {other:?}"),
    }
}

#[test]
fn knn_fit_refuses_its_settings_before_any_work() {
    let config: knn::KnnConfig =
        serde_json::from_str(r#"{"band": 0.0, "per_cell": 20000}"#).unwrap();
    let (part, problems) = params(knn::fit(&config, &[], &[], &[]));
    assert_eq!((part, problems.len()), ("knn", 2), "{problems:?}");
    assert!(problems[0].contains("knn.band"), "{problems:?}");
    let fine: knn::KnnConfig = serde_json::from_str("{}").unwrap();
    assert!(knn::fit(&fine, &[], &[], &[]).is_ok());
}

#[test]
fn forest_fit_refuses_its_settings_before_any_work() {
    let default = ForestConfig::default();
    let config = ForestConfig {
        hidden: vec![0; default.hidden.len()],
        epochs: 0,
        ..default
    };
    let (part, problems) = params(forest::fit(&config, &[], 3, (vec![], vec![]), &|_, _| {}));
    assert_eq!((part, problems.len()), ("forest", 2), "{problems:?}");
}

#[test]
fn restyle_fit_refuses_its_settings_and_the_transfer_networks_before_any_work() {
    let maps = CanonicalMaps::builtin();
    let config: restyle::RestyleConfig =
        serde_json::from_str(r#"{"bins": 4, "dtw_band": 2.0}"#).unwrap();
    let forest = ForestConfig::default();
    let (part, problems) = params(restyle::fit(&config, &forest, &[], &maps, &|_, _| {}));
    assert_eq!((part, problems.len()), ("restyle", 2), "{problems:?}");
    // With `forest = true` the transfer networks' settings are checked too.
    let config: restyle::RestyleConfig = serde_json::from_str(r#"{"forest": true}"#).unwrap();
    let bad = ForestConfig {
        epochs: 0,
        ..ForestConfig::default()
    };
    let (part, _) = params(restyle::fit(&config, &bad, &[], &maps, &|_, _| {}));
    assert_eq!(part, "forest");
    assert!(restyle::fit(&config, &forest, &[], &maps, &|_, _| {}).is_ok());
}

#[test]
fn hmm_fit_refuses_its_model_settings() {
    let text =
        "states = 0\niterations = 0\nemission = { type = \"gaussian\", variance_floor = 1e-2 }";
    let model: super::config::ModelConfig = toml::from_str(text).unwrap();
    let (part, problems) = params(hmms::Fit::new(&model, 3, 0, None).map(|_| ()));
    assert_eq!((part, problems.len()), ("model", 2), "{problems:?}");
}
