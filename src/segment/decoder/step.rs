//! One observation through the decoder: the token-passing recursion of [`Decoder::step`] (see
//! the parent module for the composite model it runs over).

use super::{Decoder, NONE, SWITCH_BEAM, Span, Token};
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
        let from_background = self.tokens[self.states(0)]
            .iter()
            .copied()
            .fold(NONE, |b, tok| if tok.score > b.score { tok } else { b });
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
            self.emitted[m] = self.reachable(m, t);
            if !self.emitted[m] {
                self.next[base..base + n].fill(NONE);
                continue;
            }
            for (k, j) in self.states(m).enumerate() {
                self.emission[j] = hmm.emission.log_prob(k, obs);
            }
            self.find_switchers(models.len(), m, t);
            for j in 0..n {
                let mut best = self.best_into(m, hmm, j, t, from_background);
                best.score += self.emission[base + j];
                self.next[base + j] = best;
            }
        }
        self.rescale_and_prune(models.len());
        std::mem::swap(&mut self.tokens, &mut self.next);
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
                self.tokens[j] = Token {
                    score,
                    start: 0,
                    last: None,
                };
            }
        }
        self.frame = 1;
    }

    /// Each action path's best token that may leave (it has spent the shortest length there),
    /// and its best token of all (for switching), at frame `t`.
    fn find_exits(&mut self, paths: usize, t: u64) {
        for a in 1..paths {
            let (mut best, mut any) = (NONE, NONE);
            for i in self.states(a) {
                let tok = self.tokens[i];
                if t - tok.start >= self.min_frames[a] && tok.score > best.score {
                    best = tok;
                }
                if tok.score > any.score {
                    any = tok;
                }
            }
            self.exits[a] = best;
            self.model_best[a] = any;
        }
    }

    /// The best token into state `j` of path `m` (model `hmm`) at frame `t`, before its
    /// emission: from inside the path by its transitions, from an action's exit (into the
    /// background), from the background's best (into an enterable action path), or by a switch
    /// from another path of the same action.
    #[inline]
    fn best_into(&self, m: usize, hmm: &Hmm, j: usize, t: u64, from_background: Token) -> Token {
        let n = hmm.states();
        let tokens = &self.tokens[self.offsets[m]..self.offsets[m] + n];
        // The best predecessor by score alone; its token is copied once.
        let (mut from, mut score) = (0, f64::NEG_INFINITY);
        for (i, tok) in tokens.iter().enumerate() {
            let s = tok.score + hmm.log_trans()[i * n + j];
            if s > score {
                (from, score) = (i, s);
            }
        }
        let mut best = if score > f64::NEG_INFINITY {
            Token {
                score,
                ..tokens[from]
            }
        } else {
            NONE
        };
        if m == 0 {
            for &a in &self.live_exits {
                let tok = self.exits[a];
                let score = tok.score + self.exit + hmm.log_start()[j];
                if score > best.score {
                    let span = Span {
                        action: self.group[a],
                        start: tok.start,
                        end: t - 1,
                    };
                    best = Token {
                        score,
                        start: 0,
                        last: Some(span),
                    };
                }
            }
            return best;
        }
        let score = from_background.score + self.enter + hmm.log_start()[j];
        if self.enterable[m] && score > best.score {
            best = Token {
                score,
                start: t,
                last: from_background.last,
            };
        }
        for tok in &self.switchers {
            let score = tok.score + self.switch + hmm.log_start()[j];
            if score > best.score {
                best = Token { score, ..*tok };
            }
        }
        best
    }

    /// The tokens path `m` may switch from at frame `t`, in path order: the best of each other
    /// path of its action that has lasted `switch_after` (the same for every state of `m`, so
    /// found once, not per state; an impossible one never wins and is left out).
    fn find_switchers(&mut self, paths: usize, m: usize, t: u64) {
        self.switchers.clear();
        if m == 0 || self.switch == f64::NEG_INFINITY {
            return;
        }
        for other in 1..paths {
            let tok = self.model_best[other];
            if other != m
                && self.group[other] == self.group[m]
                && tok.score > f64::NEG_INFINITY
                && t - tok.start >= self.switch_after
            {
                self.switchers.push(tok);
            }
        }
    }

    /// Keeps scores near 0 so a long stream never underflows, and drops paths reached only
    /// by switching once they are far behind the best, so they cost nothing between segments.
    fn rescale_and_prune(&mut self, paths: usize) {
        let top = self
            .next
            .iter()
            .map(|t| t.score)
            .fold(f64::NEG_INFINITY, f64::max);
        if top.is_finite() {
            self.next.iter_mut().for_each(|t| t.score -= top);
        }
        for m in 1..paths {
            if !self.enterable[m] {
                for tok in &mut self.next[self.offsets[m]..self.offsets[m + 1]] {
                    if tok.score < -SWITCH_BEAM {
                        *tok = NONE;
                    }
                }
            }
        }
    }
}
