//! What training reads: the selected clips (split into training and held-out), the background's
//! distractor clips, every training clip's feature rows, and the columns' names and units.

use std::collections::BTreeMap;

use rayon::prelude::*;

use super::augment::{AugmentConfig, mirror_plan, mirror_rows};
use super::config::TrainConfig;
use super::error::TrainError;
use crate::clip::Clip;
use crate::dataset::cuts::Cuts;
use crate::dataset::labels::LabelSchemes;
use crate::dataset::selection::{Selected, select, split};
use crate::recognizer::PreprocessConfig;
use crate::skeleton::canonical::{CanonicalMap, CanonicalMaps};
use crate::transforms::features::{FeatureExtractor, Unit};

/// A clip with its feature rows (`columns` wide, row after row) and their column names.
pub(super) type Rows = (Selected, Vec<f64>, Vec<String>);

/// The clips training uses, read and preprocessed.
pub(super) struct TrainingSet {
    pub train: Vec<Selected>,
    pub hold: Vec<Selected>,
    pub distractor_hold: Vec<Selected>,
    /// Each training clip's rows, in `train`'s order, then its augmented copies' rows.
    pub rows: Vec<Rows>,
    /// Each distractor training clip's rows.
    pub distractor_rows: Vec<Rows>,
    /// Feature columns.
    pub columns: usize,
    /// The config's cuts.
    pub cuts: Cuts,
}

/// A config's labelled clips: of its classes, and its distractors (as the background's class),
/// with its cuts applied and its excluded files left out.
pub struct ConfigClips {
    /// Clips of the action classes (in the trained styles, or with no style label).
    pub actions: Vec<Selected>,
    /// Distractor clips, any style, with the class `background`.
    pub distractors: Vec<Selected>,
    /// The cuts.
    pub cuts: Cuts,
}

/// The clips `config` trains and holds out from, before any hold-out.
pub fn config_clips(
    config: &TrainConfig,
    schemes: &LabelSchemes,
) -> Result<ConfigClips, TrainError> {
    let cuts = Cuts::read(&config.data.cuts)?;
    let data = &config.data;
    let excluded = |s: &Selected| {
        let name = s
            .path
            .file_name()
            .map(|n| n.to_string_lossy())
            .unwrap_or_default();
        let name = name.strip_suffix(".gz").unwrap_or(&name);
        data.exclude
            .iter()
            .any(|e| e.strip_suffix(".gz").unwrap_or(e) == name)
    };
    let styles = Some(config.classes.styles.as_slice());
    let mut actions = select(&data.folders, &config.action_map(), styles, schemes, &cuts)?;
    let distractor_map: BTreeMap<String, String> = config
        .classes
        .distractors
        .iter()
        .map(|d| (d.clone(), "background".to_string()))
        .collect();
    let mut distractors = select(&data.folders, &distractor_map, None, schemes, &cuts)?;
    actions.retain(|s| !excluded(s));
    distractors.retain(|s| !excluded(s));
    Ok(ConfigClips {
        actions,
        distractors,
        cuts,
    })
}

/// Selects, splits and preprocesses the clips of `config`; every clip must give the first
/// one's columns (skeletons whose rotation channels come in another order give other
/// quantities under the same names, which must not be mixed).
pub(super) fn load(
    config: &TrainConfig,
    maps: &CanonicalMaps,
    schemes: &LabelSchemes,
) -> Result<TrainingSet, TrainError> {
    let ConfigClips {
        actions: clips,
        distractors,
        cuts,
    } = match &config.data.given {
        Some(given) => ConfigClips {
            actions: given.clone(),
            distractors: Vec::new(),
            cuts: Cuts::read(&config.data.cuts)?,
        },
        None => config_clips(config, schemes)?,
    };
    let holdout = |clips| match (&config.data.fold, &config.data.given) {
        (_, Some(_)) => (clips, Vec::new()),
        (Some(fold), None) => fold.split(clips, config.data.seed),
        (None, None) => split(clips, config.data.holdout, config.data.seed),
    };
    let (train, hold) = holdout(clips);
    let (distractor_train, distractor_hold) = holdout(distractors);
    let augment = config.augment.clone().unwrap_or_default();
    let rows = feature_rows(&config.preprocess, &augment, &train, maps)?;
    // The background is trained on the real clips alone: it is broad already, and its
    // distractors outnumber the actions' clips (Bandai: about 2,000 against 400).
    let none = AugmentConfig::default();
    let distractor_rows = feature_rows(&config.preprocess, &none, &distractor_train, maps)?;
    let Some(first_columns) = rows.first().map(|r| r.2.clone()) else {
        return Err(TrainError::Empty("any class".into()));
    };
    for (s, _, names) in rows.iter().chain(&distractor_rows) {
        crate::recognizer::check_columns(&first_columns, names).map_err(|e| TrainError::Clip {
            path: s.display(),
            message: format!("{e} (the model's columns are the first training clip's)"),
        })?;
    }
    Ok(TrainingSet {
        train,
        hold,
        distractor_hold,
        rows,
        distractor_rows,
        columns: first_columns.len(),
        cuts,
    })
}

