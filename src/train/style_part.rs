//! Training a style part (`[styles]` in a training config; [`mod@crate::recognizer::part`]).
//!
//! ```toml
//! [styles]
//! config = "config/train/default.toml"
//! ```
//!
//! The named config's classes' styles, preprocessing, HMM settings and other classifiers
//! (`[knn]`, `[forest]`, `[restyle]`) train the part; its `[data]` and distractors are not
//! used: the part trains on this config's training clips (after its hold-out or fold) that
//! carry one of the part's styles, so the part never sees a clip the model holds out. This
//! config then trains no style models of its own.

use super::config::{StylesConfig, TrainConfig};
use super::error::TrainError;
use crate::config::ConfigError;
use crate::dataset::labels::LabelSchemes;
use crate::dataset::selection::Selected;
use crate::recognizer::Recognizer;
use crate::skeleton::canonical::CanonicalMaps;

impl StylesConfig {
    /// Reads the part's config (`origin`: the config that names it, for the error).
    pub(super) fn read_part(&mut self, origin: &str) -> Result<(), ConfigError> {
        let part = TrainConfig::read(&self.config).map_err(|e| ConfigError::Invalid {
            origin: origin.to_string(),
            problems: vec![format!("styles.config: {e}")],
        })?;
        self.part = Some(Box::new(part));
        Ok(())
    }

    /// What is wrong with the part for the model `owner`.
    pub(super) fn problems(&self, owner: &TrainConfig) -> Vec<String> {
        let Some(part) = &self.part else {
            return vec!["styles.config has not been read".into()];
        };
        let mut problems = Vec::new();
        if part.styles.is_some() {
            problems.push("styles.config has a [styles] part of its own".into());
        }
        let (mine, its) = (&owner.preprocess, &part.preprocess);
        if mine.fps != its.fps || mine.filter != its.filter || mine.zero_phase != its.zero_phase {
            problems.push(
                "styles.config's preprocess.fps, filter and zero_phase must be this config's (a \
                 stream is filtered once, and both parts' features come from the same frames)"
                    .into(),
            );
        }
        if part.classes.styles.is_empty() {
            problems.push("styles.config lists no classes.styles".into());
        }
        if let Some(unknown) = part
            .classes
            .styles
            .iter()
            .find(|s| !owner.classes.styles.contains(s))
        {
            problems.push(format!(
                "styles.config's style {unknown} is not in this config's classes.styles, so no \
                 clip of it is selected"
            ));
        }
        problems
    }
}

/// The style part of `config`, trained on the clips of `train` in the part's styles, with its
/// models' summaries (named `part:walk/tired`); `None` when the config has no `[styles]`.
pub(super) fn train(
    config: &TrainConfig,
    train: &[Selected],
    maps: &CanonicalMaps,
    schemes: &LabelSchemes,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Option<(Recognizer, Vec<super::ModelSummary>)>, TrainError> {
    let Some(styles) = &config.styles else {
        return Ok(None);
    };
    let mut part = match &styles.part {
        Some(part) => (**part).clone(),
        None => TrainConfig::read(&styles.config)?,
    };
    let clips: Vec<Selected> = train
        .iter()
        .filter(|s| part.classes.styles.contains(&s.style))
        .cloned()
        .collect();
    // The part names styles of this config's actions (those with clips in its styles).
    part.classes.actions = config.classes.actions.clone();
    part.classes
        .actions
        .retain(|action, _| clips.iter().any(|s| &s.action == action));
    part.classes.distractors.clear();
    part.data.given = Some(clips);
    let (recognizer, mut summaries) = super::train(&part, maps, schemes, progress)?;
    for s in &mut summaries {
        s.name = format!("part:{}", s.name);
    }
    Ok(Some((recognizer, summaries)))
}

#[cfg(test)]
mod tests {
    use super::*;

    const CONFIG: &str = r#"
name = "NAME"
[data]
folders = ["data"]
[classes]
styles = ["tired", "energetic"]
[classes.actions]
walk = ["walk"]
[preprocess]
fps = 30
[model]
states = 2
iterations = 2
emission = { type = "gaussian", variance_floor = 0.01 }
"#;

    /// Reads the model config `model` with `[styles]` naming the part config `part`.
    fn read(model: &str, part: &str) -> Result<TrainConfig, ConfigError> {
        let dir = tempfile::tempdir().unwrap();
        let part_path = dir.path().join("part.toml");
        std::fs::write(&part_path, part).unwrap();
        let model = format!(
            "{model}\n[styles]\nconfig = {:?}\n",
            part_path.to_str().unwrap()
        );
        let path = dir.path().join("model.toml");
        std::fs::write(&path, model).unwrap();
        TrainConfig::read(&path)
    }

    #[test]
    fn a_part_is_read_with_its_model_and_checked_against_it() {
        let config = read(CONFIG, &CONFIG.replace("NAME", "part")).unwrap();
        let part = config.styles.unwrap().part.unwrap();
        assert_eq!(part.name, "part");
        let say = |model: &str, part: &str| read(model, part).unwrap_err().to_string();
        let other_rate = CONFIG.replace("fps = 30", "fps = 60");
        assert!(say(CONFIG, &other_rate).contains("must be this config's"));
        let unknown = CONFIG.replace("\"energetic\"]", "\"proud\"]");
        assert!(say(CONFIG, &unknown).contains("style proud is not in this config's"));
        let nested = format!("{CONFIG}\n[styles]\nconfig = \"elsewhere.toml\"\n");
        assert!(say(CONFIG, &nested).contains("styles.config"));
        assert!(say(CONFIG, "name = 1").contains("styles.config"));
    }
}
