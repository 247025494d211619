//! How a clip becomes feature rows before encoding ([`PreprocessConfig`], stored in the model
//! file): resampled to the model's rate, low-pass filtered, features extracted; and the check
//! that a skeleton gives the model's feature columns.

use serde::{Deserialize, Serialize};

use crate::clip::Clip;
use crate::frame::nominal_fps;
use crate::skeleton::canonical::CanonicalMaps;
use crate::transforms::features::{FeatureConfig, FeatureExtractor};
use crate::transforms::filter::{self, FilterConfig};
use crate::transforms::resample;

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
        let map = maps.resolve_with(&clip.skeleton, Some(&clip.motion))?;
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

#[cfg(test)]
mod tests {
    use super::*;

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
