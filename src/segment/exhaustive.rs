//! The exhaustive search: every action, every start, every end, scored from scratch. A test
//! oracle and a baseline for the online decoder, not for streams.
//!
//! [`best_single_segment`] scores each candidate `(action, start, end)` exactly as the online
//! decoder scores a path with one segment: the best background path before it, the entry
//! penalty, the action's best path over the segment (from its start distribution), the exit
//! penalty, and the best background path after it (from its start distribution). With no
//! minimum duration the decoder is exact Viterbi over the same composite model, so on a stream
//! whose best path holds one segment the two must agree exactly.
//!
//! Cost: `O(K · T² · N²)` for K actions of N states over T frames (the thesis's search is of
//! the same order), against the decoder's `O(T · Σ N²)`.

use std::borrow::Borrow;

use crate::model::hmm::Hmm;
use crate::model::logmath::LOG_FLOOR;

use super::decoder::Span;

/// `best[t]` = the best Viterbi score of `hmm` over `obs[..t+1]` ending anywhere (from its start
/// distribution), for every t.
fn prefix_scores(hmm: &Hmm, obs: &[f64], dim: usize) -> Vec<f64> {
    let n = hmm.states();
    let frames = obs.len() / dim;
    let mut delta: Vec<f64> = (0..n)
        .map(|j| hmm.log_start()[j] + hmm.emission.log_prob(j, &obs[..dim]))
        .collect();
    let mut best = Vec::with_capacity(frames);
    best.push(delta.iter().copied().fold(f64::NEG_INFINITY, f64::max));
    let mut next = vec![0.0; n];
    for t in 1..frames {
        let o = &obs[t * dim..(t + 1) * dim];
        for (j, slot) in next.iter_mut().enumerate() {
            let into = (0..n)
                .map(|i| delta[i] + hmm.log_trans()[i * n + j])
                .fold(f64::NEG_INFINITY, f64::max);
            *slot = into + hmm.emission.log_prob(j, o);
        }
        std::mem::swap(&mut delta, &mut next);
        best.push(delta.iter().copied().fold(f64::NEG_INFINITY, f64::max));
    }
    best
}

/// `best[t]` = the best Viterbi score of `hmm` over `obs[t..]` starting from its start
/// distribution at frame t, for every t.
fn suffix_scores(hmm: &Hmm, obs: &[f64], dim: usize) -> Vec<f64> {
    let n = hmm.states();
    let frames = obs.len() / dim;
    // beta[i] = best score of frames t+1.. given state i at t.
    let mut beta = vec![0.0; n];
    let mut next = vec![0.0; n];
    let mut best = vec![f64::NEG_INFINITY; frames];
    for t in (0..frames).rev() {
        let o = &obs[t * dim..(t + 1) * dim];
        best[t] = (0..n)
            .map(|i| hmm.log_start()[i] + hmm.emission.log_prob(i, o) + beta[i])
            .fold(f64::NEG_INFINITY, f64::max);
        if t > 0 {
            for (i, slot) in next.iter_mut().enumerate() {
                *slot = (0..n)
                    .map(|j| hmm.log_trans()[i * n + j] + hmm.emission.log_prob(j, o) + beta[j])
                    .fold(f64::NEG_INFINITY, f64::max);
            }
            std::mem::swap(&mut beta, &mut next);
        }
    }
    best
}

