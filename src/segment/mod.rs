//! Online segmentation (METHOD.md §2, thesis §4.3.1): frames in, `onset` and `segment`
//! events out, with bounded work per frame.
//!
//! [`Segmenter`] is a synchronous stage built once from a [`Recognizer`](crate::recognizer::Recognizer) that has a background
//! model. Per frame: causal low-pass filter (if the model has one; the default model has none,
//! see `config/train/default.toml`) → features → encoder → one step of the composite decoder
//! ([`decoder`]: Viterbi over background + action HMMs, by token passing; beside each action
//! model, a path through each of its style models, reached from the action's own model after
//! `switch_after_s`, so a segment is not cut where one style departs from the action's
//! average; `SegmenterConfig::style_paths`). The background may
//! carry an outlier state (training config `model.outlier`) that keeps random motion and
//! glitches out of the actions. Events:
//! - `onset` when the best path has been inside an action for `onset_s` seconds;
//! - `segment` when the best path has been back in the background for `decision_delay_s` after
//!   leaving an action (or at [`Segmenter::flush`] when the stream ends inside one). Its action
//!   is the decoder's; its style is decided over the segment's own frames (kept in a ring
//!   buffer) by the action's style models, by per-frame log-likelihood; confidences are the
//!   softmax of the per-frame log-likelihoods of the rival models over those frames. A
//!   segment is final: once it is emitted, the decoder drops every path that contradicts it
//!   ([`decoder::Decoder::commit`]), so the best path cannot later run through its end and
//!   swallow the segments after it.
//!
//! Frame numbers are the input stream's (at the model's rate; resample first otherwise): given
//! by the source with [`Segmenter::process_numbered`], or counted by [`Segmenter::process`]. A
//! feature row needs two frames, so each observation covers two input frames, whose numbers are
//! kept beside it; a segment spans the first frame of its first observation to the last of its
//! last, moved back by the causal filter's group delay (rounded to frames), since the filtered
//! signal lags the input by it. Short gaps in the numbers are bridged with interpolated frames,
//! long ones restart the stage (see `process_numbered`); late, duplicated, non-finite and
//! wrong-length frames are dropped; all of it is counted ([`InputCounts`]).

mod build;
mod config;
pub mod decoder;
mod event;
pub mod exhaustive;
pub mod nearest;
mod online;
mod part;
mod part_stage;
mod settle;

pub use config::{InputCounts, SegmenterConfig};
pub use event::{Event, Segment};
use std::sync::Arc;

use crate::model::hmm::{Hmm, OnlineForward};
use crate::model::logmath::softmax_share;
use crate::recognizer;
use crate::recognizer::params::Encoder;
use crate::transforms::bounds::Bounds;
use crate::transforms::features::FeatureExtractor;
use crate::transforms::filter::ChannelFilter;
use crate::transforms::gap::GapBridge;
use decoder::{Decoder, Span};
use event::Pending;
use online::{OnlineScores, Target};
use part_stage::PartStage;

/// The largest observation value the decoder takes: far beyond any feature of a bounded
/// frame, and far enough below `f64::MAX` that its weighted square is finite.
const OBSERVATION_LIMIT: f64 = 1e100;

