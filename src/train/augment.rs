//! Training-time augmentation (`[augment]`): more clips from each training clip of the action
//! classes (the background's distractors are not augmented), so that the models see performers
//! the data do not have.
//!
//! - **Speed**: the clip played faster or slower (its frame time divided by the factor, then
//!   resampled to the model rate like any clip): a slower run is still a run, with its flight
//!   phases, and a brisker walk still a walk.
//! - **Mirror**: left and right swapped, on the feature rows of the positional kinds (position,
//!   velocity): every `left_…` column trades places with its `right_…` twin, and each column
//!   along the body's right axis (`….pos_right`, `….vel_right`) changes sign. That is exactly
//!   the rows a mirrored performer gives, without mirroring rotations rig by rig.

use serde::{Deserialize, Serialize};

use crate::clip::Clip;

/// Which augmented copies each training clip adds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct AugmentConfig {
    /// Speed factors (> 0, not 1): each clip is also trained played this many times as fast.
    #[serde(default)]
    pub speeds: Vec<f64>,
    /// Also train every clip (and every speed copy) mirrored left to right.
    #[serde(default)]
    pub mirror: bool,
}

impl AugmentConfig {
    /// What is wrong with `[augment]`; `positional` says whether the features are of a
    /// positional kind (mirroring needs one).
    pub fn problems(&self, positional: bool) -> Vec<String> {
        let mut problems = Vec::new();
        if self
            .speeds
            .iter()
            .any(|&s| !(s > 0.0 && s.is_finite()) || s == 1.0)
        {
            problems.push("augment.speeds must be positive, finite and not 1".into());
        }
        if self.mirror && !positional {
            problems.push(
                "augment.mirror needs position or velocity features (it mirrors feature rows)"
                    .into(),
            );
        }
        problems
    }

    /// The clip and its speed copies, in order: the clip first.
    pub fn speed_copies(&self, clip: &Clip) -> Vec<Clip> {
        let mut out = vec![clip.clone()];
        for &speed in &self.speeds {
            let mut copy = clip.clone();
            copy.motion = clip
                .motion
                .with_frame_time(clip.motion.frame_time() / speed);
            out.push(copy);
        }
        out
    }
}

/// How to mirror rows of `columns`: for each output column, the input column it takes and
/// whether its sign flips.
pub fn mirror_plan(columns: &[String]) -> Vec<(usize, bool)> {
    let twin = |name: &str| -> Option<String> {
        if let Some(rest) = name.strip_prefix("left_") {
            Some(format!("right_{rest}"))
        } else {
            name.strip_prefix("right_")
                .map(|rest| format!("left_{rest}"))
        }
    };
    columns
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let from = twin(name)
                .and_then(|t| columns.iter().position(|c| *c == t))
                .unwrap_or(i);
            let flips = name.ends_with(".pos_right") || name.ends_with(".vel_right");
            (from, flips)
        })
        .collect()
}

/// `rows` (row after row, `plan.len()` wide) mirrored by `plan`.
pub fn mirror_rows(rows: &[f64], plan: &[(usize, bool)]) -> Vec<f64> {
    let mut out = Vec::with_capacity(rows.len());
    for row in rows.chunks_exact(plan.len().max(1)) {
        out.extend(
            plan.iter()
                .map(|&(from, flips)| if flips { -row[from] } else { row[from] }),
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mirroring_swaps_twins_and_flips_the_right_axis_and_twice_is_the_identity() {
        let columns: Vec<String> = [
            "left_foot.vel_right",
            "left_foot.vel_up",
            "right_foot.vel_right",
            "right_foot.vel_up",
            "head.vel_right",
            "root.speed",
        ]
        .map(String::from)
        .to_vec();
        let plan = mirror_plan(&columns);
        let rows = [
            1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 11.0, 12.0,
        ];
        let mirrored = mirror_rows(&rows, &plan);
        assert_eq!(
            mirrored,
            [
                -3.0, 4.0, -1.0, 2.0, -5.0, 6.0, -9.0, 10.0, -7.0, 8.0, -11.0, 12.0
            ]
        );
        assert_eq!(mirror_rows(&mirrored, &plan), rows);
    }

    #[test]
    fn speeds_must_be_positive_and_mirroring_positional() {
        let bad = AugmentConfig {
            speeds: vec![0.0, 1.0],
            mirror: true,
        };
        assert_eq!(bad.problems(false).len(), 2);
        let good = AugmentConfig {
            speeds: vec![0.8, 1.25],
            mirror: true,
        };
        assert!(good.problems(true).is_empty());
    }
}
