//! The command-line verbs. Each module holds one verb's arguments and its `run`.

pub mod features;
pub mod inspect;
pub mod models;
pub mod segment;

use std::path::PathBuf;

use clap::Args;

use motif::config;
use motif::dataset::labels::{LabelSchemes, LabelsConfig};
use motif::skeleton::canonical::{CanonicalMaps, CanonicalMapsConfig};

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
