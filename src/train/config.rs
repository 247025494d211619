//! The training config (`config/train/*.toml`): data, classes, preprocessing, HMM settings.

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::config::{self, ConfigError};
use crate::recognizer::PreprocessConfig;
use crate::transforms::features::JointSelection;

/// Where the labelled clips are and how many to hold out.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DataConfig {
    /// Folders scanned recursively for `.bvh` / `.bvh.gz` (relative paths: from the current
    /// directory).
    pub folders: Vec<PathBuf>,
    /// Cuts files (CSV, [`crate::dataset::cuts`]): labelled spans of longer takes, each used
    /// as a clip of its own (relative paths: from the current directory).
    #[serde(default)]
    pub cuts: Vec<PathBuf>,
    /// Files never used, by name (no folders; `.gz` optional): takes known to be broken, such
    /// as CMU's iClone takes whose hips travel further than their steps reach.
    #[serde(default)]
    pub exclude: Vec<String>,
    /// Fraction of the takes of every (action, style) cell held out for validation (0 ≤ f < 1).
    #[serde(default)]
    pub holdout: f64,
    /// Seed of the hold-out draw.
    #[serde(default = "one")]
    pub seed: u64,
    /// A cross-validation fold to hold out instead of `holdout` (set by `motif eval classify
    /// --train`, never read from a file).
    #[serde(skip)]
    pub fold: Option<crate::dataset::selection::Holdout>,
    /// The clips to train on instead of any selection, hold-out or distractors (a style part
    /// trains on its model's training clips; never read from a file).
    #[serde(skip)]
    pub given: Option<Vec<crate::dataset::selection::Selected>>,
}

fn one() -> u64 {
    1
}

/// The classes to train.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClassesConfig {
    /// Action class → the raw action names that belong to it (`run = ["run", "dash"]`).
    pub actions: BTreeMap<String, Vec<String>>,
    /// Styles (after the label scheme's style map) that get a style model under each action.
    pub styles: Vec<String>,
    /// Raw action names that are not trained classes but other motion (waves, punches, …).
    /// With any listed, a background model is trained on all motion: the trained classes'
    /// clips and these, in any style. Live segmentation scores actions against it.
    #[serde(default)]
    pub distractors: Vec<String>,
}

/// State-transition structure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Topology {
    /// Any state to any state.
    #[default]
    Ergodic,
    /// Each state to itself or the next only.
    LeftRight,
}

/// What the HMM states emit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum EmissionConfig {
    /// Diagonal Gaussian over standardised features.
    Gaussian {
        /// Smallest variance (standardised units).
        #[serde(default = "floor")]
        variance_floor: f64,
    },
    /// One categorical over a k-means codebook of standardised feature rows.
    Codebook {
        /// Codebook size.
        symbols: usize,
        /// Added to every emission count.
        #[serde(default = "pseudo")]
        pseudo_count: f64,
    },
    /// The thesis: per-dimension categoricals over fixed bins of `step` (deg/s, cm/s).
    Bins {
        /// Bin width.
        step: f64,
        /// Bins are clamped to ±max_bin.
        max_bin: i32,
        /// Added to every emission count.
        #[serde(default = "pseudo")]
        pseudo_count: f64,
    },
}

fn floor() -> f64 {
    1e-3
}

fn pseudo() -> f64 {
    0.1
}

