//! Training the thesis's other classifiers beside the HMMs: the nearest-neighbour references
//! ([`Knn`]) and the neural forest ([`Forest`]), from the same selected, preprocessed training
//! clips (`[knn]` and `[forest]` in a training config).

use std::collections::BTreeMap;

use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::dataset::selection::Selected;
use crate::model::forest::{self, ClassData, Forest, ForestConfig};
use crate::model::knn::{self, Knn, Reference};
use crate::skeleton::canonical::CanonicalJoint;

/// `[restyle]` in a training config: which style differences Γ to build (METHOD.md §4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RestyleConfig {
    /// Style pairs `[from, to]`.
    #[serde(default = "style_pairs")]
    pub pairs: Vec<[String; 2]>,
    /// Also build each pair's reverse.
    #[serde(default = "yes")]
    pub both_directions: bool,
    /// How takes are aligned: `cycle` (Γ per gait phase, from the left foot's contacts),
    /// `piecewise` (one template timeline cut at `critical`) or `dtw` (matched frame by frame
    /// to the first source take).
    #[serde(default)]
    pub alignment: Alignment,
    /// Phase bins per gait cycle (cycle alignment).
    #[serde(default = "bins")]
    pub bins: usize,
    /// Where takes are cut (piecewise alignment).
    #[serde(default = "critical")]
    pub critical: crate::restyle::align::Critical,
    /// Low-pass cutoff for Γ, Hz.
    #[serde(default = "restyle_cutoff")]
    pub cutoff_hz: f64,
    /// DTW alignment's Sakoe-Chiba band, as a fraction of the longer take.
    #[serde(default = "dtw_band")]
    pub dtw_band: f64,
    /// Canonical joints changed (default: spine, chest, arms, legs).
    #[serde(default = "restyle_joints")]
    pub joints: Vec<String>,
    /// Most pairs of takes averaged per Γ.
    #[serde(default = "restyle_pairs_max")]
    pub max_pairs: usize,
    /// Also train the ANN transfer networks (one next-frame network over the changed joints'
    /// poses per action and style of the pairs; with `[forest]`'s settings, or its defaults).
    #[serde(default)]
    pub forest: bool,
}

/// How Γ's takes are aligned.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Alignment {
    /// Per gait cycle, by phase.
    #[default]
    Cycle,
    /// One template timeline, cut at critical features.
    Piecewise,
    /// Dynamic time warping onto the first source take.
    Dtw,
}

fn dtw_band() -> f64 {
    0.2
}

fn bins() -> usize {
    64
}

fn style_pairs() -> Vec<[String; 2]> {
    [
        ["masculine", "feminine"],
        ["young", "old"],
        ["tired", "energetic"],
    ]
    .iter()
    .map(|[a, b]| [a.to_string(), b.to_string()])
    .collect()
}
fn critical() -> crate::restyle::align::Critical {
    crate::restyle::align::Critical::Minimum
}
fn restyle_cutoff() -> f64 {
    3.0
}
fn restyle_joints() -> Vec<String> {
    crate::restyle::additive::DEFAULT_JOINTS
        .iter()
        .map(|s| s.to_string())
        .collect()
}
fn restyle_pairs_max() -> usize {
    64
}

impl RestyleConfig {
    /// What is wrong with the settings.
    pub fn problems(&self) -> Vec<String> {
        let mut p = Vec::new();
        for j in &self.joints {
            if crate::skeleton::canonical::CanonicalJoint::from_name(j).is_none() {
                p.push(format!("restyle.joints: {j:?} is not a canonical joint"));
            }
        }
        if !(self.cutoff_hz > 0.0 && self.cutoff_hz.is_finite()) {
            p.push("restyle.cutoff_hz must be positive".into());
        }
        if !(0.0..=1.0).contains(&self.dtw_band) {
            p.push("restyle.dtw_band must be in [0, 1]".into());
        }
        if !(8..=1024).contains(&self.bins) {
            p.push("restyle.bins must be in [8, 1024]".into());
        }
        if self.pairs.iter().any(|[a, b]| a == b) {
            p.push("restyle.pairs: a pair names one style twice".into());
        }
        p
    }
}

