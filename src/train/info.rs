//! What the model file says about its training: the settings, the files, and the lengths of
//! each action's training samples.

use std::collections::BTreeMap;

use super::config::TrainConfig;
use super::data::TrainingSet;
use super::hmms::Sequence;
use crate::dataset::selection::Selected;
use crate::recognizer::ModelInfo;

/// Seconds each optional part took, and what it says of itself.
pub(super) struct Parts {
    pub narrow_seen: Option<usize>,
    pub jitter: bool,
    pub knn_seconds: f64,
    pub forest_seconds: f64,
    pub restyle_seconds: f64,
    pub restyle_deltas: usize,
}

fn file_names(list: &[Selected]) -> Vec<String> {
    let mut v: Vec<String> = list.iter().map(Selected::name).collect();
    v.sort();
    v
}

/// The settings, as the model file lists them.
fn settings(config: &TrainConfig, columns: usize, parts: &Parts) -> BTreeMap<String, String> {
    let (m, pre) = (&config.model, &config.preprocess);
    let or_none = |v: Option<String>| v.unwrap_or_else(|| "none".into());
    [
        ("states", m.states.to_string()),
        ("iterations", m.iterations.to_string()),
        ("tolerance", or_none(m.tolerance.map(|t| t.to_string()))),
        ("topology", format!("{:?}", m.topology)),
        ("emission", format!("{:?}", m.emission)),
        (
            "background outlier state",
            or_none(
                m.outlier
                    .map(|o| format!("spread {} × the data's std, enter {}", o.spread, o.enter)),
            ),
        ),
        (
            "action joints",
            match (&m.action_joints, parts.narrow_seen) {
                (Some(j), Some(seen)) => format!("{j:?} ({seen} of {columns} columns)"),
                _ => "every column".into(),
            },
        ),
        (
            "jitter",
            match (m.jitter, parts.jitter) {
                (Some(j), true) => format!(
                    "{j} deg or cm a frame at {} fps, added to every Gaussian state's variance",
                    pre.fps
                ),
                _ => "none".into(),
            },
        ),
        ("holdout", config.data.holdout.to_string()),
        (
            "knn",
            or_none(
                config
                    .knn
                    .as_ref()
                    .map(|k| format!("{k:?}; references built in {:.1} s", parts.knn_seconds)),
            ),
        ),
        (
            "forest",
            or_none(
                config
                    .forest
                    .as_ref()
                    .map(|f| format!("{f:?}; trained in {:.1} s", parts.forest_seconds)),
            ),
        ),
        ("seed", config.data.seed.to_string()),
        (
            "restyle",
            or_none(config.restyle.as_ref().map(|r| {
                format!(
                    "{} style differences{}, built in {:.1} s",
                    parts.restyle_deltas,
                    if r.forest {
                        " and the transfer networks"
                    } else {
                        ""
                    },
                    parts.restyle_seconds
                )
            })),
        ),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect()
}

/// The model file's `info`.
pub(super) fn model_info(
    config: &TrainConfig,
    set: &TrainingSet,
    sequences: &[Sequence],
    dim: usize,
    parts: &Parts,
) -> ModelInfo {
    ModelInfo {
        name: config.name.clone(),
        description: config.description.clone(),
        trained_at: humantime::format_rfc3339_seconds(std::time::SystemTime::now()).to_string(),
        action_map: config.action_map(),
        training_files: file_names(&set.train),
        validation_files: file_names(&set.hold),
        cuts: set.cuts.clone(),
        sample_frames: config
            .classes
            .actions
            .keys()
            .filter_map(|action| {
                let lengths: Vec<usize> = sequences
                    .iter()
                    .filter(|(a, _, _)| a == action)
                    .map(|(_, _, s)| s.len() / dim.max(1))
                    .collect();
                let (min, max) = (lengths.iter().min()?, lengths.iter().max()?);
                Some((
                    action.clone(),
                    [*min, lengths.iter().sum::<usize>() / lengths.len(), *max],
                ))
            })
            .collect(),
        distractors: config.classes.distractors.clone(),
        validation_distractors: file_names(&set.distractor_hold),
        settings: settings(config, set.columns, parts),
    }
}