/// Why a segmenter cannot be built.
#[derive(Debug, thiserror::Error)]
pub enum SegmentError {
    /// The model has no background model (train it with `classes.distractors`).
    #[error("the model has no background model; retrain it with classes.distractors listed")]
    NoBackground,
    /// Preprocessing cannot run on this skeleton, or it gives other feature columns than the
    /// model was trained on.
    #[error(transparent)]
    Preprocess(#[from] crate::recognizer::PreprocessError),
}

/// The online segmentation stage. Built once; [`Self::process`] allocates nothing.
#[derive(Debug, Clone)]
pub struct Segmenter {
    models: Vec<Arc<Hmm>>,
    /// The decoder's models: the background, then each action's paths.
    paths: Vec<Arc<Hmm>>,
    names: Vec<String>,
    styles: Vec<Vec<(String, Arc<Hmm>)>>,
    /// Each model's training scores (index as `models`; see [`mod@crate::recognizer::familiarity`]).
    familiar: Vec<Vec<f64>>,
    /// The same per style model, per action.
    style_familiar: Vec<Vec<Vec<f64>>>,
    filter: ChannelFilter,
    features: FeatureExtractor,
    encoder: Encoder,
    decoder: Decoder,
    config: SegmenterConfig,
    fps: f64,
    filtered: Vec<f64>,
    row: Vec<f64>,
    obs: Vec<f64>,
    dim: usize,
    ring: Vec<f64>,
    capacity: u64,
    /// A forward pass per action model (index as `models`), reused at each decision.
    forwards: Vec<OnlineForward>,
    /// A forward pass per style model, per action.
    style_forwards: Vec<Vec<OnlineForward>>,
    /// The model's style part, which names the styles when the model has one (`own_styles`
    /// false; `None` when its features refuse the skeleton: no style).
    part: Option<PartStage>,
    own_styles: bool,
    /// The same passes, run as the segment arrives (`None`: each decision scores at once).
    online: Option<OnlineScores>,
    /// Decisions that read the online scores, and those that scored their segment at once.
    decisions: [u64; 2],
    scores: Vec<f64>,
    style_scores: Vec<f64>,
    emitted: Option<Span>,
    /// The last segment the decoder was held to (once is enough: every path after it agrees).
    committed: Option<Span>,
    onset: Option<(usize, u64)>,
    /// The last onset, while no segment has confirmed or passed it.
    pending: Option<Pending>,
    frames: u64,
    /// The causal filter's group delay, in whole frames: reported frames are moved back by it.
    lag: u64,
    /// Normalised likelihood of every model (background first), at the last `likelihoods` event.
    likelihoods: Vec<f64>,
    /// Mean training length of each model's samples, in observation frames (0: background).
    mean_frames: Vec<f64>,
    /// Counters of odd input.
    counts: InputCounts,
    previous: Vec<f64>,
    /// Input frame numbers of each observation's two frames, by observation (ring, as `ring`).
    obs_first: Vec<u64>,
    obs_last: Vec<u64>,
    /// Number of the last frame taken into the stage, and the next number expected.
    last_number: Option<u64>,
    next_number: u64,
    /// Longest gap bridged, in frames.
    max_gap: u64,
    /// Fills short gaps in the frame numbers.
    bridge: GapBridge,
    /// Each channel's largest magnitude.
    bounds: Bounds,
}

impl Segmenter {
    /// The action name of an event's index.
    pub fn action_name(&self, action: usize) -> &str {
        &self.names[action]
    }

    /// Per-frame log-likelihood of every action model (index 1..; 0 is the background) over
    /// the last decided segment.
    pub fn segment_scores(&self) -> &[f64] {
        &self.scores
    }

    /// How many decisions read the scores run online ([`online`]: the first number), and how
    /// many scored their segment at once (the second).
    pub fn decisions(&self) -> (u64, u64) {
        (self.decisions[0], self.decisions[1])
    }

    /// The same stage with every decision scoring its segment at once: the same events, all
    /// of a decision's work on its one frame. For comparison in tests and benches.
    pub fn scoring_at_once(mut self) -> Segmenter {
        self.online = None;
        self
    }

    /// The action under way at the last frame: the one on the best path, once its `onset`
    /// has been emitted (`None` in the background, or before that).
    pub fn current_action(&self) -> Option<&str> {
        if self.decoder.frame() == 0 {
            return None;
        }
        let (model, start, _) = self.decoder.best_path();
        (model > 0 && self.onset == Some((model, start))).then(|| self.names[model].as_str())
    }

    /// Forgets the stream (after a gap): filters, features and decoder start afresh.
    pub fn reset(&mut self) {
        self.last_number = None;
        self.previous.fill(f64::NAN);
        self.filter.reset();
        self.features.reset();
        if let Some(part) = &mut self.part {
            part.reset();
        }
        self.decoder.reset();
        if let Some(online) = &mut self.online {
            online.reset();
        }
        self.emitted = None;
        self.committed = None;
        self.onset = None;
        self.pending = None;
    }

    /// Per-frame log-likelihood over observations `[start, end]` in the ring buffer of action
    /// model `action` (`style = None`) or of one of its style models. Allocates nothing.
    fn score(&mut self, action: usize, style: Option<usize>, start: u64, end: u64) -> f64 {
        let (hmm, forward) = match style {
            None => (&self.models[action], &mut self.forwards[action]),
            Some(s) => (
                &self.styles[action][s].1,
                &mut self.style_forwards[action][s],
            ),
        };
        let ring = (self.ring.as_slice(), self.dim, self.capacity);
        online::score_at_once(hmm, forward, ring, start, end)
    }

