//! A segment's decision scores, computed while it is under way.
//!
//! Deciding a segment scores its observations with every action model and with each style
//! model of its action (per-frame forward log-likelihoods, [`Segmenter`](super::Segmenter)).
//! Done all at once, that is one frame costing about a hundred ordinary ones, and performers
//! who end an action together (a group, or senders in step) make the workers wait behind all
//! of their decisions. [`OnlineScores`] runs those forward passes as the observations arrive,
//! from the start of the action on the decoder's best path, at most [`STEPS`] observations a
//! frame, so a decision only reads them.
//!
//! A step of the passes is asked for with each observation ([`OnlineScores::want`]) and run
//! later ([`OnlineScores::run_due`]): before the next observation or decision, or in the spare
//! time of a stream faster than the model (at 120 fps into a 30 fps model, the frames between
//! observations), so the observation's own frame carries only the decoder's step. Performers
//! whose observations fall on the same frames then do not pile the passes onto one frame.
//!
//! The result is the same to the bit: each pass starts afresh at the segment's first
//! observation and takes the same observations in the same order as scoring the segment at
//! once would. When the decided segment is not the one followed (the best path changed its
//! start or action late, or the segment is longer than the ring of observations), the
//! decision scores it at once as before ([`OnlineScores::scores`] says so).

use std::sync::Arc;

use super::decoder::{Decoder, Span};
use crate::model::hmm::{Hmm, OnlineForward};

/// Observations a frame the passes may take: one to keep up, the rest to catch up after the
/// best path's start moved back.
pub const STEPS: u64 = 3;

/// The segment being followed: its action and first observation, and the last observation
/// its scores are wanted for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Target {
    /// Action model index.
    pub action: usize,
    /// First observation.
    pub start: u64,
    /// Last observation to score so far.
    pub end: u64,
}

/// Forward passes of every action model and of the followed action's style models, from the
/// followed segment's first observation, with the log-likelihood after each observation kept
/// for as long as the ring of observations keeps it. Built once; allocates nothing after.
#[derive(Debug, Clone)]
pub struct OnlineScores {
    actions: Vec<OnlineForward>,
    styles: Vec<Vec<OnlineForward>>,
    /// The followed action and first observation.
    followed: Option<(usize, u64)>,
    /// The next observation to take.
    next: u64,
    /// `ln P` after each observation (ring, slot `k % capacity`): the action models (index as
    /// the segmenter's models), then the followed action's style models.
    history: Vec<f64>,
    width: usize,
    capacity: u64,
    /// The decoder's path of each action model (index as the models), and of each of its
    /// style models (`None`: no style paths), whose emissions are reused when the passes are
    /// at the decoder's observation.
    action_paths: Vec<Option<usize>>,
    style_paths: Vec<Vec<Option<usize>>>,
    /// The passes asked for and not yet run: the target and the decoder's last observation.
    due: Option<(Target, u64)>,
}

impl OnlineScores {
    /// Passes for `models` (the background first, not scored) and each action's `styles`,
    /// over a ring of `capacity` observations, reusing the emissions of `decoder`'s paths.
    pub fn new(
        models: &[Arc<Hmm>],
        styles: &[Vec<(String, Arc<Hmm>)>],
        capacity: u64,
        decoder: &Decoder,
    ) -> OnlineScores {
        let most_styles = styles.iter().map(Vec::len).max().unwrap_or(0);
        let width = models.len() + most_styles;
        let (mut action_paths, mut style_path) = (vec![None], vec![Vec::new()]);
        for (a, list) in styles.iter().enumerate().skip(1) {
            let mut paths = decoder.paths_of(a);
            action_paths.push(paths.next());
            let mut of_styles: Vec<Option<usize>> = paths.map(Some).collect();
            of_styles.resize(list.len(), None);
            style_path.push(of_styles);
        }
        OnlineScores {
            actions: models.iter().map(|h| OnlineForward::new(h)).collect(),
            styles: styles
                .iter()
                .map(|list| list.iter().map(|(_, h)| OnlineForward::new(h)).collect())
                .collect(),
            followed: None,
            next: 0,
            history: vec![0.0; capacity as usize * width],
            width,
            capacity,
            action_paths,
            style_paths: style_path,
            due: None,
        }
    }

    /// Follows nothing (after a restart of the stream).
    pub fn reset(&mut self) {
        self.followed = None;
        self.due = None;
    }

    /// Asks for the passes of `target` up to observation `now`, the decoder's last, to run at
    /// [`Self::run_due`]: before the next observation or decision, or earlier in spare time.
    pub fn want(&mut self, target: Target, now: u64) {
        self.due = Some((target, now));
    }

