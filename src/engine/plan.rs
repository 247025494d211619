//! What each performer runs, built once from the config when the engine starts: its model,
//! skeleton and joint maps (or the marker skeleton and maps of a `markers` list), its rate and
//! its segmenter settings. A performer the config declares has its own plan; any other takes
//! the defaults'. Nothing of the config is looked up again when a performer arrives.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

use super::config::{EngineConfig, PerformerConfig, Rate};
use super::error::EngineError;
use super::markers;
use crate::recognizer::Recognizer;
use crate::segment::SegmenterConfig;
use crate::skeleton::Skeleton;
use crate::skeleton::canonical::CanonicalMaps;

/// One performer's parts.
#[derive(Clone)]
pub(super) struct Plan {
    pub model: Arc<Recognizer>,
    pub skeleton: Skeleton,
    /// How its joints are found.
    pub maps: CanonicalMaps,
    /// Whether it sends marker positions (a `markers` list) rather than joint channels.
    pub markers: bool,
    pub rate: Rate,
    pub segmenter: SegmenterConfig,
}

/// Every declared performer's plan, and the defaults' for the others.
pub(super) struct Plans {
    defaults: Plan,
    declared: HashMap<String, Plan>,
}

impl Plans {
    /// The plans of `config`, from its loaded `models` and `skeletons` (by path), the built-in
    /// joint `maps` and the engine's segmenter settings.
    pub fn build(
        config: &EngineConfig,
        models: &HashMap<PathBuf, Arc<Recognizer>>,
        skeletons: &HashMap<PathBuf, Skeleton>,
        maps: &CanonicalMaps,
        segmenter: SegmenterConfig,
    ) -> Result<Plans, EngineError> {
        let parts = Parts {
            config,
            models,
            skeletons,
            maps,
            segmenter,
        };
        let defaults = parts.plan(None)?;
        let declared = config
            .performers
            .iter()
            .map(|p| Ok((p.name.clone(), parts.plan(Some(p))?)))
            .collect::<Result<_, EngineError>>()?;
        Ok(Plans { defaults, declared })
    }

    /// The plan of the performer called `name`.
    pub fn of(&self, name: &str) -> &Plan {
        self.declared.get(name).unwrap_or(&self.defaults)
    }

    /// Whether the config declares a performer called `name`.
    pub fn declares(&self, name: &str) -> bool {
        self.declared.contains_key(name)
    }
}

/// What plans are built from.
struct Parts<'a> {
    config: &'a EngineConfig,
    models: &'a HashMap<PathBuf, Arc<Recognizer>>,
    skeletons: &'a HashMap<PathBuf, Skeleton>,
    maps: &'a CanonicalMaps,
    segmenter: SegmenterConfig,
}

impl Parts<'_> {
    /// The plan of `entry`, or the defaults' (`None`).
    fn plan(&self, entry: Option<&PerformerConfig>) -> Result<Plan, EngineError> {
        let d = &self.config.defaults;
        let name = entry.map_or("(defaults)", |p| p.name.as_str());
        let failed = |message: String| EngineError::Pipeline {
            performer: name.to_string(),
            message,
        };
        let model_path = entry.and_then(|p| p.model.as_ref()).unwrap_or(&d.model);
        let model = self
            .models
            .get(model_path)
            .ok_or_else(|| failed(format!("{} was not loaded", model_path.display())))?
            .clone();
        let (skeleton, maps, markers) = match entry.and_then(|p| p.markers.as_ref()) {
            Some(m) => {
                let up = entry.map(|p| p.up).unwrap_or_default();
                let maps = markers::maps(m, up).map_err(|e| failed(e.to_string()))?;
                (markers::skeleton(m).map_err(failed)?, maps, true)
            }
            None => {
                let path = entry
                    .and_then(|p| p.skeleton.as_ref())
                    .unwrap_or(&d.skeleton);
                let skeleton = self
                    .skeletons
                    .get(path)
                    .ok_or_else(|| failed(format!("{} was not loaded", path.display())))?;
                (skeleton.clone(), self.maps.clone(), false)
            }
        };
        Ok(Plan {
            model,
            skeleton,
            maps,
            markers,
            rate: entry.and_then(|p| p.fps).unwrap_or(d.fps),
            segmenter: SegmenterConfig {
                likelihood_every: entry
                    .and_then(|p| p.likelihoods_every)
                    .unwrap_or(self.segmenter.likelihood_every),
                ..self.segmenter
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A declared performer gets its own rate, likelihood rate and marker body; anyone else the
    /// defaults, and both share the one loaded model.
    #[test]
    fn declared_performers_get_their_entries_and_others_the_defaults() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("engine.toml");
        std::fs::write(
            &path,
            format!(
                "[osc]\nbind = \"127.0.0.1:0\"\n[defaults]\nmodel = {:?}\nskeleton = {:?}\nfps = 120\n\
                 [output]\nlikelihoods_every = 5\n\
                 [[performers]]\nname = \"ada\"\nfps = 60\nlikelihoods_every = 2\n\
                 [[performers]]\nname = \"dots\"\nmodel = {:?}\nmarkers = [\"hips\", \"left_upper_leg\", \"left_lower_leg\", \"left_foot\", \"right_upper_leg\", \"right_lower_leg\", \"right_foot\"]\n",
                root.join("models/default.motif"),
                root.join("replay/bandai/dataset-2_walk_masculine_002.bvh.gz"),
                root.join("models/markers.motif"),
            ),
        )
        .unwrap();
        let config = EngineConfig::load(&path).unwrap();
        let (models, skeletons) = super::super::error::load_files(&config).unwrap();
        let segmenter = SegmenterConfig {
            likelihood_every: config.output.likelihoods_every,
            ..config.segmenter
        };
        let maps = CanonicalMaps::builtin();
        let plans = Plans::build(&config, &models, &skeletons, &maps, segmenter).unwrap();
        let (ada, dots, other) = (plans.of("ada"), plans.of("dots"), plans.of("someone"));
        assert_eq!(
            (ada.rate, ada.segmenter.likelihood_every),
            (Rate::Fixed(60.0), 2)
        );
        assert_eq!(
            (other.rate, other.segmenter.likelihood_every),
            (Rate::Fixed(120.0), 5)
        );
        assert!(Arc::ptr_eq(&ada.model, &other.model));
        assert!(!other.markers && other.skeleton.same_layout(&ada.skeleton));
        assert!(dots.markers && !Arc::ptr_eq(&dots.model, &other.model));
        assert!(!dots.skeleton.same_layout(&other.skeleton));
    }
}
