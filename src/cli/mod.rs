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
    /// The defaults with these settings applied; an error for a value out of range.
    pub fn config(&self) -> anyhow::Result<motif::segment::SegmenterConfig> {
        let mut c = motif::segment::SegmenterConfig::default();
        let check = |name: &str, v: f64, ok: bool| -> anyhow::Result<f64> {
            if ok && v.is_finite() {
                Ok(v)
            } else {
                Err(Reported(format!("--{name} {v} is out of range")).into())
            }
        };
        if let Some(v) = self.enter_log_prob {
            c.enter_log_prob = check("enter-log-prob", v, v < 0.0)?;
        }
        if let Some(v) = self.exit_log_prob {
            c.exit_log_prob = check("exit-log-prob", v, v < 0.0)?;
        }
        if let Some(v) = self.decision_delay {
            c.decision_delay_s = check("decision-delay", v, v >= 0.0)?;
        }
        if self.action_paths_only {
            c.style_paths = false;
        }
        if let Some(v) = self.switch_after {
            c.switch_after_s = check("switch-after", v, v >= 0.0)?;
        }
        if let Some(v) = self.switch_log_prob {
            c.switch_log_prob = check("switch-log-prob", v, v < 0.0)?;
        }
        Ok(c)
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
