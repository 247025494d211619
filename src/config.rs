//! Loading configuration files: TOML → a `*Config` type → `validate()` → a runtime type.
//!
//! Every config type in motif denies unknown keys, and its `validate()` collects *every*
//! problem before anything runs, so a user fixes a file in one pass. This module holds the
//! error type they share and the TOML entry point.

use serde::de::DeserializeOwned;

/// A configuration file that could not be used.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("{origin}: {source}")]
    Io {
        /// The file's path.
        origin: String,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The text is not valid TOML for this config type (includes unknown keys).
    #[error("{origin}: {message}")]
    Syntax {
        /// Where the text came from (a path, or `built-in skeletons.toml`).
        origin: String,
        /// The TOML error, with its line and column.
        message: String,
    },
    /// The file parsed, but its values are not usable; every problem found is listed.
    #[error("{origin}: {}", problems.join("; "))]
    Invalid {
        /// Where the text came from.
        origin: String,
        /// One line per problem.
        problems: Vec<String>,
    },
}

/// Parses TOML text into a config type; `origin` names the text in errors.
pub fn from_toml<T: DeserializeOwned>(text: &str, origin: &str) -> Result<T, ConfigError> {
    toml::from_str(text).map_err(|e| ConfigError::Syntax {
        origin: origin.to_string(),
        message: e.to_string().trim_end().replace('\n', " "),
    })
}

/// Reads and parses a TOML file.
pub fn read_toml<T: DeserializeOwned>(path: &std::path::Path) -> Result<T, ConfigError> {
    let origin = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Io {
        origin: origin.clone(),
        source,
    })?;
    from_toml(&text, &origin)
}

/// Turns a list of problems into `Ok(())` or [`ConfigError::Invalid`].
pub fn problems_to_result(origin: &str, problems: Vec<String>) -> Result<(), ConfigError> {
    if problems.is_empty() {
        Ok(())
    } else {
        Err(ConfigError::Invalid {
            origin: origin.to_string(),
            problems,
        })
    }
}
