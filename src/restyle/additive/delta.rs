//! Γ as stored in a model file ([`StyleDelta`]) and applied to a take: per frame of its own
//! timeline (piecewise or DTW alignment) or by gait phase (cycle alignment); the module above
//! says how each is built.

use nalgebra::{UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::frame::Motion;
use crate::restyle::align::{self, Critical};
use crate::restyle::dtw::{centred, matched, path, pose_rows};
use crate::restyle::joints::{horizontal_channels, order_of, rotation};
use crate::skeleton::Skeleton;
use crate::skeleton::canonical::CanonicalMap;
use crate::skeleton::euler::from_matrix_near;

/// How Γ is represented and applied.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Space {
    /// Euler angle differences (the thesis).
    #[default]
    Euler,
    /// Per-joint rotation offsets.
    Rotation,
}

/// One changed joint: its name, and its rotation channels as `(channel index, axis letter)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DeltaJoint {
    /// The joint's name in the training skeleton.
    pub name: String,
    /// Rotation axes in channel order (`"ZXY"`).
    pub order: String,
}

/// Γ for one action and style pair.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StyleDelta {
    /// The action class.
    pub action: String,
    /// The source style (r1).
    pub from: String,
    /// The target style (r2).
    pub to: String,
    /// How the takes were cut.
    pub critical: Critical,
    /// Template piece lengths (frames between cuts).
    pub pieces: Vec<usize>,
    /// The changed joints.
    pub joints: Vec<DeltaJoint>,
    /// Euler Γ: template frames × Σ rotation channels of `joints`, degrees.
    pub euler: Vec<f32>,
    /// Rotation Γ: template frames × joints × 3, rotation vectors in radians.
    pub rotation: Vec<f32>,
    /// Pairs of takes averaged (piecewise), or gait cycles averaged (cycle).
    pub pairs: usize,
    /// Cycle alignment: Γ is a function of the gait phase in this many bins, applied by each
    /// frame's phase (from the left foot's contacts); `None`: the piecewise template timeline.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cycle_bins: Option<usize>,
    /// Target over source mean horizontal speed of the root (1 when not measured): the root's
    /// horizontal travel is scaled by `1 + w·(ratio − 1)` so that stride and travel agree.
    #[serde(default = "one")]
    pub speed_ratio: f64,
    /// Target over source mean gait cycle duration (1 when not measured): what
    /// [`StyleDelta::apply_retimed`] stretches each cycle by at full weight.
    #[serde(default = "one")]
    pub cadence_ratio: f64,
    /// DTW alignment: what a take is matched to (`None`: cycle or piecewise alignment).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dtw: Option<DtwReference>,
}

fn one() -> f64 {
    1.0
}

impl DeltaJoint {
    /// Joints `joints` of `skeleton`, by name and rotation order.
    pub fn of(skeleton: &Skeleton, joints: &[usize]) -> Vec<DeltaJoint> {
        joints
            .iter()
            .map(|&j| DeltaJoint {
                name: skeleton.joints()[j].name.clone(),
                order: order_of(skeleton, j),
            })
            .collect()
    }
}

/// The weights a live style request may ask for: 0 is the input, 1 the target style, beyond 1
/// exaggerates it and below 0 goes the other way. Past these the output is no longer a body.
pub const LIVE_WEIGHTS: std::ops::RangeInclusive<f64> = -2.0..=2.0;

/// Whether a live request may ask for `weight` ([`LIVE_WEIGHTS`]).
pub fn check_live_weight(weight: f64) -> Result<(), RestyleError> {
    let ok = LIVE_WEIGHTS.contains(&weight);
    ok.then_some(()).ok_or(RestyleError::LiveWeight(weight))
}

/// Why a take cannot be restyled.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RestyleError {
    /// A changed joint is not in the take's skeleton (or has other rotation channels).
    #[error("the skeleton has no joint {0:?} with the rotation channels the style model changes")]
    Joint(String),
    /// The live stage needs Γ by gait phase.
    #[error("live re-stylisation needs a cycle-aligned style difference (alignment = \"cycle\")")]
    NotCycle,
    /// The model has no transfer network for this action and style.
    #[error("the model has no transfer network for {0} (train it with [restyle] forest = true)")]
    NoNetwork(String),
    /// A weight that is not a number.
    #[error("the weight {0} is not a finite number")]
    Weight(f64),
    /// A live weight outside [`LIVE_WEIGHTS`].
    #[error(
        "the weight {0} is outside [{low}, {high}] (0 is the input, 1 the target style)",
        low = LIVE_WEIGHTS.start(),
        high = LIVE_WEIGHTS.end()
    )]
    LiveWeight(f64),
    /// Not enough frames to cut.
    #[error("the take has {0} frames; too short to align")]
    TooShort(usize),
    /// The take's critical features could not be found as the model was built.
    #[error("the take has {found} cuts where the style model has {expected}")]
    Cuts {
        /// The model's.
        expected: usize,
        /// The take's.
        found: usize,
    },
}