/// HMM settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelConfig {
    /// Hidden states per model (thesis: 17).
    pub states: usize,
    /// Most Baum-Welch iterations (thesis: 35).
    pub iterations: usize,
    /// Stop when the log-likelihood gains less than this per iteration (omit: never).
    #[serde(default)]
    pub tolerance: Option<f64>,
    /// Transition structure.
    #[serde(default)]
    pub topology: Topology,
    /// Emission kind.
    pub emission: EmissionConfig,
    /// Seed of the codebook's k-means.
    #[serde(default = "one")]
    pub seed: u64,
    /// An outlier state added to the background model after training (omit: none).
    #[serde(default)]
    pub outlier: Option<OutlierConfig>,
    /// The joints whose columns the action models see, with the whole-body summaries
    /// (`root.*`, `body.*`; omit: every column). The style and background models always see
    /// every column.
    #[serde(default)]
    pub action_joints: Option<JointSelection>,
    /// The capture's frame-to-frame jitter that the models should shrug off, in degrees for
    /// rotations and centimetres for positions, per frame at the model's rate (Gaussian
    /// emissions; omit: none). Every state's variance in every column grows by the variance
    /// that jitter gives the column (`2 (jitter · fps)²` for a velocity, `jitter²` for a
    /// position, in standardised units): the trained Gaussians convolved with the noise
    /// ([`crate::model::hmm::Hmm::add_variance`], `train::jitter`).
    #[serde(default)]
    pub jitter: Option<f64>,
    /// What the background model is trained on: `all` motion (the actions' clips and the
    /// distractors, the thesis's normalising model) or the `distractors` alone, so that broad
    /// action models (a high variance floor) are not out-scored on their own motion by a
    /// background that has learnt it too.
    #[serde(default)]
    pub background_of: BackgroundOf,
    /// What the segmenter's enter, exit and switch log-probabilities are multiplied by for
    /// this model (stored in it; default 1). The defaults suit the default model's 71 feature
    /// columns; a model over a few columns gains far fewer nats per frame from the right
    /// action, so at full strength they keep its short actions in the background.
    #[serde(default = "unit_scale")]
    pub penalty_scale: f64,
}

fn unit_scale() -> f64 {
    1.0
}

/// What the background model learns (`model.background_of`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BackgroundOf {
    /// The actions' clips and the distractors.
    #[default]
    All,
    /// The distractors alone.
    Distractors,
}

/// The background model's outlier state ([`crate::model::hmm::Hmm::with_outlier_state`]): it
/// explains frames unlike any training motion (tracking glitches, noise, random motion), so
/// that they stay in the background instead of being claimed by the broadest action model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutlierConfig {
    /// Its standard deviation per dimension, as a multiple of the training frames' own
    /// (Gaussian emissions; discrete emissions get a uniform state).
    pub spread: f64,
    /// Probability per frame of moving to it from any state.
    #[serde(default = "outlier_enter")]
    pub enter: f64,
}

fn outlier_enter() -> f64 {
    1e-3
}

/// A whole training config.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainConfig {
    /// The model's name.
    pub name: String,
    /// What it is for.
    #[serde(default)]
    pub description: String,
    /// The data.
    pub data: DataConfig,
    /// The classes.
    pub classes: ClassesConfig,
    /// Preprocessing (stored in the model).
    pub preprocess: PreprocessConfig,
    /// HMM settings.
    pub model: ModelConfig,
    /// Nearest-neighbour references (omit: none).
    #[serde(default)]
    pub knn: Option<super::knn::KnnConfig>,
    /// The neural forest (omit: none).
    #[serde(default)]
    pub forest: Option<crate::model::forest::ForestConfig>,
    /// Style differences for re-stylisation (omit: none).
    #[serde(default)]
    pub restyle: Option<super::restyle::RestyleConfig>,
    /// Augmented copies of the training clips (omit: none).
    #[serde(default)]
    pub augment: Option<super::augment::AugmentConfig>,
    /// A style part on features of its own (omit: the style models are this config's).
    #[serde(default)]
    pub styles: Option<StylesConfig>,
}

/// `[styles]`: where the style part's settings are.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StylesConfig {
    /// The part's training config (a relative path: from the current directory).
    pub config: PathBuf,
    /// That config, read with this one ([`TrainConfig::read`]; see `train/style_part.rs`).
    #[serde(skip)]
    pub part: Option<Box<TrainConfig>>,
}

impl TrainConfig {
    /// Reads and validates a config file.
    pub fn read(path: &std::path::Path) -> Result<TrainConfig, ConfigError> {
        let mut config: TrainConfig = config::read_toml(path)?;
        let origin = path.display().to_string();
        if let Some(styles) = &mut config.styles {
            styles.read_part(&origin)?;
        }
        config.validate(&origin)?;
        Ok(config)
    }

