//! Dynamic time warping as an alignment (METHOD.md §3 lists it beside piecewise warping):
//! the least-cost monotone matching of two takes' frames, on the changed joints' poses (less
//! their mean).
//!
//! Written here rather than taken from a crate: the path (not only the distance) is needed, on
//! multi-dimensional frames, within a band; the nearest-neighbour classifier's DTW
//! ([`crate::model::knn`]) gives distances on `f32` feature rows only.

use crate::frame::Motion;
use crate::skeleton::Skeleton;

/// Each frame's pose: per joint of `joints`, its local rotation as a rotation vector (three
/// numbers, continuous where Euler angles wrap).
pub fn pose_rows(skeleton: &Skeleton, joints: &[usize], motion: &Motion) -> Vec<f64> {
    let mut out = Vec::with_capacity(motion.len() * joints.len() * 3);
    for f in motion.frames() {
        for &j in joints {
            let v = super::joints::rotation(skeleton, j, f).scaled_axis();
            out.extend([v.x, v.y, v.z]);
        }
    }
    out
}

/// `rows` (`dim` columns) less their mean per column: what the alignment matches, so that two
/// takes whose poses differ by an offset (as styles do) still match by their movement.
pub fn centred(rows: &[f64], dim: usize) -> Vec<f64> {
    let dim = dim.max(1);
    let n = (rows.len() / dim).max(1);
    let mut mean = vec![0.0; dim];
    for row in rows.chunks_exact(dim) {
        for (m, x) in mean.iter_mut().zip(row) {
            *m += x / n as f64;
        }
    }
    rows.chunks_exact(dim)
        .flat_map(|row| {
            row.iter()
                .zip(&mean)
                .map(|(x, m)| x - m)
                .collect::<Vec<_>>()
        })
        .collect()
}

/// The least-cost monotone path from `(0, 0)` to `(n − 1, m − 1)` matching the rows of `a`
/// (`n × dim`) to those of `b` (`m × dim`), with squared Euclidean cost per matched pair and
/// steps (1, 0), (0, 1), (1, 1), within a Sakoe-Chiba band of `band · max(n, m)` frames
/// around the diagonal (widened so the corners are reachable). Empty if either is empty.
pub fn path(a: &[f64], b: &[f64], dim: usize, band: f64) -> Vec<(usize, usize)> {
    let dim = dim.max(1);
    let (n, m) = (a.len() / dim, b.len() / dim);
    if n == 0 || m == 0 {
        return Vec::new();
    }
    let width = ((band.max(0.0) * n.max(m) as f64).ceil() as usize).max(n.abs_diff(m) + 1);
    let inside = |i: usize, j: usize| {
        // The diagonal from (0, 0) to (n − 1, m − 1), at row i.
        let centre = if n > 1 {
            i as f64 * (m - 1) as f64 / (n - 1) as f64
        } else {
            0.0
        };
        (j as f64 - centre).abs() <= width as f64
    };
    let cost = |i: usize, j: usize| -> f64 {
        a[i * dim..(i + 1) * dim]
            .iter()
            .zip(&b[j * dim..(j + 1) * dim])
            .map(|(x, y)| (x - y).powi(2))
            .sum()
    };
    let mut total = vec![f64::INFINITY; n * m];
    for i in 0..n {
        for j in 0..m {
            if !inside(i, j) {
                continue;
            }
            let best = if i == 0 && j == 0 {
                0.0
            } else {
                let up = if i > 0 {
                    total[(i - 1) * m + j]
                } else {
                    f64::INFINITY
                };
                let left = if j > 0 {
                    total[i * m + j - 1]
                } else {
                    f64::INFINITY
                };
                let diagonal = if i > 0 && j > 0 {
                    total[(i - 1) * m + j - 1]
                } else {
                    f64::INFINITY
                };
                diagonal.min(up).min(left)
            };
            total[i * m + j] = best + cost(i, j);
        }
    }
    let (mut i, mut j) = (n - 1, m - 1);
    let mut out = vec![(i, j)];
    while i > 0 || j > 0 {
        let at = |i: usize, j: usize| total[i * m + j];
        (i, j) = match (i, j) {
            (0, j) => (0, j - 1),
            (i, 0) => (i - 1, 0),
            _ => {
                let d = at(i - 1, j - 1);
                let u = at(i - 1, j);
                let l = at(i, j - 1);
                if d <= u && d <= l {
                    (i - 1, j - 1)
                } else if u <= l {
                    (i - 1, j)
                } else {
                    (i, j - 1)
                }
            }
        };
        out.push((i, j));
    }
    out.reverse();
    out
}

/// For each of the `n` frames of the path's first sequence, the middle one of the frames of
/// the second matched to it.
pub fn matched(path: &[(usize, usize)], n: usize) -> Vec<usize> {
    let mut out = vec![0; n];
    let mut k = 0;
    while k < path.len() {
        let i = path[k].0;
        let mut end = k;
        while end + 1 < path.len() && path[end + 1].0 == i {
            end += 1;
        }
        if i < n {
            out[i] = path[(k + end) / 2].1;
        }
        k = end + 1;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sequence_matches_its_stretched_copy_frame_for_frame() {
        // b is a with every frame doubled: each frame i of a matches frames 2i and 2i + 1.
        let a: Vec<f64> = (0..20).map(|i| (i as f64 * 0.4).sin()).collect();
        let b: Vec<f64> = a.iter().flat_map(|&x| [x, x]).collect();
        let p = path(&a, &b, 1, 0.5);
        assert_eq!(p.first(), Some(&(0, 0)));
        assert_eq!(p.last(), Some(&(19, 39)));
        for &(i, j) in &p {
            assert_eq!(j / 2, i, "{p:?}");
        }
        let m = matched(&p, 20);
        assert!(m.iter().enumerate().all(|(i, &j)| j / 2 == i), "{m:?}");
        // The other way round, each frame of b finds its original.
        let back = matched(&path(&b, &a, 1, 0.5), 40);
        assert!(
            back.iter().enumerate().all(|(j, &i)| i == j / 2),
            "{back:?}"
        );
    }

    #[test]
    fn the_path_is_the_textbook_least_cost_one() {
        // Costs |a_i − b_j|²: the cheapest path waits on the repeated 1 of b.
        let a = [0.0, 1.0, 2.0];
        let b = [0.0, 1.0, 1.0, 2.0];
        assert_eq!(path(&a, &b, 1, 1.0), vec![(0, 0), (1, 1), (1, 2), (2, 3)]);
        assert!(path(&[], &b, 1, 1.0).is_empty());
        // A narrow band still reaches the far corner.
        let long: Vec<f64> = (0..30).map(f64::from).collect();
        let p = path(&a, &long, 1, 0.0);
        assert_eq!((p[0], p[p.len() - 1]), ((0, 0), (2, 29)));
    }
}