/// Each changed joint's rotation channel indices in `skeleton`.
fn channels_of(
    skeleton: &Skeleton,
    joints: &[DeltaJoint],
) -> Result<Vec<Vec<usize>>, RestyleError> {
    joints
        .iter()
        .map(|j| {
            let index = skeleton
                .find(&j.name)
                .ok_or_else(|| RestyleError::Joint(j.name.clone()))?;
            if order_of(skeleton, index) != j.order {
                return Err(RestyleError::Joint(j.name.clone()));
            }
            Ok(skeleton.joints()[index]
                .rotation_channels()
                .into_iter()
                .map(|(_, c)| c)
                .collect())
        })
        .collect()
}

impl StyleDelta {
    /// Checks the stored form's shapes and values.
    pub fn validate(&self) -> Result<(), String> {
        let frames = self.frames();
        let euler_width: usize = self.joints.iter().map(|j| j.order.len()).sum();
        let what = format!("restyle {}: {} → {}", self.action, self.from, self.to);
        if self.pieces.is_empty() || self.pieces.iter().any(|&p| p == 0 || p > 100_000) {
            return Err(format!("{what}: bad piece lengths"));
        }
        if self.euler.len() != frames * euler_width
            || self.rotation.len() != frames * 3 * self.joints.len()
        {
            return Err(format!("{what}: Γ has the wrong size"));
        }
        if self
            .euler
            .iter()
            .chain(&self.rotation)
            .any(|v| !v.is_finite())
        {
            return Err(format!("{what}: Γ has a non-finite value"));
        }
        if self
            .joints
            .iter()
            .any(|j| j.order.is_empty() || j.order.len() > 3)
        {
            return Err(format!("{what}: a joint has no rotation channels"));
        }
        if !(self.speed_ratio > 0.0 && self.speed_ratio < 100.0) {
            return Err(format!(
                "{what}: speed ratio {} is out of range",
                self.speed_ratio
            ));
        }
        if !(self.cadence_ratio > 0.2 && self.cadence_ratio < 5.0) {
            return Err(format!(
                "{what}: cadence ratio {} is not in (0.2, 5)",
                self.cadence_ratio
            ));
        }
        if self.dtw.as_ref().is_some_and(|d| {
            d.pose.len() != frames * 3 * self.joints.len()
                || !(0.0..=1.0).contains(&d.band)
                || d.pose.iter().any(|v| !v.is_finite())
        }) {
            return Err(format!(
                "{what}: the DTW reference has the wrong size, band or values"
            ));
        }
        if self.cycle_bins.is_some_and(|b| b != frames) {
            return Err(format!("{what}: cycle bins disagree with Γ's frames"));
        }
        Ok(())
    }

    /// Template frames.
    pub fn frames(&self) -> usize {
        self.pieces.iter().sum::<usize>() + 1
    }

    /// Γ resampled onto a take of `n` frames cut at `cuts` (linear in each piece).
    fn on_timeline(&self, values: &[f32], width: usize, n: usize, cuts: &[usize]) -> Vec<f64> {
        let lengths = align::piece_lengths(n, cuts);
        let mut out = vec![0.0; n * width];
        let (mut src0, mut dst0) = (0usize, 0usize);
        for (p, &len) in lengths.iter().enumerate() {
            let src_len = self.pieces[p];
            for k in 0..=len {
                let t = dst0 + k;
                if t >= n || (k == 0 && p > 0) {
                    continue;
                }
                let s = src0 as f64
                    + if len == 0 {
                        0.0
                    } else {
                        k as f64 * src_len as f64 / len as f64
                    };
                let i = (s.floor() as usize).min(self.frames() - 1);
                let f = s - i as f64;
                let j = (i + 1).min(self.frames() - 1);
                for c in 0..width {
                    let (x, y) = (values[i * width + c] as f64, values[j * width + c] as f64);
                    out[t * width + c] = x + (y - x) * f;
                }
            }
            src0 += src_len;
            dst0 += len;
        }
        out
    }

