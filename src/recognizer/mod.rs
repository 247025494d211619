//! The recogniser: a clip's frames → preprocessing → per-frame observations → the action and
//! style HMM hierarchy (METHOD.md §2, thesis §4.3).
//!
//! The preprocessing (rate, filter, features, encoder) is stored with the models, so a stream
//! or a file is processed exactly as the training data was. Classification is two-level: the
//! action model with the highest **per-frame** log-likelihood `ln P(O | λ) / T` wins (a score
//! fair across lengths, unlike the thesis's raw log-likelihood, which favours short windows);
//! then the style among that action's style models, scored the same way.
//!
//! `confidence` is the winner's share of `exp(per-frame score)` over its rivals: the softmax of
//! the per-frame log-likelihoods, so 1/K means no preference among K classes. Whether the clip
//! is like anything the class was trained on is its familiarity ([`mod@familiarity`]).

pub mod familiarity;
pub mod file;
pub mod params;

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::clip::Clip;
use crate::frame::nominal_fps;
use crate::model::forest::Forest;
use crate::model::hmm::Hmm;
use crate::model::knn::{Knn, Metric};
use crate::model::logmath::log_sum_exp;
use crate::skeleton::canonical::CanonicalMaps;
use crate::transforms::features::{FeatureConfig, FeatureExtractor};
use crate::transforms::filter::{self, FilterConfig};
use crate::transforms::resample;
pub use familiarity::{UNFAMILIAR, familiarity};
use params::Encoder;

/// How clips become feature rows before encoding: stored in the model file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PreprocessConfig {
    /// The rate the models run at; clips are resampled to it.
    pub fps: f64,
    /// The low-pass filter.
    #[serde(default)]
    pub filter: FilterConfig,
    /// Offline (training, clip classification): run the filter forward and backward.
    #[serde(default = "yes")]
    pub zero_phase: bool,
    /// The features.
    #[serde(default)]
    pub features: FeatureConfig,
}

fn yes() -> bool {
    true
}

