//! The online decoder: Viterbi over a composite HMM of the background model and every action
//! model, by token passing, one observation at a time.
//!
//! States are the background HMM's and each action HMM's, side by side. Inside a model the
//! trained transitions apply. From any background state a path may enter any action model
//! (`ln P = enter_log_prob`, then that model's start distribution); from any action state it
//! may leave to the background (`exit_log_prob`, then the background's start distribution),
//! but only once it has spent the action's shortest training length there. Each state keeps the
//! best path into it as a *token*: its score, the start of the action segment it is in, and the
//! last segment it completed. Entering and leaving are where segments begin and end, so
//! boundaries are decided by which model explains the frames best against the background (a
//! likelihood ratio), not by a per-frame average, which favours short windows.
//!
//! An action may have more than one *path*: its own model, and beside it one per style model
//! of the action ([`Decoder::grouped`]). Paths of one action form a group: a token may move
//! between them (`switch_log_prob`) without ending its segment, so a stretch that the action's
//! broad model explains worse than the background but one of its styles explains well (a tired
//! runner slowing down) stays in the segment. Style paths are not entered from the background:
//! a segment must begin in its action's own model and last `switch_after` frames there before
//! it may move, so a narrow style model (trained on one capture session) cannot claim other
//! motion of that session by itself. Segments are reported by action, whatever path they
//! took.
//!
//! Cost per frame: `Σ_m N_m²` for the in-model transitions, plus `O(S)` to find each action's
//! best exit and `O(N_bg · K)` to enter the background (S = all states, K paths), and the
//! emissions: with a background and two actions of 8 states, about 200 multiply-adds and the
//! emissions. A style path is scored only while a token can be in it (a segment under way long
//! enough, or a token of its own within a beam of the best), so between segments the cost is
//! that of the action paths alone. No allocation.

mod step;

use std::borrow::Borrow;

use crate::model::hmm::Hmm;

/// A completed action segment, in observation frames.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Span {
    /// Action model index.
    pub action: usize,
    /// First observation frame.
    pub start: u64,
    /// Last observation frame.
    pub end: u64,
}

/// Where a path has been: what a token carries beside its score.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Trail {
    /// Start of the current action segment (action states only).
    start: u64,
    /// The last segment this path completed.
    last: Option<Span>,
}

/// The best path into a state: its score and its trail. The decoder keeps the two apart, one
/// array each, so the search for a state's best predecessor reads scores alone; a token is
/// put together only for the few that are carried further.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Token {
    score: f64,
    trail: Trail,
}

/// How far (ln) behind the best path a token of a path reached only by switching may fall
/// before it is dropped: far beyond any entry, exit or switch penalty, so no path that could
/// still win is lost in practice.
const SWITCH_BEAM: f64 = 1000.0;

const NO_TRAIL: Trail = Trail {
    start: 0,
    last: None,
};

const NONE: Token = Token {
    score: f64::NEG_INFINITY,
    trail: NO_TRAIL,
};

/// The composite decoder. Model 0 is the background; 1.. are the action paths, each
/// belonging to an action (`group`): one path per action, or one per (action, style).
#[derive(Debug, Clone)]
pub struct Decoder {
    offsets: Vec<usize>,
    /// The action each model belongs to (0 for the background).
    group: Vec<usize>,
    /// Number of actions + 1.
    groups: usize,
    /// `ln P` per frame of moving to another path of the same action (the segment goes on).
    switch: f64,
    /// Each model's best token now (to switch paths within an action).
    model_best: Vec<Token>,
    /// Whether a path may be entered from the background (others only by switching).
    enterable: Vec<bool>,
    /// Frames a segment must have lasted before it may switch paths.
    switch_after: u64,
    /// Shortest stay in each model before leaving (0 for the background).
    min_frames: Vec<u64>,
    enter: f64,
    exit: f64,
    /// Each state's token now, score and trail apart, and the next frame's.
    scores: Vec<f64>,
    trails: Vec<Trail>,
    next_scores: Vec<f64>,
    next_trails: Vec<Trail>,
    emission: Vec<f64>,
    /// Whether each path's emissions were computed for the last observation.
    emitted: Vec<bool>,
    /// Each action's best token that may leave now.
    exits: Vec<Token>,
    /// The actions whose exit is possible this frame (scratch, as long as the paths).
    live_exits: Vec<usize>,
    /// The tokens a path of the action being stepped may switch from, with their paths
    /// (scratch, as long as the paths).
    switchers: Vec<(usize, Token)>,
    /// For the path being stepped, each token it may switch from as `score + ln P(switch)`,
    /// with its place in `switchers` (scratch, as long as the paths).
    switch_entries: Vec<(f64, usize)>,
    frame: u64,
    /// Whether the last step left some state with a finite score.
    scored: bool,
}

