//! The style part's stage in a stream ([`mod@crate::recognizer::part`]): beside the
//! segmenter's own features, the part's features of the same filtered frame, encoded by the
//! part's encoder and kept in a ring of their own (slot for slot with the segmenter's), so that
//! a segment's style is named by the part's style models over the segment's own frames. On a
//! skeleton the part's features refuse, there is no part stage and segments carry no style.

use std::sync::Arc;

use super::online::score_at_once;
use crate::model::hmm::{Hmm, OnlineForward};
use crate::model::logmath::softmax_share;
use crate::recognizer::params::Encoder;
use crate::recognizer::{self, Recognizer};
use crate::skeleton::Skeleton;
use crate::skeleton::canonical::CanonicalMaps;
use crate::transforms::features::FeatureExtractor;

/// The style part's features, ring and style models, per segmenter action.
#[derive(Debug, Clone)]
pub(super) struct PartStage {
    features: FeatureExtractor,
    encoder: Encoder,
    row: Vec<f64>,
    obs: Vec<f64>,
    dim: usize,
    ring: Vec<f64>,
    capacity: u64,
    /// Style models by segmenter action index (0, the background, has none).
    pub(super) styles: Vec<Vec<(String, Arc<Hmm>)>>,
    familiar: Vec<Vec<Vec<f64>>>,
    forwards: Vec<Vec<OnlineForward>>,
    /// The last decision's style scores.
    pub(super) scores: Vec<f64>,
}

/// A style named by the part: index, confidence, familiarity.
pub(super) type Named = (Option<usize>, Option<f64>, Option<f64>);

impl PartStage {
    /// The stage for `recognizer`'s style part on `skeleton`, for a ring of `capacity`
    /// observations; `None` without a part, or when its features refuse the skeleton.
    pub(super) fn new(
        recognizer: &Recognizer,
        skeleton: &Skeleton,
        maps: &CanonicalMaps,
        capacity: u64,
    ) -> Option<PartStage> {
        let part = recognizer.style_part.as_deref()?;
        let pre = &part.preprocess;
        let map = maps.resolve(skeleton).ok()?;
        let features = FeatureExtractor::new(&pre.features, skeleton, &map, pre.fps).ok()?;
        let names: Vec<&str> = features.columns().iter().map(|c| c.name.as_str()).collect();
        recognizer::check_columns(&part.columns, &names).ok()?;
        let columns = names.len();
        let dim = part.encoder.dim(columns);
        let mut styles = vec![Vec::new()];
        let mut familiar = vec![Vec::new()];
        for action in &recognizer.actions {
            let list = part.styles.get(&action.name).map_or(&[][..], Vec::as_slice);
            styles.push(
                list.iter()
                    .map(|s| (s.name.clone(), s.hmm.clone()))
                    .collect::<Vec<_>>(),
            );
            familiar.push(list.iter().map(|s| s.familiar.clone()).collect());
        }
        let forwards = styles
            .iter()
            .map(|list| list.iter().map(|(_, h)| OnlineForward::new(h)).collect())
            .collect();
        let most = styles.iter().map(Vec::len).max().unwrap_or(0);
        Some(PartStage {
            features,
            encoder: part.encoder.clone(),
            row: vec![0.0; columns],
            obs: Vec::with_capacity(dim),
            dim,
            ring: vec![0.0; capacity as usize * dim],
            capacity,
            styles,
            familiar,
            forwards,
            scores: vec![0.0; most],
        })
    }

    /// Takes the filtered frame into ring slot `slot` when the segmenter's features gave an
    /// observation for it (`ready`); the part's extractor sees every frame the segmenter's
    /// does, so the two stay in step. Allocates nothing.
    pub(super) fn process(&mut self, filtered: &[f64], ready: bool, slot: usize) {
        let got = self.features.process(filtered, &mut self.row);
        if got && ready {
            self.obs.clear();
            self.encoder.encode(&self.row, &mut self.obs);
            let at = slot * self.dim;
            self.ring[at..at + self.dim].copy_from_slice(&self.obs);
        }
    }

    /// Forgets the stream.
    pub(super) fn reset(&mut self) {
        self.features.reset();
    }

    /// The style of a segment of `action` over ring observations `[start, end]`. Allocates
    /// nothing.
    pub(super) fn name(&mut self, action: usize, start: u64, end: u64) -> Named {
        let n = self.styles[action].len();
        if n == 0 {
            return (None, None, None);
        }
        let ring = (self.ring.as_slice(), self.dim, self.capacity);
        for s in 0..n {
            let (hmm, forward) = (&self.styles[action][s].1, &mut self.forwards[action][s]);
            self.scores[s] = score_at_once(hmm, forward, ring, start, end);
        }
        let best = (0..n).fold(0, |b, s| {
            if self.scores[s] > self.scores[b] {
                s
            } else {
                b
            }
        });
        (
            Some(best),
            Some(softmax_share(&self.scores[..n], best)),
            recognizer::familiarity(&self.familiar[action][best], self.scores[best]),
        )
    }
}