/// Builds Γ for every action and configured pair from the training clips (`(action, style,
/// path)`); pairs without takes on both sides are skipped.
pub fn build_restyle(
    config: &RestyleConfig,
    forest: &ForestConfig,
    clips: &[&Selected],
    maps: &crate::skeleton::canonical::CanonicalMaps,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Restyle, String> {
    use crate::clip::Clip;
    use crate::restyle::additive::{self, BuildSettings};
    let read: Vec<(&Selected, Clip)> = clips
        .iter()
        .filter_map(|s| Clip::read(&s.path).ok().map(|c| (*s, c)))
        .collect();
    let Some((_, first)) = read.first() else {
        return Ok(Restyle::default());
    };
    let skeleton = first.skeleton.clone();
    let map = maps.resolve(&skeleton).map_err(|e| e.to_string())?;
    let joints: Vec<usize> = config
        .joints
        .iter()
        .filter_map(|n| crate::skeleton::canonical::CanonicalJoint::from_name(n))
        .filter_map(|j| map.get(j))
        .collect();
    // Performers' skeletons differ in their offsets; Γ needs only the same joints and channels.
    let same_layout = |other: &crate::skeleton::Skeleton| other.same_layout(&skeleton);
    let settings = BuildSettings {
        critical: config.critical,
        cutoff_hz: config.cutoff_hz,
        max_pairs: config.max_pairs,
    };
    let mut pairs: Vec<(String, String)> = Vec::new();
    for [a, b] in &config.pairs {
        pairs.push((a.clone(), b.clone()));
        if config.both_directions {
            pairs.push((b.clone(), a.clone()));
        }
    }
    let mut actions: Vec<&str> = read.iter().map(|(s, _)| s.action.as_str()).collect();
    actions.sort();
    actions.dedup();
    let mut out = Vec::new();
    for action in actions {
        for (from, to) in &pairs {
            let of = |style: &str| -> Vec<&crate::frame::Motion> {
                read.iter()
                    .filter(|(s, c)| {
                        s.action == action && s.style == style && same_layout(&c.skeleton)
                    })
                    .map(|(_, c)| &c.motion)
                    .collect()
            };
            let built = match config.alignment {
                Alignment::Piecewise => additive::build(
                    &skeleton,
                    &joints,
                    &of(from),
                    &of(to),
                    (action, from, to),
                    &settings,
                ),
                Alignment::Dtw => additive::build_dtw(
                    &skeleton,
                    &joints,
                    &of(from),
                    &of(to),
                    (action, from, to),
                    &settings,
                    config.dtw_band,
                ),
                Alignment::Cycle => crate::restyle::cycle::build_cycle(
                    &skeleton,
                    &map,
                    &joints,
                    &of(from),
                    &of(to),
                    (action, from, to),
                    config.bins,
                    config.cutoff_hz,
                ),
            };
            if let Some(d) = built {
                out.push(d);
            }
        }
    }
    let pose_forest = if config.forest {
        let styles: Vec<&String> = pairs.iter().flat_map(|(a, b)| [a, b]).collect();
        let takes: Vec<(&str, &str, &crate::frame::Motion)> = read
            .iter()
            .filter(|(s, c)| styles.contains(&&s.style) && same_layout(&c.skeleton))
            .map(|(s, c)| (s.action.as_str(), s.style.as_str(), &c.motion))
            .collect();
        crate::restyle::forest::PoseForest::train(forest, &skeleton, &joints, &takes, progress)
    } else {
        None
    };
    Ok(Restyle {
        deltas: out,
        forest: pose_forest,
    })
}

/// What `[restyle]` trains.
#[derive(Debug, Default)]
pub struct Restyle {
    /// Γ per action and pair.
    pub deltas: Vec<crate::restyle::additive::StyleDelta>,
    /// The ANN transfer networks, when asked for.
    pub forest: Option<crate::restyle::forest::PoseForest>,
}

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
pub fn build_knn(
    config: &KnnConfig,
    clips: &[(Selected, Vec<f64>, Vec<String>)],
    names: &[String],
    std: &[f64],
) -> Knn {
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
                file: s
                    .path
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default(),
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
    knn
}

/// The forest from the training clips' standardised rows (`dim` wide): one network per action
/// and per (action, style) that has clips.
pub fn build_forest(
    config: &ForestConfig,
    clips: &[(String, String, Vec<f64>)],
    dim: usize,
    standardisation: (Vec<f64>, Vec<f64>),
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Forest {
    let mut classes: Vec<ClassData> = Vec::new();
    let actions: Vec<&String> = {
        let mut a: Vec<&String> = clips.iter().map(|c| &c.0).collect();
        a.sort();
        a.dedup();
        a
    };
    for action in actions {
        let of_action: Vec<&(String, String, Vec<f64>)> =
            clips.iter().filter(|c| &c.0 == action).collect();
        classes.push(ClassData {
            action: None,
            name: action.clone(),
            sequences: of_action.iter().map(|c| c.2.as_slice()).collect(),
        });
        let mut styles: Vec<&String> = of_action.iter().map(|c| &c.1).collect();
        styles.sort();
        styles.dedup();
        for style in styles {
            classes.push(ClassData {
                action: Some(action.clone()),
                name: style.clone(),
                sequences: of_action
                    .iter()
                    .filter(|c| &c.1 == style)
                    .map(|c| c.2.as_slice())
                    .collect(),
            });
        }
    }
    forest::train(&classes, dim, config, standardisation, progress)
}
