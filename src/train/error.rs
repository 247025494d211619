//! Why training failed.

use crate::dataset;

/// Why training failed.
#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    /// A data folder could not be listed.
    #[error(transparent)]
    Scan(#[from] dataset::ScanError),
    /// A cuts file could not be read.
    #[error(transparent)]
    Cuts(#[from] dataset::cuts::CutsError),
    /// A clip could not be read or preprocessed.
    #[error("{path}: {message}")]
    Clip {
        /// The clip.
        path: String,
        /// What went wrong.
        message: String,
    },
    /// Cross-validation found no fold that holds out clips and trains on others.
    #[error(
        "no fold both holds out clips and trains on others (with folds by take, each (action, \
         style) cell needs two clips or more)"
    )]
    NoFolds,
    /// The style part's config could not be read.
    #[error("styles.config: {0}")]
    StylePart(#[from] crate::config::ConfigError),
    /// A class has no training clips.
    #[error("no training clips for {0}")]
    Empty(String),
    /// `model.action_joints` selects none of the features' joints.
    #[error("model.action_joints {0} selects none of the features' joints")]
    NoActionColumns(String),
    /// `model.action_joints` with an emission that covers every column at once (a codebook).
    #[error(
        "model.action_joints needs gaussian or bins emissions (a codebook symbol covers every column)"
    )]
    ActionColumnsEmission,
    /// A trained model could not be extended, or Baum-Welch refused its settings or data.
    #[error(transparent)]
    Model(#[from] crate::model::hmm::HmmError),
    /// A part's settings that cannot be fitted with (each `fit` checks its own before any
    /// work), every problem listed.
    #[error("{part}: {}", .problems.join("; "))]
    Params {
        /// `model`, `knn`, `forest` or `restyle`.
        part: &'static str,
        /// What is wrong.
        problems: Vec<String>,
    },
}

/// `Ok` when `problems` is empty, else the part's [`TrainError::Params`].
pub(super) fn checked(part: &'static str, problems: Vec<String>) -> Result<(), TrainError> {
    if problems.is_empty() {
        Ok(())
    } else {
        Err(TrainError::Params { part, problems })
    }
}
