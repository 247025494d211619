//! Nearest-neighbour classification and segmentation (METHOD.md §2, thesis §4.2), and DTW.
//!
//! References are training samples in velocity form: the recogniser's feature rows, divided by
//! each column's training standard deviation (or raw, as the thesis had them), restricted to
//! the configured joints (the thesis's lower body, or all).
//!
//! - **Frame distance**: absolute difference summed over the columns (eq. 4.1), or
//!   pseudo-Euclidean: the 3-D Euclidean distance per joint (each joint's rotation-velocity
//!   triple and position-velocity triple; one-column features count as their absolute
//!   difference), summed over joints (eq. 4.2).
//! - **Thesis alignment** (`abs`, `euclid`): the test frame nearest to the reference's first
//!   frame is where the reference starts; the distance is the mean frame distance over the
//!   reference's length from there (a mean, not the thesis's sum, so references of different
//!   lengths compare fairly).
//! - **DTW** (`dtw`, ours): dynamic time warping with the pseudo-Euclidean frame distance, in a
//!   Sakoe-Chiba band of `band` × the longer length (widened to the length difference so a path
//!   always exists), normalised by the sum of the two lengths. For segmentation, subsequence
//!   DTW (free start and end in the stream, the match between half and twice the reference's
//!   length).
//! - **Classification**: the action of the nearest reference, then the style of the nearest
//!   reference of that action. `confidence` is the runner-up margin `(d₂ − d₁) / d₂` between the
//!   best and the next class.
//! - **Segmentation** (thesis, with its greedy extension): every reference is placed at its
//!   best position in the stream; the best (reference, position) pair gives a segment, its frames
//!   are set aside, and the search repeats while the best pair is nearer than the method's
//!   threshold (the 95th percentile of the references' leave-one-out nearest distances, × 1.25,
//!   set at training).
//!
//! Cost: thesis alignment is O(T · R) frame distances per reference of R frames in a stream of
//! T; DTW O(T · R) cells (classification: O(R · band · R)).

mod distance;

use serde::{Deserialize, Serialize};

/// How two samples are compared.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, PartialOrd, Ord)]
#[serde(rename_all = "kebab-case")]
pub enum Metric {
    /// Eq. 4.1 with the thesis's alignment.
    Abs,
    /// Eq. 4.2 with the thesis's alignment.
    Euclid,
    /// DTW with the pseudo-Euclidean frame distance.
    Dtw,
}

impl Metric {
    /// Every metric.
    pub const ALL: [Metric; 3] = [Metric::Abs, Metric::Euclid, Metric::Dtw];
}

/// One reference sample.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Reference {
    /// Action class.
    pub action: String,
    /// Style.
    pub style: String,
    /// The clip it came from.
    pub file: String,
    /// Frames × [`Knn::columns`] values, scaled.
    pub rows: Vec<f32>,
}

/// The nearest-neighbour classifier: references and how to compare them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Knn {
    /// Indices of the recogniser's feature columns used.
    pub columns: Vec<usize>,
    /// Per used column, the factor applied (1 / std, or 1).
    pub scale: Vec<f64>,
    /// Groups of used-column positions compared as one joint by the pseudo-Euclidean distance.
    pub joints: Vec<Vec<usize>>,
    /// Sakoe-Chiba band, as a fraction of the longer sequence.
    pub band: f64,
    /// Segmentation thresholds per metric (mean frame distance).
    pub thresholds: Vec<(Metric, f64)>,
    /// The references.
    pub references: Vec<Reference>,
}

/// A nearest-neighbour decision.
#[derive(Debug, Clone, PartialEq)]
pub struct Nearest {
    /// Action class.
    pub action: String,
    /// Style (of the nearest reference of that action).
    pub style: String,
    /// Per action, the least distance.
    pub action_distances: Vec<(String, f64)>,
    /// Per style of the chosen action, the least distance.
    pub style_distances: Vec<(String, f64)>,
    /// Runner-up margin of the action.
    pub confidence: f64,
    /// Runner-up margin of the style.
    pub style_confidence: f64,
}

/// A segment found in a stream of rows.
#[derive(Debug, Clone, PartialEq)]
pub struct Found {
    /// Index of the reference.
    pub reference: usize,
    /// First row.
    pub start: usize,
    /// Last row (inclusive).
    pub end: usize,
    /// Mean frame distance.
    pub distance: f64,
}

impl Knn {
    /// Values per row.
    pub fn dim(&self) -> usize {
        self.columns.len()
    }

    /// Selects and scales the used columns of full feature rows (`columns` wide).
    pub fn prepare(&self, rows: &[f64], columns: usize) -> Vec<f32> {
        let mut out = Vec::with_capacity(rows.len() / columns.max(1) * self.dim());
        for row in rows.chunks_exact(columns.max(1)) {
            out.extend(
                self.columns
                    .iter()
                    .zip(&self.scale)
                    .map(|(&c, s)| (row[c] * s) as f32),
            );
        }
        out
    }

