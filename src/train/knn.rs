//! The nearest-neighbour references (`[knn]` in a training config; METHOD.md §3), from the
//! training clips' feature rows.

use std::collections::BTreeMap;

use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::error::{TrainError, checked};
use crate::dataset::selection::Selected;
use crate::model::knn::{self, Knn, Reference};
use crate::skeleton::canonical::CanonicalJoint;

/// Which joints the nearest-neighbour references keep.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum KnnJoints {
    /// Every feature column.
    #[default]
    All,
    /// The thesis's lower body: hips, both upper legs, lower legs and feet.
    Lower,
}

/// `[knn]` in a training config.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KnnConfig {
    /// The columns kept.
    #[serde(default)]
    pub joints: KnnJoints,
    /// Divide each column by its training standard deviation (the thesis used raw velocities).
    #[serde(default = "yes")]
    pub standardize: bool,
    /// References kept per (action, style) cell, drawn seeded from its training clips (0: all).
    #[serde(default = "per_cell")]
    pub per_cell: usize,
    /// DTW's Sakoe-Chiba band, as a fraction of the longer sequence.
    #[serde(default = "band")]
    pub band: f64,
    /// Seed of the draw.
    #[serde(default)]
    pub seed: u64,
}

fn yes() -> bool {
    true
}
fn per_cell() -> usize {
    3
}
fn band() -> f64 {
    0.1
}

impl KnnConfig {
    /// What is wrong with the settings.
    pub fn problems(&self) -> Vec<String> {
        let mut p = Vec::new();
        if !(self.band > 0.0 && self.band <= 1.0) {
            p.push(format!("knn.band {} must be in (0, 1]", self.band));
        }
        if self.per_cell > 10_000 {
            p.push("knn.per_cell must be at most 10000".into());
        }
        p
    }
}

/// The references from the training clips' feature rows (`columns` wide, named `names`).
pub fn fit(
    config: &KnnConfig,
    clips: &[(Selected, Vec<f64>, Vec<String>)],
    names: &[String],
    std: &[f64],
) -> Result<Knn, TrainError> {
    checked("knn", config.problems())?;
    let used: Vec<usize> = (0..names.len())
        .filter(|&i| match config.joints {
            KnnJoints::All => true,
            KnnJoints::Lower => {
                let joint = names[i].split('.').next().unwrap_or("");
                CanonicalJoint::LOWER7.iter().any(|j| j.name() == joint)
            }
        })
        .collect();
    let scale: Vec<f64> = used
        .iter()
        .map(|&c| {
            if config.standardize {
                1.0 / std[c]
            } else {
                1.0
            }
        })
        .collect();
    let used_names: Vec<&str> = used.iter().map(|&c| names[c].as_str()).collect();
    let mut knn = Knn {
        joints: knn::joint_groups(&used_names),
        columns: used,
        scale,
        band: config.band,
        thresholds: Vec::new(),
        references: Vec::new(),
    };
    type Clip<'a> = &'a (Selected, Vec<f64>, Vec<String>);
    let mut cells: BTreeMap<(&str, &str), Vec<Clip>> = BTreeMap::new();
    for c in clips {
        cells
            .entry((c.0.action.as_str(), c.0.style.as_str()))
            .or_default()
            .push(c);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
    for ((action, style), mut list) in cells {
        list.shuffle(&mut rng);
        if config.per_cell > 0 {
            list.truncate(config.per_cell);
        }
        for (s, rows, columns) in list {
            knn.references.push(Reference {
                action: action.to_string(),
                style: style.to_string(),
                file: s.name(),
                // Three decimals (of a standard deviation, when standardised) are plenty,
                // and keep the model file small.
                rows: knn
                    .prepare(rows, columns.len())
                    .into_iter()
                    .map(|v| (v * 1000.0).round() / 1000.0)
                    .collect(),
            });
        }
    }
    knn.calibrate();
    Ok(knn)
}
