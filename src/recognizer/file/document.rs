//! The model file's body: [`ModelDocument`], the stored form of a [`Recognizer`] (the schema of
//! `motif model export --json`), and the conversions both ways, every model checked on the
//! way in.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::format::{FORMAT_VERSION, ModelFileError};
use crate::model::forest::params::ForestParams;
use crate::model::knn::Knn;
use crate::recognizer::familiarity::TrainingScores;
use crate::recognizer::params::{Encoder, EncoderParams, HmmParams};
use crate::recognizer::{ClassModel, ModelInfo, PreprocessConfig, Recognizer};
use crate::restyle::additive::StyleDelta;
use crate::restyle::forest::PoseForestParams;

/// The stored form of a recogniser (the JSON body).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelDocument {
    /// Always `motif-model`.
    pub format: String,
    /// [`FORMAT_VERSION`].
    pub version: u32,
    /// Provenance.
    pub info: ModelInfo,
    /// Preprocessing.
    pub preprocess: PreprocessConfig,
    /// Feature columns.
    pub columns: Vec<String>,
    /// Observation encoder.
    pub encoder: EncoderParams,
    /// Action models by class name.
    pub actions: BTreeMap<String, HmmParams>,
    /// Style models: action class → style → model.
    pub styles: BTreeMap<String, BTreeMap<String, HmmParams>>,
    /// The background model (all motion), if trained.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub background: Option<HmmParams>,
    /// Nearest-neighbour references (see [`crate::model::knn`]), if trained.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub knn: Option<Knn>,
    /// The neural forest (see [`crate::model::forest`]), if trained.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub forest: Option<ForestParams>,
    /// Style differences Γ (see [`crate::restyle::additive`]), if trained.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub restyle: Vec<StyleDelta>,
    /// The ANN transfer networks (see [`crate::restyle::forest`]), if trained.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub restyle_forest: Option<PoseForestParams>,
    /// Each class's training clips scored by its model (version 4; older files have none).
    #[serde(default, skip_serializing_if = "TrainingScores::is_empty")]
    pub training_scores: TrainingScores,
    /// The style part, a recogniser on its own features (version 5; see
    /// [`mod@crate::recognizer::part`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub style_part: Option<Box<ModelDocument>>,
    /// The segmenter's penalty scale ([`Recognizer::penalty_scale`]; version 5, 1 if absent).
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub penalty_scale: f64,
}

fn one() -> f64 {
    1.0
}

fn is_one(x: &f64) -> bool {
    *x == 1.0
}

impl Recognizer {
    /// The stored form.
    pub fn document(&self) -> ModelDocument {
        ModelDocument {
            format: "motif-model".into(),
            version: FORMAT_VERSION,
            info: self.info.clone(),
            preprocess: self.preprocess.clone(),
            columns: self.columns.clone(),
            encoder: self.encoder.params(),
            actions: self
                .actions
                .iter()
                .map(|m| (m.name.clone(), HmmParams::from_hmm(&m.hmm)))
                .collect(),
            styles: self
                .styles
                .iter()
                .map(|(a, ms)| {
                    (
                        a.clone(),
                        ms.iter()
                            .map(|m| (m.name.clone(), HmmParams::from_hmm(&m.hmm)))
                            .collect(),
                    )
                })
                .collect(),
            background: self
                .background
                .as_ref()
                .map(|m| HmmParams::from_hmm(&m.hmm)),
            knn: self.knn.clone(),
            forest: self.forest.as_ref().map(ForestParams::from_forest),
            restyle: self.restyle.clone(),
            restyle_forest: self.restyle_forest.as_ref().map(|f| f.to_params()),
            training_scores: TrainingScores::of(&self.actions, &self.styles),
            style_part: self.style_part.as_ref().map(|p| Box::new(p.document())),
            penalty_scale: self.penalty_scale,
        }
    }