    /// Every problem in the config.
    pub fn validate(&self, origin: &str) -> Result<(), ConfigError> {
        let mut problems = Vec::new();
        let mut check = |ok: bool, what: &str| {
            if !ok {
                problems.push(what.to_string());
            }
        };
        check(!self.name.trim().is_empty(), "name is empty");
        check(!self.data.folders.is_empty(), "data.folders is empty");
        check(
            self.data.holdout >= 0.0 && self.data.holdout < 1.0,
            "data.holdout must be in [0, 1)",
        );
        check(!self.classes.actions.is_empty(), "classes.actions is empty");
        check(
            self.classes.actions.values().all(|v| !v.is_empty()),
            "every action class needs raw action names",
        );
        check(
            self.classes.styles.iter().all(|s| !s.trim().is_empty()),
            "classes.styles has an empty name",
        );
        let p = &self.preprocess;
        check(
            p.fps > 0.0 && p.fps.is_finite(),
            "preprocess.fps must be positive",
        );
        let filter_problem = (p.fps > 0.0 && p.fps.is_finite())
            .then(|| p.filter.validate(p.fps).err())
            .flatten();
        if let Some(e) = filter_problem {
            check(false, &format!("preprocess.filter: {e}"));
        }
        problems.extend(self.model.problems());
        if let Some(k) = &self.knn {
            problems.extend(k.problems());
        }
        if let Some(f) = &self.forest {
            problems.extend(f.problems().into_iter().map(|p| format!("forest: {p}")));
        }
        if let Some(r) = &self.restyle {
            problems.extend(r.problems());
        }
        if let Some(a) = &self.augment {
            problems.extend(a.problems(p.features.kind.is_positional()));
        }
        if let Some(s) = &self.styles {
            problems.extend(s.problems(self));
        }
        config::problems_to_result(origin, problems)
    }

    /// Raw action name → class.
    pub fn action_map(&self) -> BTreeMap<String, String> {
        self.classes
            .actions
            .iter()
            .flat_map(|(class, raws)| raws.iter().map(move |r| (r.clone(), class.clone())))
            .collect()
    }
}

impl ModelConfig {
    /// What is wrong with `[model]`.
    pub fn problems(&self) -> Vec<String> {
        let mut problems = Vec::new();
        let mut check = |ok: bool, what: &str| {
            if !ok {
                problems.push(what.to_string());
            }
        };
        let m = self;
        check(m.states >= 1, "model.states must be at least 1");
        check(
            m.penalty_scale > 0.0 && m.penalty_scale.is_finite(),
            "model.penalty_scale must be positive",
        );
        check(m.iterations >= 1, "model.iterations must be at least 1");
        if let Some(o) = m.outlier {
            check(
                o.spread > 0.0 && o.spread.is_finite(),
                "model.outlier.spread must be positive",
            );
            check(
                o.enter > 0.0 && o.enter < 1.0,
                "model.outlier.enter must be in (0, 1)",
            );
        }
        if let Some(j) = m.jitter {
            check(
                j >= 0.0 && j.is_finite(),
                "model.jitter must be a finite number ≥ 0",
            );
            check(
                matches!(m.emission, EmissionConfig::Gaussian { .. }),
                "model.jitter needs gaussian emissions (binned and codebook emissions have no \
                 variance to widen)",
            );
        }
        check(
            m.action_joints.is_none() || !matches!(m.emission, EmissionConfig::Codebook { .. }),
            "model.action_joints needs gaussian or bins emissions (a codebook symbol covers \
             every column)",
        );
        match m.emission {
            EmissionConfig::Gaussian { variance_floor } => check(
                variance_floor > 0.0 && variance_floor.is_finite(),
                "model.emission.variance_floor must be positive",
            ),
            EmissionConfig::Codebook {
                symbols,
                pseudo_count,
            } => {
                check(symbols >= 2, "model.emission.symbols must be at least 2");
                check(
                    pseudo_count >= 0.0 && pseudo_count.is_finite(),
                    "model.emission.pseudo_count must be ≥ 0",
                );
            }
            EmissionConfig::Bins {
                step,
                max_bin,
                pseudo_count,
            } => {
                check(
                    step > 0.0 && step.is_finite(),
                    "model.emission.step must be positive",
                );
                check(
                    (1..=1000).contains(&max_bin),
                    "model.emission.max_bin must be 1 to 1000",
                );
                check(
                    pseudo_count >= 0.0 && pseudo_count.is_finite(),
                    "model.emission.pseudo_count must be ≥ 0",
                );
            }
        }
        problems
    }
}