    /// Γ at each of `phases` (circular linear interpolation between bins).
    fn on_phases(&self, values: &[f32], width: usize, phases: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; phases.len() * width];
        for (t, &p) in phases.iter().enumerate() {
            self.at_phase(values, width, p, &mut out[t * width..(t + 1) * width]);
        }
        out
    }

    /// Γ (`values`, `width` columns per bin) at gait phase `phase`, linear between bins and
    /// round the cycle, into `out` (`width` long).
    pub(crate) fn at_phase(&self, values: &[f32], width: usize, phase: f64, out: &mut [f64]) {
        let bins = self.frames();
        let x = phase.rem_euclid(1.0) * bins as f64;
        let i = (x.floor() as usize) % bins;
        let j = (i + 1) % bins;
        let f = x - x.floor();
        for (c, o) in out.iter_mut().enumerate().take(width) {
            let (a, b) = (values[i * width + c] as f64, values[j * width + c] as f64);
            *o = a + (b - a) * f;
        }
    }

    /// `motion` (on `skeleton`, mapped by `map`) restyled by `weight`·Γ in `space`; same length
    /// and rate.
    pub fn apply(
        &self,
        skeleton: &Skeleton,
        map: &CanonicalMap,
        motion: &Motion,
        weight: f64,
        space: Space,
    ) -> Result<Motion, RestyleError> {
        let n = motion.len();
        if n < 10 {
            return Err(RestyleError::TooShort(n));
        }
        let weights = vec![weight; n];
        if self.cycle_bins.is_some() {
            let contacts = align::foot_contacts(skeleton, motion, map);
            let phases = align::phases(n, &contacts).ok_or(RestyleError::Cuts {
                expected: 2,
                found: contacts.len(),
            })?;
            return self.apply_at(skeleton, map, motion, space, &phases, &weights);
        }
        if let Some(reference) = &self.dtw {
            // Checked by channels_of: every changed joint is there, with its channels.
            channels_of(skeleton, &self.joints)?;
            let joints: Vec<usize> = self
                .joints
                .iter()
                .filter_map(|j| skeleton.find(&j.name))
                .collect();
            let frames = reference.template_frames(skeleton, &joints, motion);
            let gamma_at = |values: &[f32], width: usize| {
                Ok(frames
                    .iter()
                    .flat_map(|&k| values[k * width..(k + 1) * width].iter().map(|&v| v as f64))
                    .collect())
            };
            return self.add(skeleton, map, motion, space, gamma_at, &weights);
        }
        let gamma_at = |values: &[f32], width: usize| -> Result<Vec<f64>, RestyleError> {
            let cuts = align::cuts(
                &align::net_angular_velocity(skeleton, motion),
                self.critical,
            );
            if cuts.len() + 1 != self.pieces.len() {
                return Err(RestyleError::Cuts {
                    expected: self.pieces.len() - 1,
                    found: cuts.len(),
                });
            }
            Ok(self.on_timeline(values, width, n, &cuts))
        };
        self.add(skeleton, map, motion, space, gamma_at, &weights)
    }

    /// [`Self::apply`] with the target style's cadence: each gait cycle of the take (cut at
    /// its left foot's contacts) is also stretched by `1 + w·(cadence_ratio − 1)`, so the
    /// output steps as often as the target style does, and the root's travel per frame is
    /// scaled so that its speed is still `1 + w·(speed_ratio − 1)` times the input's. The
    /// output is longer or shorter than the input (same rate); cycle-aligned Γ only.
    pub fn apply_retimed(
        &self,
        skeleton: &Skeleton,
        map: &CanonicalMap,
        motion: &Motion,
        weight: f64,
        space: Space,
    ) -> Result<Motion, RestyleError> {
        if self.cycle_bins.is_none() {
            return Err(RestyleError::NotCycle);
        }
        let stretch = 1.0 + weight * (self.cadence_ratio - 1.0);
        if !(stretch > 0.1 && stretch < 10.0) {
            return Err(RestyleError::Weight(weight));
        }
        if weight == 0.0 {
            return self.apply(skeleton, map, motion, weight, space);
        }
        // Stretched cycles carry the same travel over more frames: travel more per frame.
        let speed = 1.0 + weight * (self.speed_ratio - 1.0);
        let mut travel = self.clone();
        travel.speed_ratio = (speed * stretch - 1.0) / weight + 1.0;
        let restyled = travel.apply(skeleton, map, motion, weight, space)?;
        let contacts = align::foot_contacts(skeleton, motion, map);
        let targets: Vec<usize> = align::piece_lengths(motion.len(), &contacts)
            .iter()
            .map(|&l| (l as f64 * stretch).round() as usize)
            .collect();
        Ok(align::piecewise(skeleton, &restyled, &contacts, &targets))
    }

    /// `motion` restyled by a cycle-aligned Γ at the given gait phase and weight of each frame
    /// (what the live stage does frame by frame).
    pub fn apply_at(
        &self,
        skeleton: &Skeleton,
        map: &CanonicalMap,
        motion: &Motion,
        space: Space,
        phases: &[f64],
        weights: &[f64],
    ) -> Result<Motion, RestyleError> {
        if self.cycle_bins.is_none() {
            return Err(RestyleError::NotCycle);
        }
        let n = motion.len().min(phases.len()).min(weights.len());
        let gamma_at =
            |values: &[f32], width: usize| Ok(self.on_phases(values, width, &phases[..n]));
        self.add(skeleton, map, motion, space, gamma_at, &weights[..n])
    }

    /// `motion` plus `weights[t]`·Γ, with Γ per frame from `gamma_at(values, width)`.
    fn add(
        &self,
        skeleton: &Skeleton,
        map: &CanonicalMap,
        motion: &Motion,
        space: Space,
        gamma_at: impl Fn(&[f32], usize) -> Result<Vec<f64>, RestyleError>,
        weights: &[f64],
    ) -> Result<Motion, RestyleError> {
        let channels = channels_of(skeleton, &self.joints)?;
        let n = motion.len().min(weights.len());
        let mut values = motion.values().to_vec();
        let width = motion.channels();
        match space {
            Space::Euler => {
                let flat: Vec<usize> = channels.iter().flatten().copied().collect();
                let gamma = gamma_at(&self.euler, flat.len())?;
                for t in 0..n {
                    for (c, &ch) in flat.iter().enumerate() {
                        values[t * width + ch] += weights[t] * gamma[t * flat.len() + c];
                    }
                }
            }
            Space::Rotation => {
                let gamma = gamma_at(&self.rotation, 3 * self.joints.len())?;
                for t in 0..n {
                    let frame = &mut values[t * width..(t + 1) * width];
                    for (jn, ch) in channels.iter().enumerate() {
                        let index = skeleton.find(&self.joints[jn].name).expect("checked");
                        let g = &gamma[(t * self.joints.len() + jn) * 3..][..3];
                        let offset = UnitQuaternion::from_scaled_axis(
                            Vector3::new(g[0], g[1], g[2]) * weights[t],
                        );
                        let q = rotation(skeleton, index, frame) * offset;
                        let axes = skeleton.joints()[index].rotation_order();
                        let reference: Vec<f64> = ch.iter().map(|&c| frame[c]).collect();
                        let e =
                            from_matrix_near(&axes, q.to_rotation_matrix().matrix(), &reference);
                        for (k, &c) in ch.iter().enumerate() {
                            frame[c] = e[k];
                        }
                    }
                }
            }
        }
        let scale = |t: usize| 1.0 + weights[t] * (self.speed_ratio - 1.0);
        if (self.speed_ratio - 1.0).abs() > 1e-12
            && let Some(horizontal) = horizontal_channels(skeleton, map)
        {
            // Scale each frame's horizontal travel, from the first frame's place.
            let original = motion.values();
            for &c in &horizontal {
                let mut at = original[c];
                for t in 1..n {
                    at += scale(t) * (original[t * width + c] - original[(t - 1) * width + c]);
                    values[t * width + c] = at;
                }
            }
        }
        Ok(Motion::new(motion.frame_time(), width, values).expect("same shape"))
    }
}

