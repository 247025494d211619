//! The distances of nearest-neighbour classification and segmentation: frame distances
//! (absolute, pseudo-Euclidean), the thesis's alignment, whole-sample DTW and subsequence DTW
//! (the module above gives the definitions).

use super::{Knn, Metric};

impl Knn {
    pub(super) fn frame_distance(&self, metric: Metric, a: &[f32], b: &[f32]) -> f64 {
        match metric {
            Metric::Abs => a.iter().zip(b).map(|(x, y)| (x - y).abs() as f64).sum(),
            Metric::Euclid | Metric::Dtw => self
                .joints
                .iter()
                .map(|g| {
                    g.iter()
                        .map(|&i| ((a[i] - b[i]) as f64).powi(2))
                        .sum::<f64>()
                        .sqrt()
                })
                .sum(),
        }
    }

    /// The thesis's alignment: the best start of `reference` in `test` (rows not in `free` are
    /// excluded) and the mean frame distance from there; `None` if it does not fit.
    pub(super) fn align(
        &self,
        metric: Metric,
        reference: &[f32],
        test: &[f32],
        free: &[bool],
        whole: bool,
    ) -> Option<(usize, usize, f64)> {
        let d = self.dim();
        let (r, t) = (reference.len() / d, test.len() / d);
        if r == 0 || t == 0 {
            return None;
        }
        // A whole clip may be shorter than the reference: compare over the overlap.
        let m = if whole { r.min(t) } else { r };
        if m > t {
            return None;
        }
        let first = &reference[..d];
        let fits = |n: usize| free[n..n + m].iter().all(|f| *f);
        let n = (0..=t - m)
            .filter(|&n| fits(n))
            .map(|n| {
                (
                    n,
                    self.frame_distance(metric, first, &test[n * d..(n + 1) * d]),
                )
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))?
            .0;
        let total: f64 = (0..m)
            .map(|i| {
                self.frame_distance(
                    metric,
                    &reference[i * d..(i + 1) * d],
                    &test[(n + i) * d..(n + i + 1) * d],
                )
            })
            .sum();
        Some((n, n + m - 1, total / m as f64))
    }

    /// Banded DTW between two whole samples, normalised by the sum of their lengths.
    pub fn dtw(&self, a: &[f32], b: &[f32]) -> f64 {
        let d = self.dim();
        let (n, m) = (a.len() / d, b.len() / d);
        if n == 0 || m == 0 {
            return f64::INFINITY;
        }
        let band = ((self.band * n.max(m) as f64).ceil() as usize).max(n.abs_diff(m));
        let mut prev = vec![f64::INFINITY; m + 1];
        let mut cur = vec![f64::INFINITY; m + 1];
        prev[0] = 0.0;
        for i in 1..=n {
            cur.fill(f64::INFINITY);
            // Row i covers columns within the band around the diagonal i·m/n.
            let centre = i * m / n;
            let lo = centre.saturating_sub(band).max(1);
            let hi = (centre + band).min(m);
            for j in lo..=hi {
                let c = self.frame_distance(
                    Metric::Dtw,
                    &a[(i - 1) * d..i * d],
                    &b[(j - 1) * d..j * d],
                );
                cur[j] = c + prev[j - 1].min(prev[j]).min(cur[j - 1]);
            }
            std::mem::swap(&mut prev, &mut cur);
        }
        prev[m] / (n + m) as f64
    }

    /// Subsequence DTW of `reference` in `test` (free start and end; rows not in `free` cost
    /// infinity): (first row, last row, cost / (reference + match length)).
    pub(super) fn subsequence(
        &self,
        reference: &[f32],
        test: &[f32],
        free: &[bool],
    ) -> Option<(usize, usize, f64)> {
        let d = self.dim();
        let (r, t) = (reference.len() / d, test.len() / d);
        if r == 0 || t == 0 {
            return None;
        }
        let mut prev = vec![(f64::INFINITY, 0usize); t];
        let mut cur = vec![(f64::INFINITY, 0usize); t];
        for i in 0..r {
            let row = &reference[i * d..(i + 1) * d];
            for j in 0..t {
                let c = if free[j] {
                    self.frame_distance(Metric::Dtw, row, &test[j * d..(j + 1) * d])
                } else {
                    f64::INFINITY
                };
                let best = if i == 0 {
                    (0.0, j)
                } else {
                    let mut b = prev[j];
                    if j > 0 {
                        for cand in [prev[j - 1], cur[j - 1]] {
                            if cand.0 < b.0 {
                                b = cand;
                            }
                        }
                    }
                    b
                };
                cur[j] = (c + best.0, best.1);
            }
            std::mem::swap(&mut prev, &mut cur);
        }
        // A match between half and twice the reference's length (a warp beyond that is not
        // the same motion).
        (0..t)
            .filter(|&j| prev[j].0.is_finite())
            .filter(|&j| {
                let len = j - prev[j].1 + 1;
                2 * len >= r && len <= 2 * r
            })
            .map(|j| {
                let (cost, start) = prev[j];
                (start, j, cost / (r + j - start + 1) as f64)
            })
            .min_by(|a, b| a.2.total_cmp(&b.2))
    }

    /// Distance of a whole test sample to a reference.
    pub fn distance(&self, metric: Metric, reference: &[f32], test: &[f32]) -> f64 {
        match metric {
            Metric::Dtw => self.dtw(reference, test),
            _ => {
                let free = vec![true; test.len() / self.dim().max(1)];
                self.align(metric, reference, test, &free, true)
                    .map_or(f64::INFINITY, |a| a.2)
            }
        }
    }
}