/// Why a clip could not be turned into features.
#[derive(Debug, thiserror::Error)]
pub enum PreprocessError {
    /// No canonical map fits the skeleton.
    #[error(transparent)]
    Skeleton(#[from] crate::skeleton::canonical::UnknownSkeleton),
    /// The features cannot be built for the skeleton.
    #[error(transparent)]
    Features(#[from] crate::transforms::features::FeatureError),
    /// The filter setting is unusable at the model rate.
    #[error(transparent)]
    Filter(#[from] crate::transforms::filter::FilterError),
    /// Resampling failed.
    #[error(transparent)]
    Resample(#[from] crate::transforms::resample::ResampleError),
    /// The clip has fewer than two frames, so no velocity.
    #[error("the clip has {0} frames; at least 2 are needed")]
    TooShort(usize),
    /// The skeleton gives other feature columns than the model was trained on: joints the
    /// model needs are missing, the feature kind differs, or its rotation channels come in
    /// another order (Euler angles of another order are other quantities).
    #[error("this skeleton's feature columns are not the model's: {difference}")]
    Columns {
        /// The model's column count.
        expected: usize,
        /// The skeleton's.
        found: usize,
        /// The first difference, in words.
        difference: String,
    },
}

impl PreprocessConfig {
    /// The feature rows of a clip (`T − 1` rows of `columns` values) and the column names.
    pub fn feature_rows(
        &self,
        clip: &Clip,
        maps: &CanonicalMaps,
    ) -> Result<(Vec<f64>, Vec<String>), PreprocessError> {
        let map = maps.resolve(&clip.skeleton)?;
        let mut motion = if (nominal_fps(clip.motion.fps()) - self.fps).abs() > 1e-9 {
            resample::resample(&clip.skeleton, &clip.motion, self.fps)?
        } else {
            clip.motion.clone()
        };
        if motion.len() < 2 {
            return Err(PreprocessError::TooShort(motion.len()));
        }
        let mut extractor = FeatureExtractor::new(&self.features, &clip.skeleton, &map, self.fps)?;
        let names: Vec<String> = extractor.columns().iter().map(|c| c.name.clone()).collect();
        let columns = names.len();
        let mut rows = Vec::with_capacity((motion.len() - 1) * columns);
        let mut row = vec![0.0; columns];
        if self.zero_phase {
            motion = filter::zero_phase(&self.filter, &clip.skeleton, &motion)?;
            for frame in motion.frames() {
                if extractor.process(frame, &mut row) {
                    rows.extend_from_slice(&row);
                }
            }
        } else {
            let mut causal = self.filter.build(&clip.skeleton, self.fps)?;
            let mut filtered = vec![0.0; motion.channels()];
            for frame in motion.frames() {
                causal.process(frame, &mut filtered);
                if extractor.process(&filtered, &mut row) {
                    rows.extend_from_slice(&row);
                }
            }
        }
        Ok((rows, names))
    }
}

/// `Err` with the first difference when the columns `found` are not `expected`, name for name
/// and in order.
pub fn check_columns<A: AsRef<str>, B: AsRef<str>>(
    expected: &[A],
    found: &[B],
) -> Result<(), PreprocessError> {
    let position = expected
        .iter()
        .zip(found)
        .position(|(a, b)| a.as_ref() != b.as_ref());
    let difference = match position {
        None if expected.len() == found.len() => return Ok(()),
        None => format!(
            "it gives {} columns where the model has {}",
            found.len(),
            expected.len()
        ),
        Some(i) => {
            let (want, got) = (expected[i].as_ref(), found[i].as_ref());
            let elsewhere = found.iter().any(|f| f.as_ref() == want);
            format!(
                "column {} is {got} where the model has {want}{}",
                i + 1,
                if elsewhere {
                    " (it has that column elsewhere: its rotation channels come in another order)"
                } else {
                    ""
                }
            )
        }
    };
    Err(PreprocessError::Columns {
        expected: expected.len(),
        found: found.len(),
        difference,
    })
}

/// One trained class: its name and HMM.
#[derive(Debug, Clone)]
pub struct ClassModel {
    /// The action (`walk`), or the style (`tired`) for a style model.
    pub name: String,
    /// The model.
    pub hmm: Hmm,
    /// Per-frame log-likelihood of each of the class's training clips under this model,
    /// ascending (empty for a model file older than format version 4, and the background).
    pub familiar: Vec<f64>,
}

impl ClassModel {
    /// A model with no training scores.
    pub fn new(name: impl Into<String>, hmm: Hmm) -> ClassModel {
        ClassModel {
            name: name.into(),
            hmm,
            familiar: Vec::new(),
        }
    }

    /// [`familiarity()`] against this model's training scores.
    pub fn familiarity(&self, score: f64) -> Option<f64> {
        familiarity(&self.familiar, score)
    }
}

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

/// The action → style hierarchy with its preprocessing.
#[derive(Debug, Clone)]
pub struct Recognizer {
    /// Provenance.
    pub info: ModelInfo,
    /// How clips become features.
    pub preprocess: PreprocessConfig,
    /// Feature column names, in order.
    pub columns: Vec<String>,
    /// How feature rows become observations.
    pub encoder: Encoder,
    /// One model per action class.
    pub actions: Vec<ClassModel>,
    /// Per action class, one model per style.
    pub styles: BTreeMap<String, Vec<ClassModel>>,
    /// A model of all motion (trained classes and distractors), for segmentation.
    pub background: Option<ClassModel>,
    /// Nearest-neighbour references, when trained.
    pub knn: Option<Knn>,
    /// The neural forest, when trained.
    pub forest: Option<Forest>,
    /// Style differences Γ for re-stylisation, per action and style pair.
    pub restyle: Vec<crate::restyle::additive::StyleDelta>,
    /// The ANN transfer networks, when trained.
    pub restyle_forest: Option<crate::restyle::forest::PoseForest>,
}

/// Which classifier decides.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// The HMM hierarchy (per-frame log-likelihood).
    Hmm,
    /// Nearest neighbour, absolute difference (thesis eq. 4.1).
    KnnAbs,
    /// Nearest neighbour, pseudo-Euclidean per joint (thesis eq. 4.2).
    KnnEuclid,
    /// Nearest neighbour by DTW in a Sakoe-Chiba band.
    Dtw,
    /// The neural forest (least next-frame error).
    Forest,
}

impl Method {
    /// Every method.
    pub const ALL: [Method; 5] = [
        Method::Hmm,
        Method::KnnAbs,
        Method::KnnEuclid,
        Method::Dtw,
        Method::Forest,
    ];

    /// The nearest-neighbour metric, for the NN methods.
    pub fn metric(self) -> Option<Metric> {
        match self {
            Method::KnnAbs => Some(Metric::Abs),
            Method::KnnEuclid => Some(Metric::Euclid),
            Method::Dtw => Some(Metric::Dtw),
            _ => None,
        }
    }

    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Method::Hmm => "hmm",
            Method::KnnAbs => "knn-abs",
            Method::KnnEuclid => "knn-euclid",
            Method::Dtw => "dtw",
            Method::Forest => "forest",
        }
    }
}

/// Why a clip could not be classified.
#[derive(Debug, thiserror::Error)]
pub enum ClassifyError {
    /// The features could not be computed.
    #[error(transparent)]
    Preprocess(#[from] PreprocessError),
    /// The model file has no part for the method.
    #[error("this model has no {0} classifier (train it with a [knn] or [forest] section)")]
    Missing(&'static str),
    /// The clip is too short for the method.
    #[error("the clip is too short for {0}")]
    TooShort(&'static str),
}

/// A clip's classification.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Classification {
    /// The winning action class.
    pub action: String,
    /// The winning style among that action's styles (None if it has no style models).
    pub style: Option<String>,
    /// Per-frame log-likelihood of every action model.
    pub action_scores: BTreeMap<String, f64>,
    /// Per-frame log-likelihood of the winning action's style models.
    pub style_scores: BTreeMap<String, f64>,
    /// Softmax share of the winning action (see the module doc).
    pub confidence: f64,
    /// The same for the style.
    pub style_confidence: Option<f64>,
    /// How the clip's score compares with the winning action's training clips (module doc);
    /// `None` for the other methods and for models without training scores.
    pub familiarity: Option<f64>,
    /// The same for the winning style.
    pub style_familiarity: Option<f64>,
    /// Observation frames scored.
    pub frames: usize,
}

/// A class's score for a clip: `ln P(O | λ) / T` over its `frames` observation frames (the
/// same for deciding and for the training scores familiarity compares with).
pub fn per_frame_score(hmm: &Hmm, observations: &[f64], frames: usize) -> f64 {
    hmm.log_likelihood(observations) / frames.max(1) as f64
}

/// The best class, its softmax share and familiarity, and every score.
fn decide(
    models: &[ClassModel],
    observations: &[f64],
    frames: usize,
) -> (String, f64, Option<f64>, BTreeMap<String, f64>) {
    let scores: Vec<f64> = models
        .iter()
        .map(|m| per_frame_score(&m.hmm, observations, frames))
        .collect();
    let best =
        scores.iter().enumerate().fold(
            (0, f64::NEG_INFINITY),
            |b, (i, &s)| if s > b.1 { (i, s) } else { b },
        );
    let share = (best.1 - log_sum_exp(&scores)).exp();
    let table = models
        .iter()
        .zip(&scores)
        .map(|(m, s)| (m.name.clone(), *s))
        .collect();
    let winner = models.get(best.0);
    (
        winner.map(|m| m.name.clone()).unwrap_or_default(),
        share,
        winner.and_then(|m| m.familiarity(best.1)),
        table,
    )
}

impl Recognizer {
    /// Encodes feature rows into observations.
    pub fn encode(&self, rows: &[f64]) -> Vec<f64> {
        let columns = self.columns.len().max(1);
        let mut out = Vec::with_capacity(rows.len() / columns * self.encoder.dim(columns));
        for row in rows.chunks_exact(columns) {
            self.encoder.encode(row, &mut out);
        }
        out
    }

    /// Classifies encoded observations.
    pub fn classify_observations(&self, observations: &[f64]) -> Classification {
        let dim = self.encoder.dim(self.columns.len()).max(1);
        let frames = observations.len() / dim;
        let (action, confidence, familiarity, action_scores) =
            decide(&self.actions, observations, frames);
        let (style, style_confidence, style_familiarity, style_scores) =
            match self.styles.get(&action) {
                Some(models) if !models.is_empty() => {
                    let (s, c, f, t) = decide(models, observations, frames);
                    (Some(s), Some(c), f, t)
                }
                _ => (None, None, None, BTreeMap::new()),
            };
        Classification {
            action,
            style,
            action_scores,
            style_scores,
            confidence,
            style_confidence,
            familiarity,
            style_familiarity,
            frames,
        }
    }

    /// Classifies a whole clip (any rate: it is resampled to the model's).
    pub fn classify(
        &self,
        clip: &Clip,
        maps: &CanonicalMaps,
    ) -> Result<Classification, PreprocessError> {
        let rows = self.feature_rows(clip, maps)?;
        Ok(self.classify_observations(&self.encode(&rows)))
    }

    /// The clip's feature rows, checked against the model's columns.
    pub fn feature_rows(
        &self,
        clip: &Clip,
        maps: &CanonicalMaps,
    ) -> Result<Vec<f64>, PreprocessError> {
        let (rows, found) = self.preprocess.feature_rows(clip, maps)?;
        check_columns(&self.columns, &found)?;
        Ok(rows)
    }

    /// The methods this model can classify with.
    pub fn methods(&self) -> Vec<Method> {
        Method::ALL
            .into_iter()
            .filter(|m| match m {
                Method::Hmm => true,
                Method::Forest => self.forest.is_some(),
                _ => self.knn.is_some(),
            })
            .collect()
    }

    /// Classifies feature rows with `method`. Scores are higher-is-better for every method:
    /// per-frame log-likelihoods (HMM), negated distances (nearest neighbour), negated
    /// next-frame errors (forest).
    pub fn classify_rows(
        &self,
        method: Method,
        rows: &[f64],
    ) -> Result<Classification, ClassifyError> {
        let columns = self.columns.len().max(1);
        let frames = rows.len() / columns;
        let negate = |t: Vec<(String, f64)>| t.into_iter().map(|(k, v)| (k, -v)).collect();
        match method {
            Method::Hmm => Ok(self.classify_observations(&self.encode(rows))),
            Method::Forest => {
                let forest = self
                    .forest
                    .as_ref()
                    .ok_or(ClassifyError::Missing("forest"))?;
                let d = forest
                    .classify(&forest.standardise(rows), columns)
                    .ok_or(ClassifyError::TooShort("forest"))?;
                Ok(Classification {
                    action: d.action,
                    style: d.style,
                    action_scores: negate(d.action_errors.into_iter().collect()),
                    style_scores: negate(d.style_errors.into_iter().collect()),
                    confidence: d.confidence,
                    style_confidence: d.style_confidence,
                    familiarity: None,
                    style_familiarity: None,
                    frames,
                })
            }
            nn => {
                let knn = self
                    .knn
                    .as_ref()
                    .ok_or(ClassifyError::Missing("nearest-neighbour"))?;
                let metric = nn.metric().expect("a nearest-neighbour method");
                let n = knn
                    .classify(metric, &knn.prepare(rows, columns))
                    .ok_or(ClassifyError::TooShort(nn.name()))?;
                Ok(Classification {
                    action: n.action,
                    style: Some(n.style),
                    action_scores: negate(n.action_distances),
                    style_scores: negate(n.style_distances),
                    confidence: n.confidence,
                    style_confidence: Some(n.style_confidence),
                    familiarity: None,
                    style_familiarity: None,
                    frames,
                })
            }
        }
    }

    /// Classifies a whole clip with `method`.
    pub fn classify_with(
        &self,
        method: Method,
        clip: &Clip,
        maps: &CanonicalMaps,
    ) -> Result<Classification, ClassifyError> {
        let rows = self.feature_rows(clip, maps)?;
        self.classify_rows(method, &rows)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_classification_reports_the_winners_familiarity() {
        let hmm = Hmm::new(
            &[1.0],
            &[1.0],
            crate::model::hmm::Emission::gaussian(1, vec![0.0], vec![1.0]),
        )
        .unwrap();
        let mut model = ClassModel::new("walk", hmm);
        assert_eq!(model.familiarity(0.0), None, "no training scores");
        model.familiar = vec![-4.0, -3.0, -3.0, -0.5];
        // One frame at the mean scores ln N(0; 0, 1) = -0.92 per frame: above three of four.
        let c = Recognizer {
            info: ModelInfo::default(),
            preprocess: PreprocessConfig {
                fps: 30.0,
                filter: Default::default(),
                zero_phase: true,
                features: Default::default(),
            },
            columns: vec!["a".into()],
            encoder: Encoder::Standardize {
                mean: vec![0.0],
                std: vec![1.0],
            },
            actions: vec![model],
            styles: BTreeMap::new(),
            background: None,
            knn: None,
            forest: None,
            restyle: Vec::new(),
            restyle_forest: None,
        }
        .classify_observations(&[0.0]);
        assert_eq!(c.familiarity, Some(0.75));
    }

    #[test]
    fn columns_must_match_name_for_name_and_in_order() {
        let model = ["a.x", "a.y", "a.z"];
        assert!(check_columns(&model, &["a.x", "a.y", "a.z"]).is_ok());
        let say = |found: &[&str]| check_columns(&model, found).unwrap_err().to_string();
        assert!(
            say(&["a.x", "a.z", "a.y"])
                .contains("column 2 is a.z where the model has a.y (it has that column elsewhere")
        );
        assert!(say(&["a.x", "b.y", "a.z"]).ends_with("column 2 is b.y where the model has a.y"));
        assert!(say(&["a.x", "a.y"]).contains("it gives 2 columns where the model has 3"));
    }
}