/// The default changed joints' canonical names: spine, chest, arms and legs.
pub const DEFAULT_JOINTS: [&str; 14] = [
    "spine",
    "chest",
    "left_shoulder",
    "left_upper_arm",
    "left_lower_arm",
    "right_shoulder",
    "right_upper_arm",
    "right_lower_arm",
    "left_upper_leg",
    "left_lower_leg",
    "left_foot",
    "right_upper_leg",
    "right_lower_leg",
    "right_foot",
];

/// What applying a DTW-aligned Γ matches a take to.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DtwReference {
    /// The Sakoe-Chiba band, as a fraction of the longer sequence.
    pub band: f64,
    /// The source style's mean pose per template frame: changed joints × 3 (rotation vectors).
    pub pose: Vec<f32>,
}

impl DtwReference {
    /// For each frame of `motion`, the template frame matched to it (the changed joints are
    /// `joints` of `skeleton`).
    pub fn template_frames(
        &self,
        skeleton: &Skeleton,
        joints: &[usize],
        motion: &Motion,
    ) -> Vec<usize> {
        let dim = 3 * joints.len();
        let reference: Vec<f64> = self.pose.iter().map(|v| *v as f64).collect();
        let p = path(
            &centred(&pose_rows(skeleton, joints, motion), dim),
            &centred(&reference, dim),
            dim,
            self.band,
        );
        matched(&p, motion.len())
    }
}
