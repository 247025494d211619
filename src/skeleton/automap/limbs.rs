//! Limbs: mirrored pairs of chains, and the joints within one chain.

use super::pose::{Rest, leaves};

/// A pair of mirrored chains from a common ancestor.
#[derive(Debug, Clone)]
pub(super) struct Pair {
    pub(super) ancestor: usize,
    /// The joints below `ancestor` down to each end, in order.
    pub(super) chains: [Vec<usize>; 2],
    pub(super) length: f64,
}

fn mirrored(a: &[f64], b: &[f64]) -> bool {
    let total: f64 = a.iter().sum();
    a.len() == b.len()
        && total > 0.0
        && a.iter()
            .zip(b)
            .all(|(x, y)| (x - y).abs() <= 0.15 * x.max(*y) + 1e-3 * total)
}

/// Every mirrored pair of end chains, longest first.
pub(super) fn pairs(rest: &Rest) -> Vec<Pair> {
    let ends = leaves(rest.skeleton);
    let paths: Vec<Vec<usize>> = ends.iter().map(|&e| rest.path(e)).collect();
    let mut found = Vec::new();
    for i in 0..ends.len() {
        for k in i + 1..ends.len() {
            let (pa, pb) = (&paths[i], &paths[k]);
            let common = pa.iter().zip(pb).take_while(|(x, y)| x == y).count();
            if common == 0 {
                continue;
            }
            let ancestor = pa[common - 1];
            let (ca, cb) = (pa[common..].to_vec(), pb[common..].to_vec());
            let (sa, sb) = (rest.segments(ancestor, &ca), rest.segments(ancestor, &cb));
            if mirrored(&sa, &sb) {
                let length = sa.iter().sum();
                found.push(Pair {
                    ancestor,
                    chains: [ca, cb],
                    length,
                });
            }
        }
    }
    found.sort_by(|a, b| b.length.total_cmp(&a.length));
    found
}

/// A limb's two long segments (thigh and shin, upper arm and forearm), as indices into its
/// segments: the last segment at least half as long as the longest, and the segment of some
/// length before it. From the end, because the segment before the upper arm can be longer than
/// it (HDM05's clavicles are), while those after the forearm and shin (hand, foot) are short.
fn long_segments(segments: &[f64]) -> Option<(usize, usize)> {
    let longest = segments.iter().copied().fold(0.0, f64::max);
    let second = (0..segments.len())
        .rev()
        .find(|&i| segments[i] >= 0.5 * longest)?;
    let first = (0..second).rev().find(|&i| segments[i] > 0.0)?;
    Some((first, second))
}

/// A limb chain's joints: `(upper, lower, end, after end, before upper)`; segment `i` starts at
/// `from` (i = 0) or `chain[i - 1]`.
pub(super) struct Limb {
    pub(super) upper: Option<usize>,
    pub(super) lower: Option<usize>,
    pub(super) end: Option<usize>,
    pub(super) after: Option<usize>,
    pub(super) before: Option<usize>,
}

pub(super) fn limb(rest: &Rest, from: usize, chain: &[usize]) -> Limb {
    let segments = rest.segments(from, chain);
    let start = |i: usize| {
        if i == 0 {
            Some(from)
        } else {
            chain.get(i - 1).copied()
        }
    };
    let Some((first, second)) = long_segments(&segments) else {
        return Limb {
            upper: None,
            lower: None,
            end: None,
            after: None,
            before: None,
        };
    };
    // A segment ends at the start of the next one (the chain's joint i).
    let end = chain.get(second).copied();
    // The joint after the end: the next one that starts a segment of some length.
    let after = (second + 1..chain.len())
        .find(|&k| segments[k] > 0.0)
        .map(|k| chain[k]);
    let before = (0..first)
        .rev()
        .find(|&i| segments[i] > 0.0 && i > 0)
        .and_then(start);
    Limb {
        upper: start(first),
        lower: start(second),
        end,
        after,
        before,
    }
}
