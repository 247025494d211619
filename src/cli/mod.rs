//! The command-line verbs. Each module holds one verb's arguments and its `run`.

mod choices;
pub mod demo;
pub mod engine;
pub mod eval;
pub mod features;
pub mod inspect;
mod model_input;
pub mod models;
pub mod plot;
mod report;
pub mod restyle;
pub mod segment;

use std::path::PathBuf;

use clap::Args;

use motif::config;
use motif::dataset::labels::{LabelSchemes, LabelsConfig};
use motif::skeleton::canonical::{CanonicalMaps, CanonicalMapsConfig};

/// Segmenter settings a user may change (defaults: [`motif::segment::SegmenterConfig`]).
#[derive(Args, Clone, Copy)]
pub struct SegmenterArgs {
    /// ln probability per frame of entering an action from the background [default: -40].
    #[arg(long, value_name = "LN_P", allow_hyphen_values = true)]
    enter_log_prob: Option<f64>,
    /// ln probability per frame of leaving an action for the background [default: -150].
    #[arg(long, value_name = "LN_P", allow_hyphen_values = true)]
    exit_log_prob: Option<f64>,
    /// Seconds back in the background before a segment is decided [default: 0.3].
    #[arg(long, value_name = "S")]
    decision_delay: Option<f64>,
    /// Decode with one path per action model only, without the style paths beside them.
    #[arg(long)]
    action_paths_only: bool,
    /// ln probability per frame of moving between an action's paths (its own model and its
    /// style models) without ending the segment [default: -200].
    #[arg(long, value_name = "LN_P", allow_hyphen_values = true)]
    switch_log_prob: Option<f64>,
    /// Seconds a segment must have lasted in its action's model before it may move to a style
    /// path [default: 0.3].
    #[arg(long, value_name = "S")]
    switch_after: Option<f64>,
}

impl SegmenterArgs {
    /// The defaults with these settings applied; an error for a value out of range (the
    /// segmenter's own rules, [`motif::segment::SegmenterConfig::problems`]).
    pub fn config(&self) -> anyhow::Result<motif::segment::SegmenterConfig> {
        let mut c = motif::segment::SegmenterConfig::default();
        c.enter_log_prob = self.enter_log_prob.unwrap_or(c.enter_log_prob);
        c.exit_log_prob = self.exit_log_prob.unwrap_or(c.exit_log_prob);
        c.decision_delay_s = self.decision_delay.unwrap_or(c.decision_delay_s);
        c.style_paths = c.style_paths && !self.action_paths_only;
        c.switch_after_s = self.switch_after.unwrap_or(c.switch_after_s);
        c.switch_log_prob = self.switch_log_prob.unwrap_or(c.switch_log_prob);
        match c.problems().as_slice() {
            [] => Ok(c),
            problems => Err(Reported(format!("segmenter: {}", problems.join("; "))).into()),
        }
    }
}

/// Files that extend the built-in skeleton maps and label schemes.
#[derive(Args)]
pub struct ConfigArgs {
    /// Extra canonical joint maps (TOML like config/skeletons.toml), tried before the built-in.
    #[arg(long, value_name = "FILE")]
    skeletons: Option<PathBuf>,
    /// Extra label schemes / style map (TOML like config/labels.toml), tried before the built-in.
    #[arg(long, value_name = "FILE")]
    labels: Option<PathBuf>,
}

impl ConfigArgs {
    /// The canonical maps: the user's file (if any) before the built-in ones.
    pub fn maps(&self) -> anyhow::Result<CanonicalMaps> {
        Ok(match &self.skeletons {
            Some(path) => config::read_toml::<CanonicalMapsConfig>(path)?
                .before_builtin()
                .build(&path.display().to_string())?,
            None => CanonicalMaps::builtin(),
        })
    }

    /// The label schemes: the user's file (if any) before the built-in ones.
    pub fn schemes(&self) -> anyhow::Result<LabelSchemes> {
        Ok(match &self.labels {
            Some(path) => config::read_toml::<LabelsConfig>(path)?
                .before_builtin()
                .build(&path.display().to_string())?,
            None => LabelSchemes::builtin(),
        })
    }
}

/// A failure that has already been reported to the user on stderr (exit status 2).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct Reported(pub String);
