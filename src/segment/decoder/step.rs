//! One observation through the decoder: the token-passing recursion of [`Decoder::step`] (see
//! the parent module for the composite model it runs over).

use super::{Decoder, NO_TRAIL, NONE, SWITCH_BEAM, Span, Token, Trail};
use std::borrow::Borrow;

use crate::model::hmm::Hmm;

impl Decoder {
    /// Takes one observation (`models` as given to [`Decoder::grouped`], owned or shared).
    pub fn step<M: Borrow<Hmm>>(&mut self, models: &[M], obs: &[f64]) {
        let t = self.frame;
        if t == 0 {
            self.first_step(models, obs);
            return;
        }
        // The best background token (to enter an action) and each action's best exit.
        let from_background = self.best_token(self.states(0), |_| true);
        self.find_exits(models.len(), t);
        // The exits that can win anything (an impossible one never does), once a frame.
        self.live_exits.clear();
        for a in 1..models.len() {
            if self.exits[a].score > f64::NEG_INFINITY {
                self.live_exits.push(a);
            }
        }
        for (m, hmm) in models.iter().enumerate() {
            let hmm: &Hmm = hmm.borrow();
            let n = hmm.states();
            let base = self.offsets[m];
            if m == 0 || self.group[m] != self.group[m - 1] {
                self.find_switchers(models.len(), self.group[m], t);
            }
            self.emitted[m] = self.reachable(m);
            if !self.emitted[m] {
                self.next_scores[base..base + n].fill(f64::NEG_INFINITY);
                self.next_trails[base..base + n].fill(NO_TRAIL);
                continue;
            }
            hmm.emission
                .log_probs(obs, &mut self.emission[base..base + n]);
            self.switch_entries.clear();
            for (k, &(path, tok)) in self.switchers.iter().enumerate() {
                if path != m {
                    self.switch_entries.push((tok.score + self.switch, k));
                }
            }
            self.step_path(m, hmm, t, from_background);
        }
        self.rescale_and_prune(models.len());
        std::mem::swap(&mut self.scores, &mut self.next_scores);
        std::mem::swap(&mut self.trails, &mut self.next_trails);
        self.frame += 1;
    }

    /// The first observation: every path that may be entered starts in its model's start
    /// distribution.
    fn first_step<M: Borrow<Hmm>>(&mut self, models: &[M], obs: &[f64]) {
        self.emitted.fill(false);
        for (m, hmm) in models.iter().enumerate() {
            let hmm: &Hmm = hmm.borrow();
            let entry = match m {
                0 => 0.0,
                _ if self.enterable[m] => self.enter,
                _ => f64::NEG_INFINITY,
            };
            for (k, j) in self.states(m).enumerate() {
                let score = if entry > f64::NEG_INFINITY {
                    entry + hmm.log_start()[k] + hmm.emission.log_prob(k, obs)
                } else {
                    f64::NEG_INFINITY
                };
                (self.scores[j], self.trails[j]) = (score, NO_TRAIL);
            }
        }
        self.frame = 1;
    }

    /// Each action path's best token that may leave (it has spent the shortest length there),
    /// and its best token of all (for switching), at frame `t`.
    fn find_exits(&mut self, paths: usize, t: u64) {
        for a in 1..paths {
            let min = self.min_frames[a];
            self.exits[a] = self.best_token(self.states(a), |trail| t - trail.start >= min);
            self.model_best[a] = self.best_token(self.states(a), |_| true);
        }
    }

    /// The best token among `states` whose trail passes `keep` (the first of equal scores;
    /// `NONE` if none is possible).
    fn best_token(&self, states: std::ops::Range<usize>, keep: impl Fn(&Trail) -> bool) -> Token {
        let mut best = NONE;
        for i in states {
            if self.scores[i] > best.score && keep(&self.trails[i]) {
                best = Token {
                    score: self.scores[i],
                    trail: self.trails[i],
                };
            }
        }
        best
    }

