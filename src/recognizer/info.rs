//! What a model file says about how it was made ([`ModelInfo`]).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// What the model file says about how it was made.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct ModelInfo {
    /// The training config's name.
    pub name: String,
    /// What the model is for.
    #[serde(default)]
    pub description: String,
    /// When it was trained (UTC, RFC 3339).
    #[serde(default)]
    pub trained_at: String,
    /// Raw action name (as labels give it) → action class (`dash` → `run`).
    pub action_map: BTreeMap<String, String>,
    /// The training clips' file names.
    #[serde(default)]
    pub training_files: Vec<String>,
    /// The clips held out for validation.
    #[serde(default)]
    pub validation_files: Vec<String>,
    /// The config's cuts ([`crate::dataset::cuts`]): the files above named `…@start-end`.
    #[serde(default, skip_serializing_if = "crate::dataset::cuts::Cuts::is_empty")]
    pub cuts: crate::dataset::cuts::Cuts,
    /// Raw action names of the distractors the background model saw.
    #[serde(default)]
    pub distractors: Vec<String>,
    /// Distractor clips held out for validation.
    #[serde(default)]
    pub validation_distractors: Vec<String>,
    /// Per action class: the shortest, mean and longest training sample, in observation
    /// frames at the model rate (segmentation's window limits).
    #[serde(default)]
    pub sample_frames: BTreeMap<String, [usize; 3]>,
    /// HMM settings, for `motif model show`.
    #[serde(default)]
    pub settings: BTreeMap<String, String>,
}