impl Decoder {
    /// A decoder over `models` (background first) with per-model minimum stays, one path per
    /// action.
    pub fn new<M: Borrow<Hmm>>(
        models: &[M],
        min_frames: &[u64],
        enter_log_prob: f64,
        exit_log_prob: f64,
    ) -> Decoder {
        let group: Vec<usize> = (0..models.len()).collect();
        Decoder::grouped(
            models,
            &group,
            &vec![true; models.len()],
            min_frames,
            enter_log_prob,
            exit_log_prob,
            (f64::NEG_INFINITY, 0),
        )
    }

    /// A decoder over `models` (background first), model `m` a path of action `group[m]`
    /// (non-decreasing, the background alone in group 0), with per-model minimum stays. A path
    /// may move to another of its action's paths at `ln P = switch_log_prob` per frame without
    /// ending its segment, once the segment has lasted `switch.1` frames; paths not
    /// `enterable` are reached only that way.
    pub fn grouped<M: Borrow<Hmm>>(
        models: &[M],
        group: &[usize],
        enterable: &[bool],
        min_frames: &[u64],
        enter_log_prob: f64,
        exit_log_prob: f64,
        switch: (f64, u64),
    ) -> Decoder {
        let mut offsets = vec![0];
        for m in models {
            offsets.push(offsets.last().copied().unwrap_or(0) + m.borrow().states());
        }
        let total = *offsets.last().unwrap_or(&0);
        Decoder {
            offsets,
            group: group.to_vec(),
            groups: group.iter().max().map_or(1, |g| g + 1),
            switch: switch.0,
            switch_after: switch.1,
            model_best: vec![NONE; models.len()],
            enterable: enterable.to_vec(),
            min_frames: min_frames.to_vec(),
            enter: enter_log_prob,
            exit: exit_log_prob,
            scores: vec![f64::NEG_INFINITY; total],
            trails: vec![NO_TRAIL; total],
            next_scores: vec![f64::NEG_INFINITY; total],
            next_trails: vec![NO_TRAIL; total],
            emission: vec![0.0; total],
            emitted: vec![false; models.len()],
            exits: vec![NONE; models.len()],
            live_exits: Vec::with_capacity(models.len()),
            switchers: Vec::with_capacity(models.len()),
            switch_entries: Vec::with_capacity(models.len()),
            frame: 0,
            scored: true,
        }
    }

    /// Forgets the stream.
    pub fn reset(&mut self) {
        self.frame = 0;
        self.scored = true;
    }

    /// Whether the last step left a path with a finite score. It cannot fail on finite,
    /// bounded observations (every emission is finite and the background always reachable);
    /// when it does, no later step can recover, and the segmenter starts over.
    pub fn scored(&self) -> bool {
        self.scored
    }

    /// The emission log-probabilities of path `m`'s states for the last observation, if the
    /// last step computed them (it does for every path a token could be in).
    pub fn emissions(&self, m: usize) -> Option<&[f64]> {
        self.emitted[m].then(|| &self.emission[self.states(m)])
    }