    fn decide(&mut self, span: Span) -> Segment {
        self.catch_up();
        let n = self.styles[span.action].len();
        let online = self
            .online
            .as_ref()
            .is_some_and(|o| o.scores(span, &mut self.scores, &mut self.style_scores));
        self.decisions[usize::from(!online)] += 1;
        if !online {
            for a in 1..self.models.len() {
                self.scores[a] = self.score(a, None, span.start, span.end);
            }
            for s in 0..n {
                self.style_scores[s] = self.score(span.action, Some(s), span.start, span.end);
            }
        }
        self.scores[0] = f64::NEG_INFINITY;
        let confidence = softmax_share(&self.scores[1..], span.action - 1);
        let familiarity =
            recognizer::familiarity(&self.familiar[span.action], self.scores[span.action]);
        let (mut style, mut style_confidence, mut style_familiarity) = (None, None, None);
        if n > 0 {
            let best = (0..n).fold(0, |b, s| {
                if self.style_scores[s] > self.style_scores[b] {
                    s
                } else {
                    b
                }
            });
            style = Some(best);
            style_confidence = Some(softmax_share(&self.style_scores[..n], best));
            style_familiarity = recognizer::familiarity(
                &self.style_familiar[span.action][best],
                self.style_scores[best],
            );
        }
        if !self.own_styles {
            (style, style_confidence, style_familiarity) = self.part_style(span);
        }
        Segment {
            action: span.action,
            style,
            start_frame: self
                .first_frame(span.start, span.end)
                .saturating_sub(self.lag),
            end_frame: self.last_frame(span.end).saturating_sub(self.lag),
            confidence,
            style_confidence,
            familiarity,
            style_familiarity,
            decided_frame: self.frames.saturating_sub(1),
        }
    }

    /// Input frame number of the first frame of observation `k`, given a later observation
    /// `now` (observations older than the ring are counted back from it).
    fn first_frame(&self, k: u64, now: u64) -> u64 {
        if now - k < self.capacity {
            self.obs_first[(k % self.capacity) as usize]
        } else {
            self.obs_first[(now % self.capacity) as usize].saturating_sub(now - k)
        }
    }

    /// Input frame number of the last frame of observation `k` (a recent one).
    fn last_frame(&self, k: u64) -> u64 {
        self.obs_last[(k % self.capacity) as usize]
    }

    /// Normalised likelihood of every model (index 0 the background, then the actions) at the
    /// last `likelihoods` event: the softmax of each model's best path score now.
    pub fn likelihoods(&self) -> &[f64] {
        &self.likelihoods
    }

    /// What the stage did with odd input so far.
    pub fn input_counts(&self) -> InputCounts {
        self.counts
    }

    /// Takes the next frame (all channels, at the model's rate), numbered one after the last;
    /// calls `emit` for each event. See [`Self::process_numbered`].
    pub fn process(&mut self, frame: &[f64], emit: impl FnMut(&Self, Event)) {
        self.process_numbered(self.next_number, frame, emit);
    }

    /// Takes frame number `number` of the stream (all channels, at the model's rate); calls
    /// `emit` for each event, whose frame numbers are these numbers. Odd input is counted
    /// ([`Self::input_counts`]), never fatal:
    /// - a number not after the last one seen (late, duplicated) is dropped;
    /// - a frame of the wrong length or with a non-finite value is dropped;
    /// - a gap since the last frame taken (missing numbers, dropped frames) of up to
    ///   `bridge_gap_s` is filled with frames interpolated between the two (rotation channels
    ///   the short way round), so velocities stay right; a longer gap ends the open segment
    ///   (as [`Self::flush`]) and restarts the stage, which then goes on from this frame.
    pub fn process_numbered(
        &mut self,
        number: u64,
        frame: &[f64],
        mut emit: impl FnMut(&Self, Event),
    ) {
        if number < self.next_number {
            self.counts.out_of_order += 1;
            return;
        }
        self.next_number = number + 1;
        self.frames = number + 1;
        if frame.len() != self.previous.len() {
            self.counts.wrong_length += 1;
            return;
        }
        if self.counts.refuses(self.bounds.check(frame)) {
            return;
        }
        if let Some(last) = self.last_number {
            let gap = number - last - 1;
            if gap > self.max_gap {
                self.counts.gaps += 1;
                self.flush(&mut emit);
                self.reset();
            } else if gap > 0 {
                // Every bridged frame on the straight line from the last frame taken to this
                // one (each used to start from the bridged frame before it, which bunched them
                // towards this frame for gaps of two frames or more).
                let mut bridge = std::mem::take(&mut self.bridge);
                bridge.start(&self.previous);
                bridge.fill(frame, gap, |i, f| {
                    self.counts.bridged += 1;
                    self.take(last + i, f, &mut emit);
                });
                self.bridge = bridge;
            }
        }
        self.take(number, frame, &mut emit);
    }

