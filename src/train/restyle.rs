//! The style differences Γ and the ANN transfer networks (`[restyle]` in a training config;
//! METHOD.md §4), from the training clips of each action in each style pair.

use serde::{Deserialize, Serialize};

use super::error::{TrainError, checked};
use crate::dataset::selection::Selected;
use crate::model::forest::ForestConfig;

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
    /// Each (from, to) pair Γ is built for: the configured pairs, and with `both_directions`
    /// each one reversed after it.
    pub fn directed_pairs(&self) -> Vec<(String, String)> {
        let mut pairs = Vec::new();
        for [a, b] in &self.pairs {
            pairs.push((a.clone(), b.clone()));
            if self.both_directions {
                pairs.push((b.clone(), a.clone()));
            }
        }
        pairs
    }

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
pub fn fit(
    config: &RestyleConfig,
    forest: &ForestConfig,
    clips: &[&Selected],
    maps: &crate::skeleton::canonical::CanonicalMaps,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Restyle, TrainError> {
    checked("restyle", config.problems())?;
    // The transfer networks are trained with the forest's settings.
    if config.forest {
        checked("forest", forest.problems())?;
    }
    use crate::clip::Clip;
    use crate::restyle::additive::BuildSettings;
    let read: Vec<(&Selected, Clip)> = clips
        .iter()
        .filter_map(|s| s.read().ok().map(|c| (*s, c)))
        .collect();
    let pairs = config.directed_pairs();
    // The skeleton Γ is built on: the first clip in a style of the pairs. Clips without those
    // styles (CMU's or HDM05's beside Bandai's in one config) may be on another rig.
    let styled = |s: &Selected| pairs.iter().any(|(a, b)| s.style == *a || s.style == *b);
    let Some((_, first)) = read.iter().find(|(s, _)| styled(s)) else {
        return Ok(Restyle::default());
    };
    let skeleton = first.skeleton.clone();
    let map = maps.resolve(&skeleton).map_err(|e| TrainError::Clip {
        path: "restyle".into(),
        message: e.to_string(),
    })?;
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
            let built = build_pair(
                config,
                (&skeleton, &map, &joints),
                (&of(from), &of(to)),
                (action, from, to),
                &settings,
            );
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

fn yes() -> bool {
    true
}

/// Γ for one action and pair of styles, by the configured alignment.
fn build_pair(
    config: &RestyleConfig,
    (skeleton, map, joints): (
        &crate::skeleton::Skeleton,
        &crate::skeleton::canonical::CanonicalMap,
        &[usize],
    ),
    (from_takes, to_takes): (&[&crate::frame::Motion], &[&crate::frame::Motion]),
    key: (&str, &str, &str),
    settings: &crate::restyle::additive::BuildSettings,
) -> Option<crate::restyle::additive::StyleDelta> {
    use crate::restyle::additive;
    match config.alignment {
        Alignment::Piecewise => {
            additive::build(skeleton, joints, from_takes, to_takes, key, settings)
        }
        Alignment::Dtw => additive::build_dtw(
            skeleton,
            joints,
            from_takes,
            to_takes,
            key,
            settings,
            config.dtw_band,
        ),
        Alignment::Cycle => crate::restyle::cycle::build_cycle(
            skeleton,
            map,
            joints,
            from_takes,
            to_takes,
            key,
            config.bins,
            config.cutoff_hz,
        ),
    }
}
