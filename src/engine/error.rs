//! Why the engine cannot start, and loading the files it needs before it does.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::config::EngineConfig;
use crate::clip::Clip;
use crate::recognizer::Recognizer;
use crate::skeleton::Skeleton;

/// Why the engine cannot start.
#[derive(Debug, thiserror::Error)]
pub enum EngineError {
    /// A model file could not be loaded.
    #[error("{path}: {message}")]
    Model {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// A skeleton file could not be read.
    #[error("{path}: {message}")]
    Skeleton {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// A socket cannot be bound.
    #[error("{what}: {message}")]
    Bind {
        /// The config key and its address.
        what: String,
        /// What went wrong.
        message: String,
    },
    /// A sink cannot be started.
    #[error("{0}")]
    Sink(String),
    /// A performer's recording cannot be started.
    #[error("recording performer {performer}: {message}")]
    Record {
        /// The performer.
        performer: String,
        /// What went wrong.
        message: String,
    },
    /// A performer's pipeline cannot run its model on its skeleton.
    #[error("performer {performer}: {message}")]
    Pipeline {
        /// The performer.
        performer: String,
        /// What went wrong.
        message: String,
    },
}

fn load_model(path: &Path) -> Result<Arc<Recognizer>, EngineError> {
    Recognizer::load(path)
        .map(Arc::new)
        .map_err(|e| EngineError::Model {
            path: path.to_path_buf(),
            message: e.to_string(),
        })
}

fn load_skeleton(path: &Path) -> Result<Skeleton, EngineError> {
    Clip::read(path)
        .map(|c| c.skeleton)
        .map_err(|e| EngineError::Skeleton {
            path: path.to_path_buf(),
            message: e.to_string(),
        })
}

/// The models and the skeletons every model and performer of `config` names (each file once).
pub(super) type Files = (
    HashMap<PathBuf, Arc<Recognizer>>,
    HashMap<PathBuf, Skeleton>,
);

/// Loads every model and skeleton the config names, so a bad file fails at start-up.
pub(super) fn load_files(config: &EngineConfig) -> Result<Files, EngineError> {
    let mut models = HashMap::new();
    let mut skeletons = HashMap::new();
    let d = &config.defaults;
    for path in
        std::iter::once(&d.model).chain(config.performers.iter().filter_map(|p| p.model.as_ref()))
    {
        if !models.contains_key(path) {
            models.insert(path.clone(), load_model(path)?);
        }
    }
    for path in std::iter::once(&d.skeleton)
        .chain(config.performers.iter().filter_map(|p| p.skeleton.as_ref()))
    {
        if !skeletons.contains_key(path) {
            skeletons.insert(path.clone(), load_skeleton(path)?);
        }
    }
    Ok((models, skeletons))
}