    /// The recogniser from its stored form, checking every model.
    pub fn from_document(doc: ModelDocument) -> Result<Recognizer, ModelFileError> {
        let invalid = |e: String| ModelFileError::Invalid(e);
        if doc.format != "motif-model" {
            return Err(invalid(format!(
                "format is {:?}, not motif-model",
                doc.format
            )));
        }
        let encoder = Encoder::from_params(&doc.encoder, doc.columns.len()).map_err(invalid)?;
        let class = |name: &String, p: &HmmParams| {
            p.to_hmm()
                .map(|hmm| ClassModel::new(name.clone(), hmm))
                .map_err(|e| invalid(format!("model {name}: {e}")))
        };
        let mut actions = doc
            .actions
            .iter()
            .map(|(n, p)| class(n, p))
            .collect::<Result<Vec<_>, _>>()?;
        if actions.is_empty() {
            return Err(invalid("no action models".into()));
        }
        let mut styles = BTreeMap::new();
        for (action, models) in &doc.styles {
            let list = models.iter().map(|(n, p)| {
                class(&format!("{action}/{n}"), p).map(|mut m| {
                    m.name = n.clone();
                    m
                })
            });
            styles.insert(action.clone(), list.collect::<Result<Vec<_>, _>>()?);
        }
        doc.training_scores
            .attach(&mut actions, &mut styles)
            .map_err(invalid)?;
        let background = doc
            .background
            .as_ref()
            .map(|p| class(&"background".to_string(), p))
            .transpose()?;
        let dim = encoder.dim(doc.columns.len());
        for model in actions
            .iter()
            .chain(styles.values().flatten())
            .chain(background.iter())
        {
            if model.hmm.emission.dim() != dim {
                return Err(invalid(format!(
                    "model {} expects {} values per frame, the encoder gives {dim}",
                    model.name,
                    model.hmm.emission.dim()
                )));
            }
        }
        if let Some(k) = &doc.knn {
            k.validate(doc.columns.len()).map_err(invalid)?;
        }
        let forest = doc
            .forest
            .as_ref()
            .map(|f| f.to_forest(doc.columns.len()))
            .transpose()
            .map_err(invalid)?;
        for d in &doc.restyle {
            d.validate().map_err(invalid)?;
        }
        let restyle_forest = doc
            .restyle_forest
            .as_ref()
            .map(|f| f.to_pose_forest())
            .transpose()
            .map_err(invalid)?;
        if !(doc.penalty_scale > 0.0 && doc.penalty_scale.is_finite()) {
            return Err(invalid(format!(
                "penalty_scale {} is not a positive number",
                doc.penalty_scale
            )));
        }
        let style_part = doc
            .style_part
            .map(|part| style_part(*part, &actions))
            .transpose()?;
        Ok(Recognizer {
            restyle: doc.restyle,
            restyle_forest,
            knn: doc.knn,
            forest,
            info: doc.info,
            preprocess: doc.preprocess,
            columns: doc.columns,
            encoder,
            actions,
            styles,
            background,
            style_part,
            penalty_scale: doc.penalty_scale,
        })
    }
}

/// A style part from its stored form: a recogniser of its own, without a part of its own, whose
/// style models are of `actions`' classes.
fn style_part(
    doc: ModelDocument,
    actions: &[ClassModel],
) -> Result<Box<Recognizer>, ModelFileError> {
    let part = Recognizer::from_document(doc)
        .map_err(|e| ModelFileError::Invalid(format!("style part: {e}")))?;
    let invalid = |e: String| Err(ModelFileError::Invalid(format!("style part: {e}")));
    if part.style_part.is_some() {
        return invalid("it has a style part of its own".into());
    }
    if let Some(unknown) = part
        .styles
        .keys()
        .find(|a| !actions.iter().any(|m| &m.name == *a))
    {
        return invalid(format!(
            "it has styles of {unknown}, which is not an action of the model"
        ));
    }
    Ok(Box::new(part))
}

impl TrainingScores {
    /// The scores the models hold (classes without any left out).
    pub fn of(actions: &[ClassModel], styles: &BTreeMap<String, Vec<ClassModel>>) -> Self {
        let scored = |models: &[ClassModel]| -> BTreeMap<String, Vec<f64>> {
            models
                .iter()
                .filter(|m| !m.familiar.is_empty())
                .map(|m| (m.name.clone(), m.familiar.clone()))
                .collect()
        };
        TrainingScores {
            actions: scored(actions),
            styles: styles
                .iter()
                .map(|(a, ms)| (a.clone(), scored(ms)))
                .filter(|(_, ms)| !ms.is_empty())
                .collect(),
        }
    }

    /// Gives each model its scores, checked: every class named exists, every score is finite,
    /// each list is ascending.
    pub fn attach(
        &self,
        actions: &mut [ClassModel],
        styles: &mut BTreeMap<String, Vec<ClassModel>>,
    ) -> Result<(), String> {
        for (name, list) in &self.actions {
            let model = actions
                .iter_mut()
                .find(|m| &m.name == name)
                .ok_or_else(|| format!("training scores for unknown action {name}"))?;
            give(model, list, name)?;
        }
        for (action, by_style) in &self.styles {
            for (style, list) in by_style {
                let model = styles
                    .get_mut(action)
                    .and_then(|ms| ms.iter_mut().find(|m| &m.name == style))
                    .ok_or_else(|| format!("training scores for unknown style {action}/{style}"))?;
                give(model, list, &format!("{action}/{style}"))?;
            }
        }
        Ok(())
    }
}

fn give(model: &mut ClassModel, scores: &[f64], what: &str) -> Result<(), String> {
    if scores.iter().any(|s| !s.is_finite()) {
        return Err(format!("training score of {what} is not finite"));
    }
    if scores.windows(2).any(|w| w[0] > w[1]) {
        return Err(format!(
            "training scores of {what} are not in ascending order"
        ));
    }
    model.familiar = scores.to_vec();
    Ok(())
}
