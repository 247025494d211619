//! Building a [`Segmenter`] from a model: its action and style models with their training
//! scores, the composite decoder over them, and the fixed buffers the per-frame path reuses.

use std::sync::Arc;

use super::decoder::Decoder;
use super::online::OnlineScores;
use super::part_stage::PartStage;
use super::{InputCounts, SegmentError, Segmenter, SegmenterConfig};
use crate::model::hmm::{Hmm, OnlineForward};
use crate::recognizer::{PreprocessError, Recognizer};
use crate::skeleton::Skeleton;
use crate::skeleton::canonical::CanonicalMaps;
use crate::transforms::bounds::{Bounds, ValueLimits};
use crate::transforms::features::FeatureExtractor;
use crate::transforms::filter::ChannelFilter;
use crate::transforms::gap::GapBridge;

/// The background and each action's model, with what the segmenter keeps beside them.
struct Models {
    models: Vec<Arc<Hmm>>,
    names: Vec<String>,
    /// Shortest segment per model, in observation frames (0: background).
    min_frames: Vec<u64>,
    styles: Vec<Vec<(String, Arc<Hmm>)>>,
    familiar: Vec<Vec<f64>>,
    style_familiar: Vec<Vec<Vec<f64>>>,
    /// Mean training length of each model's samples, in observation frames (0: background).
    mean_frames: Vec<f64>,
}

impl Models {
    fn of(recognizer: &Recognizer, background: &Arc<Hmm>, config: &SegmenterConfig) -> Models {
        let mut m = Models {
            models: vec![background.clone()],
            names: vec!["background".to_string()],
            min_frames: vec![0],
            styles: vec![Vec::new()],
            familiar: vec![Vec::new()],
            style_familiar: vec![Vec::new()],
            mean_frames: vec![0.0],
        };
        for action in &recognizer.actions {
            let styles = recognizer.styles.get(&action.name);
            m.familiar.push(action.familiar.clone());
            m.style_familiar.push(styles.map_or_else(Vec::new, |list| {
                list.iter().map(|s| s.familiar.clone()).collect()
            }));
            m.models.push(action.hmm.clone());
            m.names.push(action.name.clone());
            let lengths = recognizer.info.sample_frames.get(&action.name);
            let shortest = lengths.map_or(10, |s| s[0]);
            m.min_frames
                .push(((shortest as f64 * config.min_fraction).round() as u64).max(1));
            m.mean_frames.push(lengths.map_or(0.0, |s| s[1] as f64));
            m.styles.push(styles.map_or_else(Vec::new, |list| {
                list.iter()
                    .map(|s| (s.name.clone(), s.hmm.clone()))
                    .collect()
            }));
        }
        m
    }

    /// The decoder's paths (the background, then each action's own model and, with
    /// `style_paths`, its style models, entered only from the action's) and the decoder.
    fn decoder(&self, config: &SegmenterConfig, fps: f64) -> (Vec<Arc<Hmm>>, Decoder) {
        let mut paths = vec![self.models[0].clone()];
        let (mut group, mut path_min, mut enterable) = (vec![0], vec![0], vec![true]);
        for a in 1..self.models.len() {
            paths.push(self.models[a].clone());
            group.push(a);
            path_min.push(self.min_frames[a]);
            enterable.push(true);
            if config.style_paths {
                for (_, hmm) in &self.styles[a] {
                    paths.push(hmm.clone());
                    group.push(a);
                    path_min.push(self.min_frames[a]);
                    enterable.push(false);
                }
            }
        }
        let decoder = Decoder::grouped(
            &paths,
            &group,
            &enterable,
            &path_min,
            config.enter_log_prob,
            config.exit_log_prob,
            (
                config.switch_log_prob,
                (config.switch_after_s * fps).round() as u64,
            ),
        );
        (paths, decoder)
    }
}

impl Segmenter {
    /// Holds frames to `limits` (default [`ValueLimits::default`]): a frame with a value
    /// beyond them is dropped and counted (`out_of_range`).
    pub fn with_value_limits(mut self, limits: ValueLimits) -> Self {
        self.bounds.set(limits);
        self
    }

    /// Whether a segmenter can be built for `recognizer` on `skeleton` (see [`Self::new`]'s
    /// errors), without building one.
    pub fn check(
        recognizer: &Recognizer,
        skeleton: &Skeleton,
        maps: &CanonicalMaps,
    ) -> Result<(), SegmentError> {
        Self::parts(recognizer, skeleton, maps).map(|_| ())
    }