impl TrainingSet {
    /// The training clips' own rows, without augmented copies (nearest-neighbour references
    /// are real clips).
    pub fn own_rows(&self) -> &[Rows] {
        &self.rows[..self.train.len().min(self.rows.len())]
    }
}

/// Each clip's feature rows, in parallel, then its augmented copies' rows (the clip's own come
/// first, so the first row set is always a real clip's).
fn feature_rows(
    pre: &PreprocessConfig,
    augment: &AugmentConfig,
    list: &[Selected],
    maps: &CanonicalMaps,
) -> Result<Vec<Rows>, TrainError> {
    let per_clip: Vec<Vec<Rows>> = list
        .par_iter()
        .map(|s| {
            let fail = |message: String| TrainError::Clip {
                path: s.display(),
                message,
            };
            let clip = s.read().map_err(|e| fail(e.to_string()))?;
            let mut out = Vec::new();
            for copy in augment.speed_copies(&clip) {
                let (rows, columns) = pre
                    .feature_rows(&copy, maps)
                    .map_err(|e| fail(e.to_string()))?;
                let mirrored = augment
                    .mirror
                    .then(|| mirror_rows(&rows, &mirror_plan(&columns)));
                out.push((s.clone(), rows, columns.clone()));
                if let Some(mirrored) = mirrored {
                    out.push((s.clone(), mirrored, columns));
                }
            }
            Ok(out)
        })
        .collect::<Result<_, TrainError>>()?;
    let (mut own, mut copies) = (Vec::new(), Vec::new());
    for mut rows in per_clip {
        own.extend(rows.drain(..1));
        copies.extend(rows);
    }
    own.extend(copies);
    Ok(own)
}

/// The first training clip, its joint map and a feature extractor on its skeleton: where the
/// columns' names and units come from, and the leg length that `model.jitter` scales by.
pub(super) struct FirstClip {
    pub clip: Clip,
    pub map: CanonicalMap,
    pub extractor: FeatureExtractor,
}

impl FirstClip {
    pub(super) fn read(
        set: &TrainingSet,
        pre: &PreprocessConfig,
        maps: &CanonicalMaps,
    ) -> Result<FirstClip, TrainError> {
        let first = &set.rows[0].0;
        let fail = |message: String| TrainError::Clip {
            path: first.display(),
            message,
        };
        let clip = first.read().map_err(|e| fail(e.to_string()))?;
        let map = maps
            .resolve_with(&clip.skeleton, Some(&clip.motion))
            .map_err(|e| fail(e.to_string()))?;
        let extractor = FeatureExtractor::new(&pre.features, &clip.skeleton, &map, pre.fps)
            .map_err(|e| fail(e.to_string()))?;
        Ok(FirstClip {
            clip,
            map,
            extractor,
        })
    }

    /// The columns' names.
    pub(super) fn names(&self) -> Vec<String> {
        let columns = self.extractor.columns();
        columns.iter().map(|c| c.name.clone()).collect()
    }

    /// Whether each column is an angular velocity.
    pub(super) fn angular(&self) -> Vec<bool> {
        let columns = self.extractor.columns();
        columns.iter().map(|c| c.unit == Unit::DegPerSec).collect()
    }
}
