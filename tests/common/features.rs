//! Feature rows of the shipped replay clips, for the feature tests.

use motif::clip::Clip;
use motif::skeleton::canonical::CanonicalMaps;
use motif::transforms::features::{FeatureConfig, FeatureExtractor};

/// A clip of `replay/` (`bandai/dataset-2_walk_masculine_002.bvh.gz`).
pub fn replay(name: &str) -> Clip {
    Clip::read(super::repo().join("replay").join(name)).unwrap()
}

/// Every feature row of `clip` under `config`, with the column names.
pub fn feature_rows(clip: &Clip, config: &FeatureConfig) -> (Vec<String>, Vec<Vec<f64>>) {
    let map = CanonicalMaps::builtin().resolve(&clip.skeleton).unwrap();
    let fps = motif::frame::nominal_fps(clip.motion.fps());
    let mut extractor = FeatureExtractor::new(config, &clip.skeleton, &map, fps).unwrap();
    let names = extractor.columns().iter().map(|c| c.name.clone()).collect();
    let mut row = vec![0.0; extractor.columns().len()];
    let mut rows = Vec::new();
    for frame in clip.motion.frames() {
        if extractor.process(frame, &mut row) {
            rows.push(row.clone());
        }
    }
    (names, rows)
}