    /// The parts that depend on the skeleton, checked: the background model, the feature
    /// extractor (its columns the model's) and the filter.
    fn parts<'a>(
        recognizer: &'a Recognizer,
        skeleton: &Skeleton,
        maps: &CanonicalMaps,
    ) -> Result<(&'a Arc<Hmm>, FeatureExtractor, ChannelFilter), SegmentError> {
        let background = recognizer
            .background
            .as_ref()
            .ok_or(SegmentError::NoBackground)?;
        let pre = &recognizer.preprocess;
        let map = maps.resolve(skeleton).map_err(PreprocessError::from)?;
        let features = FeatureExtractor::new(&pre.features, skeleton, &map, pre.fps)
            .map_err(PreprocessError::from)?;
        let names: Vec<&str> = features.columns().iter().map(|c| c.name.as_str()).collect();
        crate::recognizer::check_columns(&recognizer.columns, &names)?;
        let filter = pre
            .filter
            .build(skeleton, pre.fps)
            .map_err(PreprocessError::from)?;
        Ok((&background.hmm, features, filter))
    }

    /// A segmenter for streams of `skeleton` at the model's rate.
    pub fn new(
        recognizer: &Recognizer,
        skeleton: &Skeleton,
        maps: &CanonicalMaps,
        config: SegmenterConfig,
    ) -> Result<Segmenter, SegmentError> {
        let (background, features, filter) = Self::parts(recognizer, skeleton, maps)?;
        let config = config.scaled(recognizer.penalty_scale);
        let pre = &recognizer.preprocess;
        let m = Models::of(recognizer, background, &config);
        let (paths, decoder) = m.decoder(&config, pre.fps);
        let columns = features.columns().len();
        let dim = recognizer.encoder.dim(columns);
        let capacity = (config.max_segment_s * pre.fps).ceil().max(2.0) as u64;
        let most_styles = m.styles.iter().map(Vec::len).max().unwrap_or(0);
        let channels = skeleton.channel_count();
        Ok(Segmenter {
            forwards: m.models.iter().map(|h| OnlineForward::new(h)).collect(),
            style_forwards: m
                .styles
                .iter()
                .map(|list| list.iter().map(|(_, h)| OnlineForward::new(h)).collect())
                .collect(),
            online: Some(OnlineScores::new(&m.models, &m.styles, capacity, &decoder)),
            decisions: [0; 2],
            scores: vec![0.0; m.models.len()],
            style_scores: vec![0.0; most_styles],
            likelihoods: vec![0.0; m.models.len()],
            models: m.models,
            paths,
            names: m.names,
            styles: m.styles,
            familiar: m.familiar,
            style_familiar: m.style_familiar,
            mean_frames: m.mean_frames,
            filter,
            features,
            encoder: recognizer.encoder.clone(),
            decoder,
            config,
            fps: pre.fps,
            filtered: vec![0.0; channels],
            row: vec![0.0; columns],
            obs: Vec::with_capacity(dim),
            dim,
            ring: vec![0.0; capacity as usize * dim],
            capacity,
            emitted: None,
            committed: None,
            onset: None,
            pending: None,
            frames: 0,
            lag: pre
                .filter
                .group_delay_frames(pre.fps)
                .map_or(0, |d| d.round() as u64),
            counts: InputCounts::default(),
            previous: vec![f64::NAN; channels],
            obs_first: vec![0; capacity as usize],
            obs_last: vec![0; capacity as usize],
            part: PartStage::new(recognizer, skeleton, maps, capacity),
            own_styles: recognizer.style_part.is_none(),
            last_number: None,
            next_number: 0,
            max_gap: (config.bridge_gap_s.max(0.0) * pre.fps).round() as u64,
            bridge: GapBridge::new(skeleton),
            bounds: Bounds::new(skeleton, ValueLimits::default()),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The default model and a shipped walk.
    fn default_model_and_walk() -> (Recognizer, crate::clip::Clip) {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let model = Recognizer::load(&root.join("models/default.motif")).unwrap();
        let clip =
            crate::clip::Clip::read(root.join("replay/bandai/dataset-2_walk_masculine_002.bvh.gz"))
                .unwrap();
        (model, clip)
    }

    /// Performers on one model read one copy of its HMMs: a second segmenter built from the
    /// same recognizer holds the same models, not copies (256 copies did not stay in cache).
    #[test]
    fn segmenters_of_one_recognizer_share_its_models() {
        let (model, clip) = default_model_and_walk();
        let maps = CanonicalMaps::builtin();
        let build =
            || Segmenter::new(&model, &clip.skeleton, &maps, SegmenterConfig::default()).unwrap();
        let (a, b) = (build(), build());
        assert_eq!(a.models.len(), 3, "background, run, walk");
        assert!(
            a.paths.len() > a.models.len(),
            "style paths are on by default"
        );
        let same = |x: &[Arc<Hmm>], y: &[Arc<Hmm>]| {
            x.len() == y.len() && x.iter().zip(y).all(|(x, y)| Arc::ptr_eq(x, y))
        };
        assert!(same(&a.models, &b.models));
        assert!(same(&a.paths, &b.paths));
        // Index 0 is the background, which has no styles.
        for (x, y) in a.styles.iter().zip(&b.styles).skip(1) {
            let hmms =
                |l: &[(String, Arc<Hmm>)]| l.iter().map(|(_, h)| h.clone()).collect::<Vec<_>>();
            assert!(!x.is_empty() && same(&hmms(x), &hmms(y)));
        }
        // The decoder's paths are the recognizer's models themselves.
        let background = &model.background.as_ref().unwrap().hmm;
        assert!(Arc::ptr_eq(&a.paths[0], background));
    }

    /// An observation inside an action leaves its online scores' step for later, and
    /// `spare` runs it (the same results either way: `tests/segment_decisions.rs`).
    #[test]
    fn an_observations_online_step_waits_for_spare_time() {
        let (model, clip) = default_model_and_walk();
        let motion =
            crate::transforms::resample::resample(&clip.skeleton, &clip.motion, 30.0).unwrap();
        let maps = CanonicalMaps::builtin();
        let mut s =
            Segmenter::new(&model, &clip.skeleton, &maps, SegmenterConfig::default()).unwrap();
        let due = |s: &Segmenter| s.online.as_ref().is_some_and(|o| o.is_due());
        let mut waited = 0;
        for frame in motion.frames() {
            s.process(frame, |_, _| {});
            if due(&s) {
                waited += 1;
                s.spare();
                assert!(!due(&s), "spare ran the step");
            }
        }
        // The walk is an action for most of the clip's observations.
        assert!(waited > motion.len() / 2, "{waited} of {}", motion.len());
    }
}