    /// The next tokens of path `m` (model `hmm`) at frame `t`, its emissions computed: into
    /// each state the best path from inside the model by its transitions, from an action's
    /// exit (into the background), from the background's best (into an enterable action path),
    /// or by a switch from another path of the same action; then the state's emission. The
    /// path's slices are taken once, not per state.
    fn step_path(&mut self, m: usize, hmm: &Hmm, t: u64, from_background: Token) {
        let (n, base) = (hmm.states(), self.offsets[m]);
        let states = base..base + n;
        let (scores, trails) = (&self.scores[states.clone()], &self.trails[states.clone()]);
        // Each state's column of `ln a_ij`, dense: a loop without gaps or bounds checks costs
        // fewer instructions here than one over the allowed transitions by index.
        let into = hmm
            .columns()
            .dense()
            .zip(hmm.log_start())
            .zip(&self.emission[states.clone()]);
        let next = self.next_scores[states.clone()]
            .iter_mut()
            .zip(&mut self.next_trails[states]);
        for (((column, &start), &emission), (next_score, next_trail)) in into.zip(next) {
            // The best predecessor by score alone; its trail is copied once.
            let (mut from, mut score) = (0, f64::NEG_INFINITY);
            for (i, (s, into)) in scores.iter().zip(column).enumerate() {
                let s = s + into;
                if s > score {
                    (from, score) = (i, s);
                }
            }
            let mut best = if score > f64::NEG_INFINITY {
                Token {
                    score,
                    trail: trails[from],
                }
            } else {
                NONE
            };
            if m == 0 {
                for &a in &self.live_exits {
                    let tok = self.exits[a];
                    let score = tok.score + self.exit + start;
                    if score > best.score {
                        let span = Span {
                            action: self.group[a],
                            start: tok.trail.start,
                            end: t - 1,
                        };
                        let trail = Trail {
                            start: 0,
                            last: Some(span),
                        };
                        best = Token { score, trail };
                    }
                }
            } else {
                let score = from_background.score + self.enter + start;
                if self.enterable[m] && score > best.score {
                    let trail = Trail {
                        start: t,
                        last: from_background.trail.last,
                    };
                    best = Token { score, trail };
                }
                for &(entry, k) in &self.switch_entries {
                    let score = entry + start;
                    if score > best.score {
                        let trail = self.switchers[k].1.trail;
                        best = Token { score, trail };
                    }
                }
            }
            (*next_score, *next_trail) = (best.score + emission, best.trail);
        }
    }

    /// The tokens a path of action `group` may switch from at frame `t`, in path order: the
    /// best of each of the action's paths that has lasted `switch_after`, with its path (a path
    /// never switches from itself). The same for every state of every path of the action, so
    /// found once per action, not per state; an impossible one never wins and is left out.
    fn find_switchers(&mut self, paths: usize, group: usize, t: u64) {
        self.switchers.clear();
        if group == 0 || self.switch == f64::NEG_INFINITY {
            return;
        }
        for path in 1..paths {
            let tok = self.model_best[path];
            if self.group[path] == group
                && tok.score > f64::NEG_INFINITY
                && t - tok.trail.start >= self.switch_after
            {
                self.switchers.push((path, tok));
            }
        }
    }

    /// Keeps scores near 0 so a long stream never underflows, and drops paths reached only
    /// by switching once they are far behind the best, so they cost nothing between segments.
    fn rescale_and_prune(&mut self, paths: usize) {
        let top = self
            .next_scores
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        self.scored = top.is_finite();
        if self.scored {
            self.next_scores.iter_mut().for_each(|s| *s -= top);
        }
        for m in 1..paths {
            // A path not emitted this frame holds no token (`NONE` throughout) already.
            if !self.enterable[m] && self.emitted[m] {
                let states = self.offsets[m]..self.offsets[m + 1];
                let trails = &mut self.next_trails[states.clone()];
                for (score, trail) in self.next_scores[states].iter_mut().zip(trails) {
                    if *score < -SWITCH_BEAM {
                        (*score, *trail) = (f64::NEG_INFINITY, NO_TRAIL);
                    }
                }
            }
        }
    }
}