    /// Classifies prepared rows: action by the nearest reference, then style among that
    /// action's references.
    pub fn classify(&self, metric: Metric, test: &[f32]) -> Option<Nearest> {
        let distances: Vec<f64> = self
            .references
            .iter()
            .map(|r| self.distance(metric, &r.rows, test))
            .collect();
        let least = |key: &dyn Fn(&Reference) -> Option<String>| {
            let mut table: Vec<(String, f64)> = Vec::new();
            for (r, d) in self.references.iter().zip(&distances) {
                let Some(k) = key(r) else { continue };
                match table.iter_mut().find(|(n, _)| *n == k) {
                    Some(e) => e.1 = e.1.min(*d),
                    None => table.push((k, *d)),
                }
            }
            table.sort_by(|a, b| a.0.cmp(&b.0));
            table
        };
        let margin = |table: &[(String, f64)]| {
            let mut d: Vec<f64> = table.iter().map(|e| e.1).collect();
            d.sort_by(f64::total_cmp);
            match d.as_slice() {
                [best, next, ..] if *next > 0.0 && next.is_finite() => (next - best) / next,
                _ => 1.0,
            }
        };
        let best = |table: &[(String, f64)]| {
            table
                .iter()
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .filter(|e| e.1.is_finite())
                .map(|e| e.0.clone())
        };
        let action_distances = least(&|r| Some(r.action.clone()));
        let action = best(&action_distances)?;
        let style_distances = least(&|r| (r.action == action).then(|| r.style.clone()));
        let style = best(&style_distances)?;
        Some(Nearest {
            confidence: margin(&action_distances),
            style_confidence: margin(&style_distances),
            action,
            style,
            action_distances,
            style_distances,
        })
    }

    /// The method's segmentation threshold.
    pub fn threshold(&self, metric: Metric) -> f64 {
        self.thresholds
            .iter()
            .find(|(m, _)| *m == metric)
            .map_or(f64::INFINITY, |t| t.1)
    }

    /// Segments a stream of prepared rows: the best (reference, place) pair, set aside, again,
    /// while nearer than the threshold. In stream order.
    pub fn segment(&self, metric: Metric, stream: &[f32]) -> Vec<Found> {
        let t = stream.len() / self.dim().max(1);
        let mut free = vec![true; t];
        let mut found = Vec::new();
        let limit = self.threshold(metric);
        loop {
            let best = self
                .references
                .iter()
                .enumerate()
                .filter_map(|(i, r)| {
                    let m = match metric {
                        Metric::Dtw => self.subsequence(&r.rows, stream, &free),
                        _ => self.align(metric, &r.rows, stream, &free, false),
                    }?;
                    Some(Found {
                        reference: i,
                        start: m.0,
                        end: m.1,
                        distance: m.2,
                    })
                })
                .min_by(|a, b| a.distance.total_cmp(&b.distance));
            match best {
                Some(f) if f.distance < limit => {
                    free[f.start..=f.end].iter_mut().for_each(|x| *x = false);
                    found.push(f);
                }
                _ => break,
            }
        }
        found.sort_by_key(|f| f.start);
        found
    }

    /// Sets each metric's threshold from the references: the 95th percentile of their
    /// leave-one-out nearest distances, × 1.25.
    pub fn calibrate(&mut self) {
        let mut thresholds = Vec::new();
        for metric in Metric::ALL {
            let mut nearest: Vec<f64> = (0..self.references.len())
                .map(|i| {
                    (0..self.references.len())
                        .filter(|&j| j != i)
                        .map(|j| {
                            self.distance(
                                metric,
                                &self.references[j].rows,
                                &self.references[i].rows,
                            )
                        })
                        .fold(f64::INFINITY, f64::min)
                })
                .filter(|d| d.is_finite())
                .collect();
            nearest.sort_by(f64::total_cmp);
            let value = nearest
                .get(((nearest.len() as f64 * 0.95) as usize).min(nearest.len().saturating_sub(1)))
                .copied()
                .unwrap_or(f64::INFINITY);
            thresholds.push((metric, value * 1.25));
        }
        self.thresholds = thresholds;
    }

    /// Checks the stored form.
    pub fn validate(&self, feature_columns: usize) -> Result<(), String> {
        let d = self.dim();
        if d == 0 || self.scale.len() != d {
            return Err("knn: columns and scale disagree".into());
        }
        if let Some(c) = self.columns.iter().find(|&&c| c >= feature_columns) {
            return Err(format!(
                "knn: column {c} beyond the {feature_columns} features"
            ));
        }
        if self.joints.iter().flatten().any(|&i| i >= d) {
            return Err("knn: a joint group names a column it does not use".into());
        }
        if !(self.band > 0.0 && self.band <= 1.0) {
            return Err(format!("knn: band {} is not in (0, 1]", self.band));
        }
        for r in &self.references {
            if r.rows.is_empty() || r.rows.len() % d != 0 || r.rows.iter().any(|v| !v.is_finite()) {
                return Err(format!("knn: reference {} is malformed", r.file));
            }
        }
        if self.references.is_empty() {
            return Err("knn: no references".into());
        }
        Ok(())
    }
}

