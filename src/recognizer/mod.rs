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
mod info;
pub mod params;
pub mod part;
mod preprocess;

use std::collections::BTreeMap;
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::clip::Clip;
use crate::model::forest::Forest;
use crate::model::hmm::Hmm;
use crate::model::knn::{Knn, Metric};
use crate::model::logmath::log_sum_exp;
use crate::skeleton::canonical::CanonicalMaps;
pub use familiarity::{UNFAMILIAR, familiarity};
pub use info::ModelInfo;
use params::Encoder;
pub use preprocess::{PreprocessConfig, PreprocessError, check_columns};

/// One trained class: its name and HMM.
#[derive(Debug, Clone)]
pub struct ClassModel {
    /// The action (`walk`), or the style (`tired`) for a style model.
    pub name: String,
    /// The model, shared by every pipeline that runs it: performers on one model read one
    /// copy of its parameters, which stays in cache (a copy each did not at 256 performers).
    pub hmm: Arc<Hmm>,
    /// Per-frame log-likelihood of each of the class's training clips under this model,
    /// ascending (empty for a model file older than format version 4, and the background).
    pub familiar: Vec<f64>,
}

impl ClassModel {
    /// A model with no training scores.
    pub fn new(name: impl Into<String>, hmm: Hmm) -> ClassModel {
        ClassModel {
            name: name.into(),
            hmm: Arc::new(hmm),
            familiar: Vec::new(),
        }
    }

    /// [`familiarity()`] against this model's training scores.
    pub fn familiarity(&self, score: f64) -> Option<f64> {
        familiarity(&self.familiar, score)
    }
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
    /// The style part ([`mod@part`]): a recogniser on features of its own whose style models
    /// name the style once this one has named the action (None: this one's style models do).
    pub style_part: Option<Box<Recognizer>>,
    /// What the segmenter's enter, exit and switch log-probabilities are multiplied by for
    /// this model (training config `model.penalty_scale`; 1 in files without it).
    pub penalty_scale: f64,
}

/// Which classifier decides.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// The HMM hierarchy (per-frame log-likelihood).
    Hmm,
    /// The HMMs, the action decided jointly: each action scores the best of its own model and
    /// its style models, so a style unlike the action's pooled model (elderly runs, which
    /// the pooled run model loses to walk) still wins its action.
    HmmJoint,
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
    pub const ALL: [Method; 6] = [
        Method::Hmm,
        Method::HmmJoint,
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
            Method::HmmJoint => "hmm-joint",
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
    /// Why the style part could not name a style ([`mod@part`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub style_refused: Option<String>,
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
    choose(models, &scores(models, observations, frames))
}

/// Every model's [`per_frame_score`].
fn scores(models: &[ClassModel], observations: &[f64], frames: usize) -> Vec<f64> {
    let score = |m: &ClassModel| per_frame_score(&m.hmm, observations, frames);
    models.iter().map(score).collect()
}

/// [`decide`] from the models' scores.
fn choose(
    models: &[ClassModel],
    scores: &[f64],
) -> (String, f64, Option<f64>, BTreeMap<String, f64>) {
    let best =
        scores.iter().enumerate().fold(
            (0, f64::NEG_INFINITY),
            |b, (i, &s)| if s > b.1 { (i, s) } else { b },
        );
    let share = (best.1 - log_sum_exp(scores)).exp();
    let table = models
        .iter()
        .zip(scores)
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
            style_refused: None,
        }
    }

    /// Classifies encoded observations, each action scoring the best of its own model and its
    /// style models ([`Method::HmmJoint`]); the style is then that action's best. Every model
    /// is scored once.
    pub fn classify_jointly(&self, observations: &[f64]) -> Classification {
        let dim = self.encoder.dim(self.columns.len()).max(1);
        let frames = observations.len() / dim;
        let (first, _, first_familiarity, action_scores) =
            decide(&self.actions, observations, frames);
        let style_scores: BTreeMap<&String, Vec<f64>> = self
            .styles
            .iter()
            .map(|(action, models)| (action, scores(models, observations, frames)))
            .collect();
        let mut joint = action_scores.clone();
        for (action, scores) in &style_scores {
            let entry = joint.entry((*action).clone()).or_insert(f64::NEG_INFINITY);
            *entry = scores.iter().copied().fold(*entry, f64::max);
        }
        let action = joint
            .iter()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .map_or(first.clone(), |(a, _)| a.clone());
        let familiarity = if action == first {
            first_familiarity
        } else {
            let winner = self.actions.iter().find(|m| m.name == action);
            let own = action_scores.get(&action).copied();
            winner.zip(own).and_then(|(m, score)| m.familiarity(score))
        };
        let models = self.styles.get(&action).filter(|m| !m.is_empty());
        let (style, style_confidence, style_familiarity, style_table) =
            match (models, style_scores.get(&action)) {
                (Some(models), Some(scores)) => {
                    let (s, c, f, t) = choose(models, scores);
                    (Some(s), Some(c), f, t)
                }
                _ => (None, None, None, BTreeMap::new()),
            };
        let all: Vec<f64> = joint.values().copied().collect();
        let confidence = joint
            .get(&action)
            .map_or(0.0, |s| (s - log_sum_exp(&all)).exp());
        Classification {
            action,
            style,
            action_scores: joint,
            style_scores: style_table,
            confidence,
            style_confidence,
            familiarity,
            style_familiarity,
            frames,
            style_refused: None,
        }
    }

    /// Classifies a whole clip (any rate: it is resampled to the model's).
    pub fn classify(
        &self,
        clip: &Clip,
        maps: &CanonicalMaps,
    ) -> Result<Classification, PreprocessError> {
        let rows = self.feature_rows(clip, maps)?;
        let mut c = self.classify_observations(&self.encode(&rows));
        if let Some(part) = &self.style_part {
            part.name_style(&mut c, clip, maps);
        }
        Ok(c)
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

    /// The methods this model (or its style part) can classify with.
    pub fn methods(&self) -> Vec<Method> {
        Method::ALL
            .into_iter()
            .filter(|&m| self.part_for(m).holds(m))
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
            Method::HmmJoint => Ok(self.classify_jointly(&self.encode(rows))),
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
                    style_refused: None,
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
                    style_refused: None,
                })
            }
        }
    }

    /// Classifies a whole clip with `method`: by the style part alone when only it has the
    /// method's classifier, and otherwise with the style named by the style part, if any.
    pub fn classify_with(
        &self,
        method: Method,
        clip: &Clip,
        maps: &CanonicalMaps,
    ) -> Result<Classification, ClassifyError> {
        let owner = self.part_for(method);
        if !std::ptr::eq(owner, self) {
            return owner.classify_with(method, clip, maps);
        }
        let rows = self.feature_rows(clip, maps)?;
        let mut c = self.classify_rows(method, &rows)?;
        if let Some(part) = &self.style_part {
            part.name_style(&mut c, clip, maps);
        }
        Ok(c)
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
            style_part: None,
            penalty_scale: 1.0,
        }
        .classify_observations(&[0.0]);
        assert_eq!(c.familiarity, Some(0.75));
    }
}