/// The best single segment over `obs` (flat, `dim` per frame) for `models` (background first),
/// with the decoder's penalties and minimum stays, and its path score; `None` when the best
/// one-segment path scores below the path that stays in the background throughout.
pub fn best_single_segment(
    models: &[Hmm],
    obs: &[f64],
    min_frames: &[u64],
    enter_log_prob: f64,
    exit_log_prob: f64,
) -> Option<(Span, f64)> {
    let dim = models[0].emission.dim().max(1);
    let frames = obs.len() / dim;
    if frames == 0 {
        return None;
    }
    let before = prefix_scores(&models[0], obs, dim);
    let after = suffix_scores(&models[0], obs, dim);
    let mut best: Option<(Span, f64)> = None;
    for (a, hmm) in models.iter().enumerate().skip(1) {
        for s in 0..frames {
            let lead = if s == 0 { 0.0 } else { before[s - 1] };
            let inside = prefix_scores(hmm, &obs[s * dim..], dim);
            for (len, score) in inside.iter().enumerate() {
                let e = s + len;
                let tail = if e + 1 == frames {
                    0.0
                } else {
                    if ((e + 1 - s) as u64) < min_frames[a] {
                        continue;
                    }
                    exit_log_prob + after[e + 1]
                };
                let total = lead + enter_log_prob + score + tail;
                if total > LOG_FLOOR * frames as f64 * 4.0 && best.is_none_or(|(_, b)| total > b) {
                    best = Some((
                        Span {
                            action: a,
                            start: s as u64,
                            end: e as u64,
                        },
                        total,
                    ));
                }
            }
        }
    }
    let stay = before[frames - 1];
    best.filter(|(_, score)| *score > stay)
}

/// One window the thesis's search accepted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Window {
    /// The span (observation frames) and its action model index.
    pub span: Span,
    /// `ln P(window | action) − ln P(window | background)`.
    pub log_ratio: f64,
}