    /// Runs a checked frame through the stage.
    fn take(&mut self, number: u64, frame: &[f64], emit: &mut impl FnMut(&Self, Event)) {
        self.catch_up();
        if frame == self.previous.as_slice() {
            self.counts.repeated += 1;
        }
        let before = self.last_number.unwrap_or(number);
        self.last_number = Some(number);
        self.frames = number + 1;
        self.previous.copy_from_slice(frame);
        self.filter.process(frame, &mut self.filtered);
        let ready = self.features.process(&self.filtered, &mut self.row);
        let slot = (self.decoder.frame() % self.capacity) as usize;
        if let Some(part) = &mut self.part {
            part.process(&self.filtered, ready, slot);
        }
        if !ready {
            return;
        }
        self.obs.clear();
        self.encoder.encode(&self.row, &mut self.obs);
        if self.obs.iter().any(|x| x.abs() > OBSERVATION_LIMIT) {
            // Its squares would overflow the emissions (a NaN is scored as the floor).
            self.start_over(emit);
            return;
        }
        let k = self.decoder.frame();
        let slot = (k % self.capacity) as usize;
        let at = slot * self.dim;
        self.ring[at..at + self.dim].copy_from_slice(&self.obs);
        self.obs_first[slot] = before;
        self.obs_last[slot] = number;
        self.decoder.step(&self.paths, &self.obs);
        if !self.decoder.scored() {
            self.start_over(emit);
            return;
        }
        let now = self.decoder.frame() - 1;
        let (model, start, last) = self.decoder.best_path();
        self.follow(model, start, last, now);
        let delay = (self.config.decision_delay_s * self.fps) as u64;
        if let Some(span) = last
            && now.saturating_sub(span.end) >= delay
        {
            self.emit_new(span, emit);
            if self.committed != Some(span) {
                self.decoder.commit(span);
                self.committed = Some(span);
            }
        }
        // Back in the background for the decision delay, on a path without the onset's
        // action: it will not become a segment.
        if let Some(p) = self.pending
            && model == 0
            && now.saturating_sub(p.at) >= delay
            && last.is_none_or(|span| !p.confirmed_by(&span))
        {
            self.cancel(emit);
        }
        self.onset_if_due(model, start, now, emit);
        self.likelihoods_if_due(model, start, now, emit);
    }

    /// Asks for the online scores of the segment a decision will come for next (the best
    /// path's last segment while it is not yet emitted, else the action it is in), run by
    /// [`Self::catch_up`].
    fn follow(&mut self, model: usize, start: u64, last: Option<Span>, now: u64) {
        let target = match last {
            Some(span) if self.is_new(span) => Some(Target {
                action: span.action,
                start: span.start,
                end: span.end,
            }),
            _ if model > 0 => Some(Target {
                action: model,
                start,
                end: now,
            }),
            _ => None,
        };
        if let (Some(target), Some(online)) = (target, &mut self.online) {
            online.want(target, now);
        }
    }

    /// Runs the online scores' step that the last observation asked for, if it has not run.
    fn catch_up(&mut self) {
        if let Some(online) = &mut self.online {
            online.run_due(
                &self.ring,
                self.dim,
                &self.models,
                &self.styles,
                &self.decoder,
            );
        }
    }

    /// Does now the part of the last observation's work that no event waits for (the online
    /// scores' step, about a third of an observation's cost), else done at the next frame or
    /// decision. A stream faster than the model calls it on the frames that give the
    /// segmenter no frame, to spread the cost; the events are the same either way.
    pub fn spare(&mut self) {
        self.catch_up();
    }

    /// A `likelihoods` event every `likelihood_every` frames: each model's normalised
    /// likelihood, the leader and how far through its mean length the leader is.
    fn likelihoods_if_due(
        &mut self,
        model: usize,
        start: u64,
        now: u64,
        emit: &mut impl FnMut(&Self, Event),
    ) {
        let every = self.config.likelihood_every;
        if every > 0 && self.frames % every == 0 {
            self.decoder.model_scores(&mut self.likelihoods);
            let top = self
                .likelihoods
                .iter()
                .copied()
                .fold(f64::NEG_INFINITY, f64::max);
            self.likelihoods
                .iter_mut()
                .for_each(|l| *l = (*l - top).exp());
            let sum: f64 = self.likelihoods.iter().sum();
            self.likelihoods.iter_mut().for_each(|l| *l /= sum);
            let phase = if model > 0 && self.mean_frames[model] > 0.0 {
                ((now - start) as f64 / self.mean_frames[model]).min(1.0)
            } else {
                0.0
            };
            emit(
                self,
                Event::Likelihoods {
                    frame: self.frames - 1,
                    leader: model,
                    phase,
                },
            );
        }
    }
}