    /// The paths of action `group` in order (the first its own model's, then its style models'
    /// if it has style paths).
    pub fn paths_of(&self, group: usize) -> impl Iterator<Item = usize> + '_ {
        (0..self.group.len()).filter(move |&m| self.group[m] == group)
    }

    /// Observation frames seen.
    pub fn frame(&self) -> u64 {
        self.frame
    }

    fn states(&self, m: usize) -> std::ops::Range<usize> {
        self.offsets[m]..self.offsets[m + 1]
    }

    /// The number of actions + 1 (the background).
    pub fn groups(&self) -> usize {
        self.groups
    }

    /// Whether any path can be in model `m` this frame: it is entered from the background,
    /// holds a live token, or may be switched to from another path of its action (the
    /// `switchers` found for `m`'s action).
    fn reachable(&self, m: usize) -> bool {
        m == 0
            || self.enterable[m]
            || self.model_best[m].score > f64::NEG_INFINITY
            || self.switchers.iter().any(|&(other, _)| other != m)
    }

    /// The best token's state and model.
    fn best(&self) -> (usize, usize) {
        let (state, _) =
            self.scores
                .iter()
                .enumerate()
                .fold(
                    (0, f64::NEG_INFINITY),
                    |b, (i, &s)| if s > b.1 { (i, s) } else { b },
                );
        let model = (0..self.offsets.len() - 1)
            .find(|&m| self.states(m).contains(&state))
            .unwrap_or(0);
        (state, model)
    }

    /// Holds the decoder to a segment that was decided (emitted): every path that contradicts
    /// it is dropped, so that later frames cannot revive a path on which it never ended. A path
    /// agrees with `span` when its last completed segment is `span` or a later one, and, inside
    /// an action, its current segment began after `span` ended. The path `span` was decided on
    /// agrees, so some path always survives. Without this, a best path could later switch to one
    /// that ran straight through the decided end (one long segment), and the segments after it
    /// were never reported: their start was the decided one's.
    pub fn commit(&mut self, span: Span) {
        let agrees = |last: Option<Span>| last.is_some_and(|l| l == span || l.start > span.end);
        let background = self.states(0);
        for (j, (score, trail)) in self.scores.iter_mut().zip(&mut self.trails).enumerate() {
            let inside = !background.contains(&j);
            if *score > f64::NEG_INFINITY
                && !(agrees(trail.last) && (!inside || trail.start > span.end))
            {
                (*score, *trail) = (f64::NEG_INFINITY, NO_TRAIL);
            }
        }
    }

    /// On the best path now: the action (0 = background), the current segment's start (for an
    /// action), and the last completed segment.
    pub fn best_path(&self) -> (usize, u64, Option<Span>) {
        let (state, model) = self.best();
        let trail = self.trails[state];
        (self.group[model], trail.start, trail.last)
    }

    /// Each action's best score (log, relative; index 0 the background), for normalised
    /// likelihoods; `out` has [`Self::groups`] slots.
    pub fn model_scores(&self, out: &mut [f64]) {
        out.fill(f64::NEG_INFINITY);
        for m in 0..self.offsets.len() - 1 {
            let best = self.scores[self.states(m)]
                .iter()
                .copied()
                .fold(f64::NEG_INFINITY, f64::max);
            let slot = &mut out[self.group[m]];
            *slot = slot.max(best);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::hmm::Emission;

    fn one_state(mean: f64) -> Hmm {
        Hmm::new(&[1.0], &[1.0], Emission::gaussian(1, vec![mean], vec![1.0])).unwrap()
    }

    /// Runs `plan` (value, frames) through `decoder` and returns the completed spans.
    fn spans(decoder: &mut Decoder, models: &[Hmm], plan: &[(f64, usize)]) -> Vec<Span> {
        let mut spans = Vec::new();
        let mut t = 0;
        for &(value, frames) in plan {
            for _ in 0..frames {
                decoder.step(models, &[value + 0.3 * ((t as f64) * 1.3).sin()]);
                if let (_, _, Some(span)) = decoder.best_path()
                    && spans.last() != Some(&span)
                {
                    spans.push(span);
                }
                t += 1;
            }
        }
        spans
    }

    /// Background at 0, an action at 6, and a style path of that action at 3.5 that explains
    /// a stretch at 2.5 where the action's own model loses to the background (per frame, the
    /// action model 3 below the background there, the style path 2.6 above it).
    fn style_case() -> ([Hmm; 3], [(f64, usize); 5]) {
        let models = [one_state(0.0), one_state(6.0), one_state(3.5)];
        let plan = [(0.0, 50), (6.0, 40), (2.5, 80), (6.0, 40), (0.0, 60)];
        (models, plan)
    }

    #[test]
    fn a_style_path_keeps_one_segment_where_the_action_model_alone_splits_it() {
        let (models, plan) = style_case();
        let mut plain = Decoder::new(&models[..2], &[0, 10], -40.0, -150.0);
        let split = spans(&mut plain, &models[..2], &plan);
        assert_eq!(split.len(), 2, "{split:?}");
        let mut styled = Decoder::grouped(
            &models,
            &[0, 1, 1],
            &[true, true, false],
            &[0, 10, 10],
            -40.0,
            -150.0,
            (-20.0, 10),
        );
        let whole = spans(&mut styled, &models, &plan);
        assert_eq!(
            whole,
            vec![Span {
                action: 1,
                start: 50,
                end: 209
            }]
        );
        let mut scores = [0.0; 2];
        styled.model_scores(&mut scores);
        assert_eq!(styled.groups(), 2);
        assert!(scores[0] > scores[1], "ends in the background");
    }

    #[test]
    fn a_style_path_is_reached_only_from_its_action_and_only_after_the_wait() {
        let (models, _) = style_case();
        // Motion only the style path explains: never entered from the background.
        let only_style = [(0.0, 50), (2.5, 120), (0.0, 60)];
        let build = |enterable: bool, after: u64| {
            Decoder::grouped(
                &models,
                &[0, 1, 1],
                &[true, true, enterable],
                &[0, 10, 10],
                -40.0,
                -150.0,
                (-20.0, after),
            )
        };
        assert_eq!(spans(&mut build(false, 10), &models, &only_style), vec![]);
        let entered = spans(&mut build(true, 10), &models, &only_style);
        assert_eq!(entered.len(), 1, "{entered:?}");
        // A segment that has not lasted the wait cannot move to the style path: with a wait
        // longer than the walk up to the dip's end, it splits as without the style path.
        let (_, plan) = style_case();
        assert_eq!(spans(&mut build(false, 200), &models, &plan).len(), 2);
    }

    #[test]
    fn finds_the_actions_in_a_synthetic_stream_with_exact_boundaries() {
        let models = [one_state(0.0), one_state(6.0), one_state(-6.0)];
        let mut decoder = Decoder::new(&models, &[0, 10, 10], -20.0, -20.0);
        // background 50, action 1 for 40, background 30, action 2 for 60, background 20,
        // with a little deterministic jitter.
        let plan = [(0, 50), (1, 40), (0, 30), (2, 60), (0, 20)];
        let means = [0.0, 6.0, -6.0];
        let mut spans = Vec::new();
        let mut t = 0;
        for (model, frames) in plan {
            for _ in 0..frames {
                let x = means[model] + 0.8 * ((t as f64) * 1.3).sin();
                decoder.step(&models, &[x]);
                if let (_, _, Some(span)) = decoder.best_path()
                    && spans.last() != Some(&span)
                {
                    spans.push(span);
                }
                t += 1;
            }
        }
        assert_eq!(
            spans,
            vec![
                Span {
                    action: 1,
                    start: 50,
                    end: 89
                },
                Span {
                    action: 2,
                    start: 120,
                    end: 179
                }
            ]
        );
        let mut scores = [0.0; 3];
        decoder.model_scores(&mut scores);
        assert!(
            scores[0] > scores[1] && scores[0] > scores[2],
            "ends in the background"
        );
    }
}
