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
//! Cost per frame: `Σ_m N_m²` for the in-model transitions, plus `O(S)` to find each action's
//! best exit and `O(N_bg · K)` to enter the background (S = all states, K actions): with a
//! background and two actions of 8 states, about 200 multiply-adds and the emissions. No
//! allocation.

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

#[derive(Debug, Clone, Copy, PartialEq)]
struct Token {
    score: f64,
    /// Start of the current action segment (action states only).
    start: u64,
    /// The last segment this path completed.
    last: Option<Span>,
}

const NONE: Token = Token {
    score: f64::NEG_INFINITY,
    start: 0,
    last: None,
};

/// The composite decoder. Model 0 is the background; 1.. are the actions.
#[derive(Debug, Clone)]
pub struct Decoder {
    offsets: Vec<usize>,
    /// Shortest stay in each model before leaving (0 for the background).
    min_frames: Vec<u64>,
    enter: f64,
    exit: f64,
    tokens: Vec<Token>,
    next: Vec<Token>,
    emission: Vec<f64>,
    /// Each action's best token that may leave now.
    exits: Vec<Token>,
    frame: u64,
}

impl Decoder {
    /// A decoder over `models` (background first) with per-model minimum stays.
    pub fn new(
        models: &[Hmm],
        min_frames: &[u64],
        enter_log_prob: f64,
        exit_log_prob: f64,
    ) -> Decoder {
        let mut offsets = vec![0];
        for m in models {
            offsets.push(offsets.last().copied().unwrap_or(0) + m.states());
        }
        let total = *offsets.last().unwrap_or(&0);
        Decoder {
            offsets,
            min_frames: min_frames.to_vec(),
            enter: enter_log_prob,
            exit: exit_log_prob,
            tokens: vec![NONE; total],
            next: vec![NONE; total],
            emission: vec![0.0; total],
            exits: vec![NONE; models.len()],
            frame: 0,
        }
    }

    /// Forgets the stream.
    pub fn reset(&mut self) {
        self.frame = 0;
    }

    /// Observation frames seen.
    pub fn frame(&self) -> u64 {
        self.frame
    }

    fn states(&self, m: usize) -> std::ops::Range<usize> {
        self.offsets[m]..self.offsets[m + 1]
    }

    /// The best token's state and model.
    fn best(&self) -> (usize, usize) {
        let (state, _) =
            self.tokens
                .iter()
                .enumerate()
                .fold((0, f64::NEG_INFINITY), |b, (i, t)| {
                    if t.score > b.1 { (i, t.score) } else { b }
                });
        let model = (0..self.offsets.len() - 1)
            .find(|&m| self.states(m).contains(&state))
            .unwrap_or(0);
        (state, model)
    }

    /// Takes one observation.
    pub fn step(&mut self, models: &[Hmm], obs: &[f64]) {
        let t = self.frame;
        for (m, hmm) in models.iter().enumerate() {
            let range = self.states(m);
            for (k, j) in range.enumerate() {
                self.emission[j] = hmm.emission.log_prob(k, obs);
            }
        }
        if t == 0 {
            for (m, hmm) in models.iter().enumerate() {
                let entry = if m == 0 { 0.0 } else { self.enter };
                for (k, j) in self.states(m).enumerate() {
                    self.tokens[j] = Token {
                        score: entry + hmm.log_start()[k] + self.emission[j],
                        start: 0,
                        last: None,
                    };
                }
            }
            self.frame = 1;
            return;
        }
        // The best background token (to enter an action) and each action's best exit.
        let background = self.states(0);
        let from_background = self.tokens[background.clone()]
            .iter()
            .copied()
            .fold(NONE, |b, tok| if tok.score > b.score { tok } else { b });
        for a in 1..models.len() {
            let mut best = NONE;
            for i in self.states(a) {
                let tok = self.tokens[i];
                if t - tok.start >= self.min_frames[a] && tok.score > best.score {
                    best = tok;
                }
            }
            self.exits[a] = best;
        }
        for (m, hmm) in models.iter().enumerate() {
            let n = hmm.states();
            let base = self.offsets[m];
            for j in 0..n {
                let mut best = NONE;
                for i in 0..n {
                    let tok = self.tokens[base + i];
                    let score = tok.score + hmm.log_trans()[i * n + j];
                    if score > best.score {
                        best = Token { score, ..tok };
                    }
                }
                if m == 0 {
                    for a in 1..models.len() {
                        let tok = self.exits[a];
                        let score = tok.score + self.exit + hmm.log_start()[j];
                        if score > best.score {
                            let span = Span {
                                action: a,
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
                } else {
                    let score = from_background.score + self.enter + hmm.log_start()[j];
                    if score > best.score {
                        best = Token {
                            score,
                            start: t,
                            last: from_background.last,
                        };
                    }
                }
                best.score += self.emission[base + j];
                self.next[base + j] = best;
            }
        }
        // Keep scores near 0 so a long stream never underflows.
        let top = self
            .next
            .iter()
            .map(|t| t.score)
            .fold(f64::NEG_INFINITY, f64::max);
        if top.is_finite() {
            self.next.iter_mut().for_each(|t| t.score -= top);
        }
        std::mem::swap(&mut self.tokens, &mut self.next);
        self.frame += 1;
    }

    /// On the best path now: the model (0 = background), the current segment's start (for an
    /// action), and the last completed segment.
    pub fn best_path(&self) -> (usize, u64, Option<Span>) {
        let (state, model) = self.best();
        let tok = self.tokens[state];
        (model, tok.start, tok.last)
    }

    /// Each model's best score (log, relative), for normalised likelihoods.
    pub fn model_scores(&self, out: &mut [f64]) {
        for (m, slot) in out.iter_mut().enumerate().take(self.offsets.len() - 1) {
            *slot = self.tokens[self.states(m)]
                .iter()
                .map(|t| t.score)
                .fold(f64::NEG_INFINITY, f64::max);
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