/// Groups column positions into joints for the pseudo-Euclidean distance: per name prefix
/// (`left_foot.vel_xrot` → `left_foot`), its rotation columns, its position columns, and each
/// other column alone.
pub fn joint_groups(names: &[&str]) -> Vec<Vec<usize>> {
    let mut groups: Vec<(String, Vec<usize>)> = Vec::new();
    for (i, name) in names.iter().enumerate() {
        let (joint, channel) = name.split_once('.').unwrap_or((name, ""));
        let kind = if channel.ends_with("rot") {
            "rot"
        } else if channel.ends_with("pos") {
            "pos"
        } else {
            groups.push((format!("{name}#{i}"), vec![i]));
            continue;
        };
        let key = format!("{joint}.{kind}");
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some(g) => g.1.push(i),
            None => groups.push((key, vec![i])),
        }
    }
    groups.into_iter().map(|g| g.1).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn knn(references: Vec<(&str, &str, Vec<f32>)>, dim: usize) -> Knn {
        Knn {
            columns: (0..dim).collect(),
            scale: vec![1.0; dim],
            joints: (0..dim).map(|i| vec![i]).collect(),
            band: 0.2,
            thresholds: vec![],
            references: references
                .into_iter()
                .map(|(a, s, rows)| Reference {
                    action: a.into(),
                    style: s.into(),
                    file: format!("{a}-{s}"),
                    rows,
                })
                .collect(),
        }
    }

    #[test]
    fn groups_follow_joints_and_channels() {
        let names = [
            "hips.vel_zrot",
            "hips.vel_xrot",
            "hips.vel_yrot",
            "hips.vel_xpos",
            "hips.vel_ypos",
            "hips.vel_zpos",
            "hips.vel_heading",
            "foot.vel_xrot",
            "body.mean_speed",
        ];
        assert_eq!(
            joint_groups(&names),
            vec![vec![0, 1, 2], vec![3, 4, 5], vec![6], vec![7], vec![8]]
        );
    }

    #[test]
    fn pseudo_euclidean_is_the_sum_of_joint_distances() {
        let mut k = knn(vec![], 4);
        k.joints = vec![vec![0, 1], vec![2, 3]];
        let (a, b) = ([0.0, 0.0, 1.0, 1.0], [3.0, 4.0, 1.0, 2.0]);
        assert_eq!(k.frame_distance(Metric::Euclid, &a, &b), 5.0 + 1.0);
        assert_eq!(k.frame_distance(Metric::Abs, &a, &b), 3.0 + 4.0 + 1.0);
    }

    #[test]
    fn dtw_of_a_sequence_and_its_stretched_copy_is_zero() {
        let k = knn(vec![], 1);
        let a: Vec<f32> = (0..20).map(|i| (i as f32 * 0.3).sin()).collect();
        let stretched: Vec<f32> = a.iter().flat_map(|v| [*v, *v]).collect();
        assert!(k.dtw(&a, &stretched) < 1e-9);
        // Every path between a constant 0 and a constant 1 costs its length; the shortest is
        // the diagonal, 20 steps, over the 40 frames of both.
        let (zeros, ones) = (vec![0.0f32; 20], vec![1.0f32; 20]);
        assert!((k.dtw(&zeros, &ones) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn dtw_matches_the_textbook_recurrence() {
        // Full-band DTW of two short series, worked by hand: |1-1|+|2-1|... path cost 2.
        let mut k = knn(vec![], 1);
        k.band = 1.0;
        let a = [1.0, 2.0, 3.0];
        let b = [1.0, 1.0, 2.0, 4.0];
        // Best path: (1,1) (1,1) (2,2) (3,4): costs 0 + 0 + 0 + 1 = 1.
        assert!((k.dtw(&a, &b) - 1.0 / 7.0).abs() < 1e-12);
    }

    #[test]
    fn classification_and_segmentation_find_the_planted_reference() {
        let walk: Vec<f32> = (0..30).map(|i| (i as f32 * 0.5).sin()).collect();
        let run: Vec<f32> = (0..30).map(|i| 2.0 * (i as f32 * 1.3).cos()).collect();
        let mut k = knn(
            vec![
                ("walk", "tired", walk.clone()),
                ("run", "young", run.clone()),
            ],
            1,
        );
        for metric in Metric::ALL {
            let c = k.classify(metric, &run).unwrap();
            assert_eq!((c.action.as_str(), c.style.as_str()), ("run", "young"));
        }
        k.thresholds = Metric::ALL.iter().map(|m| (*m, 0.5)).collect();
        let mut stream = vec![7.0f32; 12];
        stream.extend(&walk);
        stream.extend(vec![-7.0f32; 9]);
        for metric in Metric::ALL {
            let found = k.segment(metric, &stream);
            assert_eq!(found.len(), 1, "{metric:?}: {found:?}");
            assert_eq!(
                (found[0].reference, found[0].start, found[0].end),
                (0, 12, 41)
            );
        }
    }
}
