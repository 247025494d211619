//! Quantisation for discrete HMMs: fixed bins per value, or one symbol per frame from a
//! k-means codebook.
//!
//! Fixed bins (METHOD.md §1): `q = floor(v / step)`, so 0 for `0 ≤ v < step`, −1 for
//! `−step ≤ v < 0`, and so on; the thesis's steps are 3 deg/s for angles and 3 cm/s for
//! positions. Values are clamped to `±max_bin` so the alphabet is finite (`2·max_bin + 1`
//! symbols per dimension after [`FixedBins::symbol`]).
//!
//! The codebook is k-means (k-means++ seeding from a seeded ChaCha RNG, then Lloyd
//! iterations), written here because encoding must run per frame with no allocation on our
//! flat frame layout, and the codebook is stored in our model files.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::features::Column;

/// Fixed-width bins per value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedBins {
    /// Bin width for angular columns (deg/s).
    pub angular_step: f64,
    /// Bin width for every other column (cm/s, leg lengths, …).
    pub linear_step: f64,
    /// Largest bin magnitude; values beyond are clamped.
    pub max_bin: i32,
}

impl FixedBins {
    /// The thesis's bins: 3 deg/s and 3 cm/s, clamped to ±100.
    pub fn thesis() -> FixedBins {
        FixedBins {
            angular_step: 3.0,
            linear_step: 3.0,
            max_bin: 100,
        }
    }

    /// The bin of `value` in a column of this unit.
    pub fn bin(&self, value: f64, column: &Column) -> i32 {
        let step = if column.unit.is_angular() {
            self.angular_step
        } else {
            self.linear_step
        };
        let q = (value / step).floor();
        q.clamp(-(self.max_bin as f64), self.max_bin as f64) as i32
    }

    /// The bin as a symbol `0 ..= 2·max_bin` (for categorical emissions).
    pub fn symbol(&self, value: f64, column: &Column) -> usize {
        (self.bin(value, column) + self.max_bin) as usize
    }
}

/// A k-means codebook: `k` centroids of `dim` values.
#[derive(Debug, Clone, PartialEq)]
pub struct Codebook {
    dim: usize,
    centroids: Vec<f64>,
}

fn distance2(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

impl Codebook {
    /// Fits `k` centroids to `rows` (flat, `dim` values each) with `iterations` Lloyd steps
    /// after k-means++ seeding from `seed`. Returns `None` for no rows, `k = 0` or `dim = 0`.
    pub fn fit(
        rows: &[f64],
        dim: usize,
        k: usize,
        iterations: usize,
        seed: u64,
    ) -> Option<Codebook> {
        if dim == 0 || k == 0 || rows.len() < dim {
            return None;
        }
        let n = rows.len() / dim;
        let row = |i: usize| &rows[i * dim..(i + 1) * dim];
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut centroids = Vec::with_capacity(k * dim);
        centroids.extend_from_slice(row(rng.random_range(0..n)));
        let mut nearest = vec![f64::INFINITY; n];
        while centroids.len() < k * dim {
            let last = &centroids[centroids.len() - dim..];
            for (i, d) in nearest.iter_mut().enumerate() {
                *d = d.min(distance2(row(i), last));
            }
            let total: f64 = nearest.iter().sum();
            let pick = if total > 0.0 {
                let mut target = rng.random::<f64>() * total;
                nearest
                    .iter()
                    .position(|d| {
                        target -= d;
                        target <= 0.0
                    })
                    .unwrap_or(n - 1)
            } else {
                rng.random_range(0..n)
            };
            centroids.extend_from_slice(row(pick));
        }
        let mut book = Codebook { dim, centroids };
        let mut sums = vec![0.0; k * dim];
        let mut counts = vec![0usize; k];
        for _ in 0..iterations {
            sums.iter_mut().for_each(|s| *s = 0.0);
            counts.iter_mut().for_each(|c| *c = 0);
            for i in 0..n {
                let c = book.encode(row(i));
                counts[c] += 1;
                for (s, v) in sums[c * dim..(c + 1) * dim].iter_mut().zip(row(i)) {
                    *s += v;
                }
            }
            for c in 0..k {
                // An empty cluster keeps its centroid.
                if counts[c] > 0 {
                    for d in 0..dim {
                        book.centroids[c * dim + d] = sums[c * dim + d] / counts[c] as f64;
                    }
                }
            }
        }
        Some(book)
    }

    /// A codebook from stored centroids (`k × dim`, flat); `None` if they do not fit `dim`.
    pub fn from_parts(dim: usize, centroids: Vec<f64>) -> Option<Codebook> {
        (dim > 0 && !centroids.is_empty() && centroids.len() % dim == 0)
            .then_some(Codebook { dim, centroids })
    }

    /// Number of symbols.
    pub fn len(&self) -> usize {
        self.centroids.len() / self.dim
    }

    /// Whether the codebook is empty (never, once fitted).
    pub fn is_empty(&self) -> bool {
        self.centroids.is_empty()
    }

    /// Values per frame.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// The centroids, flat.
    pub fn centroids(&self) -> &[f64] {
        &self.centroids
    }

    /// The symbol (nearest centroid) of one frame. Allocates nothing.
    pub fn encode(&self, frame: &[f64]) -> usize {
        self.centroids
            .chunks_exact(self.dim)
            .enumerate()
            .map(|(i, c)| (i, distance2(frame, c)))
            .fold(
                (0, f64::INFINITY),
                |best, (i, d)| if d < best.1 { (i, d) } else { best },
            )
            .0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::transforms::features::Unit;

    #[test]
    fn fixed_bins_follow_the_thesis_and_clamp() {
        let bins = FixedBins::thesis();
        let angular = Column {
            name: "a".into(),
            unit: Unit::DegPerSec,
        };
        let linear = Column {
            name: "b".into(),
            unit: Unit::CmPerSec,
        };
        assert_eq!(bins.bin(0.0, &angular), 0);
        assert_eq!(bins.bin(2.99, &angular), 0);
        assert_eq!(bins.bin(3.0, &angular), 1);
        assert_eq!(bins.bin(-0.1, &linear), -1);
        assert_eq!(bins.bin(1e9, &linear), 100);
        assert_eq!(bins.symbol(-1e9, &linear), 0);
    }

    #[test]
    fn codebook_finds_separated_clusters_reproducibly() {
        let mut rows = Vec::new();
        for i in 0..300 {
            let centre = [[0.0, 0.0], [10.0, 0.0], [0.0, 10.0]][i % 3];
            let jitter = (i as f64 * 0.37).sin() * 0.5;
            rows.extend_from_slice(&[centre[0] + jitter, centre[1] - jitter]);
        }
        let a = Codebook::fit(&rows, 2, 3, 20, 7).unwrap();
        let b = Codebook::fit(&rows, 2, 3, 20, 7).unwrap();
        assert_eq!(a, b, "same seed, same codebook");
        let symbols: Vec<usize> = (0..3).map(|i| a.encode(&rows[i * 2..i * 2 + 2])).collect();
        assert_eq!(symbols.len(), 3);
        assert!(symbols[0] != symbols[1] && symbols[1] != symbols[2] && symbols[0] != symbols[2]);
        for i in 0..300 {
            assert_eq!(a.encode(&rows[i * 2..i * 2 + 2]), symbols[i % 3]);
        }
        assert!(Codebook::fit(&[], 2, 3, 5, 1).is_none());
    }
}