/// The thesis's exhaustive window search (§4.3.1), made fair across lengths by scoring each
/// window with its log-likelihood ratio against the background model rather than the raw
/// log-likelihood (which favours short windows). Every start frame, every window length from
/// `max_frames[a]` down to `min_frames[a]`, every action model: the best-scoring window with a
/// positive ratio is accepted, its frames set aside, and the search repeats on what is left
/// (the thesis's "classify the best pair, set it aside, repeat").
///
/// One forward pass per (start, model) gives every length at once, so the cost is
/// `O(T · L · K · N²)` per round for T frames, the longest window L and K models.
pub fn thesis_search<M: Borrow<Hmm>>(
    models: &[M],
    obs: &[f64],
    min_frames: &[u64],
    max_frames: &[u64],
) -> Vec<Window> {
    use crate::model::hmm::OnlineForward;
    let models: Vec<&Hmm> = models.iter().map(Borrow::borrow).collect();
    let dim = models[0].emission.dim().max(1);
    let frames = obs.len() / dim;
    let mut taken = vec![false; frames];
    let mut forwards: Vec<OnlineForward> = models.iter().map(|h| OnlineForward::new(h)).collect();
    let mut accepted = Vec::new();
    let mut background = vec![0.0; 0];
    loop {
        let mut best: Option<Window> = None;
        for start in 0..frames {
            if taken[start] {
                continue;
            }
            let longest = max_frames.iter().skip(1).copied().max().unwrap_or(0) as usize;
            let end_limit = (start + longest).min(frames);
            // The background's log-likelihood of every prefix of the window from `start`.
            background.clear();
            forwards[0].reset();
            for t in start..end_limit {
                if taken[t] {
                    break;
                }
                background.push(forwards[0].step(models[0], &obs[t * dim..(t + 1) * dim]));
            }
            for a in 1..models.len() {
                forwards[a].reset();
                for (len, t) in (start..start + background.len()).enumerate() {
                    let ll = forwards[a].step(models[a], &obs[t * dim..(t + 1) * dim]);
                    let n = (len + 1) as u64;
                    if n < min_frames[a] || n > max_frames[a] {
                        continue;
                    }
                    let log_ratio = ll - background[len];
                    if log_ratio > 0.0 && best.is_none_or(|b| log_ratio > b.log_ratio) {
                        best = Some(Window {
                            span: Span {
                                action: a,
                                start: start as u64,
                                end: t as u64,
                            },
                            log_ratio,
                        });
                    }
                }
            }
        }
        let Some(window) = best else { break };
        for t in window.span.start..=window.span.end {
            taken[t as usize] = true;
        }
        accepted.push(window);
    }
    accepted.sort_by_key(|w| w.span.start);
    accepted
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::hmm::Emission;
    use crate::segment::decoder::Decoder;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn model(means: &[f64], stay: f64) -> Hmm {
        let n = means.len();
        let trans: Vec<f64> = (0..n * n)
            .map(|k| {
                if n == 1 {
                    1.0
                } else if k / n == k % n {
                    stay
                } else {
                    (1.0 - stay) / (n - 1) as f64
                }
            })
            .collect();
        Hmm::new(
            &vec![1.0 / n as f64; n],
            &trans,
            Emission::gaussian(1, means.to_vec(), vec![1.0; n]),
        )
        .unwrap()
    }

    /// The decoder's final path as a span (its last completed segment, or the open one).
    fn decoder_span(
        models: &[Hmm],
        obs: &[f64],
        min: &[u64],
        enter: f64,
        exit: f64,
    ) -> Option<Span> {
        let mut d = Decoder::new(models, min, enter, exit);
        for x in obs {
            d.step(models, &[*x]);
        }
        match d.best_path() {
            (0, _, last) => last,
            (action, start, _) => Some(Span {
                action,
                start,
                end: obs.len() as u64 - 1,
            }),
        }
    }

    #[test]
    fn the_online_decoder_agrees_with_the_exhaustive_search() {
        // Background, two 3-state actions; streams: background, one action, background.
        let models = [
            model(&[0.0, 0.5, -0.5], 0.8),
            model(&[4.0, 5.0, 6.0], 0.7),
            model(&[-4.0, -5.5, -6.0], 0.7),
        ];
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let mut agreed = 0;
        for trial in 0..40 {
            let action = 1 + trial % 2;
            let lengths = [10 + trial % 17, 15 + (trial * 7) % 23, 5 + (trial * 3) % 11];
            let mut obs = Vec::new();
            for (piece, &len) in lengths.iter().enumerate() {
                let which = if piece == 1 { action } else { 0 };
                obs.extend(models[which].sample(len, &mut rng).1);
            }
            // No minimum stay: the decoder is exact Viterbi over the composite model.
            let min = [0, 0, 0];
            let oracle = best_single_segment(&models, &obs, &min, -8.0, -8.0).map(|(s, _)| s);
            let online = decoder_span(&models, &obs, &min, -8.0, -8.0);
            assert_eq!(online, oracle, "trial {trial}");
            let truth = Span {
                action,
                start: lengths[0] as u64,
                end: (lengths[0] + lengths[1] - 1) as u64,
            };
            agreed += usize::from(oracle.is_some_and(|o| {
                o.action == truth.action
                    && o.start.abs_diff(truth.start) <= 1
                    && o.end.abs_diff(truth.end) <= 1
            }));
        }
        // And both find the inserted action near its true place in most trials.
        assert!(agreed >= 35, "{agreed} of 40 within a frame");
    }

    #[test]
    fn the_thesis_search_finds_each_action_once() {
        let models = [model(&[0.0], 1.0), model(&[6.0], 1.0), model(&[-6.0], 1.0)];
        let plan = [(0, 30), (1, 40), (0, 20), (2, 50), (0, 25)];
        let means = [0.0, 6.0, -6.0];
        let mut obs = Vec::new();
        for (m, n) in plan {
            obs.extend((0..n).map(|t| means[m] + 0.7 * ((t as f64) * 2.1).sin()));
        }
        let windows = thesis_search(&models, &obs, &[0, 10, 10], &[0, 80, 80]);
        let spans: Vec<Span> = windows.iter().map(|w| w.span).collect();
        assert_eq!(
            spans,
            vec![
                Span {
                    action: 1,
                    start: 30,
                    end: 69
                },
                Span {
                    action: 2,
                    start: 90,
                    end: 139
                }
            ]
        );
    }
}