    /// Whether passes are asked for and not yet run.
    #[cfg(test)]
    pub(super) fn is_due(&self) -> bool {
        self.due.is_some()
    }

    /// Runs the passes [`Self::want`] asked for, if they have not run yet (see
    /// [`Self::advance`] for the arguments, which must be as they were then: the decoder and
    /// the ring not yet given another observation).
    pub fn run_due(
        &mut self,
        ring: &[f64],
        dim: usize,
        models: &[Arc<Hmm>],
        styles: &[Vec<(String, Arc<Hmm>)>],
        decoder: &Decoder,
    ) {
        if let Some((target, now)) = self.due.take() {
            self.advance(target, now, ring, dim, models, styles, decoder);
        }
    }

    /// Follows `target` and takes up to [`STEPS`] of its observations not yet taken (until
    /// `target.end`). `ring` holds the last `capacity` observations of `dim` values, slot
    /// `k % capacity`; `now` is the last one stored, the one `decoder` last took.
    #[allow(clippy::too_many_arguments)]
    fn advance(
        &mut self,
        target: Target,
        now: u64,
        ring: &[f64],
        dim: usize,
        models: &[Arc<Hmm>],
        styles: &[Vec<(String, Arc<Hmm>)>],
        decoder: &Decoder,
    ) {
        let key = (target.action, target.start);
        if self.followed != Some(key) {
            self.followed = Some(key);
            self.next = target.start;
            self.actions.iter_mut().for_each(OnlineForward::reset);
            self.styles[target.action]
                .iter_mut()
                .for_each(OnlineForward::reset);
        }
        // Observations older than the ring are gone: this segment is scored at once.
        if now.saturating_sub(self.next) >= self.capacity {
            return;
        }
        let last = target.end.min(now).min(self.next + STEPS - 1);
        while self.next <= last {
            let k = self.next;
            let slot = (k % self.capacity) as usize;
            let obs = &ring[slot * dim..(slot + 1) * dim];
            let row = &mut self.history[slot * self.width..(slot + 1) * self.width];
            // The decoder's emissions are this observation's when the passes are level with it.
            let shared =
                |path: Option<usize>| path.filter(|_| k == now).and_then(|p| decoder.emissions(p));
            for a in 1..models.len() {
                row[a] = match shared(self.action_paths[a]) {
                    Some(e) => self.actions[a].step_emitted(&models[a], e),
                    None => self.actions[a].step(&models[a], obs),
                };
            }
            let base = models.len();
            let paths = &self.style_paths[target.action];
            for (s, forward) in self.styles[target.action].iter_mut().enumerate() {
                let hmm = &styles[target.action][s].1;
                row[base + s] = match shared(paths[s]) {
                    Some(e) => forward.step_emitted(hmm, e),
                    None => forward.step(hmm, obs),
                };
            }
            self.next += 1;
        }
    }

    /// Writes the per-frame log-likelihoods of `span` (every action model's into `scores`,
    /// index as the models; its action's style models' into `style_scores`) and returns true,
    /// if `span` is the followed segment and every observation of it has been taken; false
    /// (nothing written) if it must be scored at once.
    pub fn scores(&self, span: Span, scores: &mut [f64], style_scores: &mut [f64]) -> bool {
        let length = span.end + 1 - span.start;
        if self.followed != Some((span.action, span.start))
            || self.next <= span.end
            || length > self.capacity
            || self.next - 1 - span.end >= self.capacity
        {
            return false;
        }
        let slot = (span.end % self.capacity) as usize;
        let row = &self.history[slot * self.width..(slot + 1) * self.width];
        let n = length as f64;
        for (a, score) in scores.iter_mut().enumerate().skip(1) {
            *score = row[a] / n;
        }
        let base = scores.len();
        for (s, score) in style_scores
            .iter_mut()
            .take(self.styles[span.action].len())
            .enumerate()
        {
            *score = row[base + s] / n;
        }
        true
    }
}

/// Per-frame log-likelihood of `hmm` over observations `[start, end]` of `ring` (its values,
/// `dim` a row, `capacity` rows, slot `k % capacity`), scored at once with `forward`: the
/// last `capacity` of them if the span is longer. What a decision does when the online passes
/// do not hold its segment. Allocates nothing.
pub fn score_at_once(
    hmm: &Hmm,
    forward: &mut OnlineForward,
    (ring, dim, capacity): (&[f64], usize, u64),
    start: u64,
    end: u64,
) -> f64 {
    let first = start.max((end + 1).saturating_sub(capacity));
    forward.reset();
    for k in first..=end {
        let at = (k % capacity) as usize * dim;
        forward.step(hmm, &ring[at..at + dim]);
    }
    forward.log_likelihood() / (end - first + 1) as f64
}
