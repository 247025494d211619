//! Familiarity: how a clip's score under the winning class's model compares with the scores
//! of that class's own training clips.
//!
//! `confidence` says how much better the winner explains a clip than its rivals do; it is near 1
//! for right and wrong answers alike, and says nothing about whether the clip is like anything
//! the model was trained on (a performer it never saw, say). Familiarity does: the share of the
//! class's training clips whose per-frame log-likelihood (the score classes are decided by) is
//! at or below the clip's. Training stores the scores ([`TrainingScores`], model file format 4).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// Below this familiarity a clip is reported as unlike the class's training clips: it scored
/// lower than 99% of them.
pub const UNFAMILIAR: f64 = 0.01;

/// The share of `training` (ascending per-frame scores of a class's training clips) at or
/// below `score`, or `None` if there are none.
pub fn familiarity(training: &[f64], score: f64) -> Option<f64> {
    if training.is_empty() {
        return None;
    }
    let below = training.partition_point(|&s| s <= score);
    Some(below as f64 / training.len() as f64)
}

/// The per-frame log-likelihood of every training clip of a class under that class's model,
/// ascending, as the model file stores them.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainingScores {
    /// Action class → scores.
    pub actions: BTreeMap<String, Vec<f64>>,
    /// Action class → style → scores.
    pub styles: BTreeMap<String, BTreeMap<String, Vec<f64>>>,
}

impl TrainingScores {
    /// No class has scores.
    pub fn is_empty(&self) -> bool {
        self.actions.is_empty() && self.styles.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_share_of_training_scores_at_or_below() {
        let training = [-4.0, -3.0, -3.0, -0.5];
        assert_eq!(familiarity(&[], 0.0), None, "no training scores");
        assert_eq!(familiarity(&training, -5.0), Some(0.0));
        assert_eq!(
            familiarity(&training, -3.0),
            Some(0.75),
            "ties count as at or below"
        );
        assert_eq!(familiarity(&training, -2.0), Some(0.75));
        assert_eq!(familiarity(&training, 0.0), Some(1.0));
    }
}
