//! ANN transfer (METHOD.md §4, thesis §6.2): next-frame networks over the pose of the changed
//! joints, one per (action, style); a take of style k fed frame by frame to the style-k′
//! network gives, stacked, the take in style k′.
//!
//! Inputs and outputs are each changed joint's local rotation as a rotation vector (three
//! numbers, continuous where Euler angles wrap), standardised over the training takes. The
//! networks are the classification forest's ([`crate::model::forest`]: the thesis's layers,
//! iRprop−, early stopping). Output frame `t + 1` is the network's prediction from input frame
//! `t` (frame 0 is the input's), blended with the input's frame `t + 1` by the weight on the
//! rotation (`q_in · exp(w · log(q_in⁻¹ · q_net))`); other joints and the root are the input's.
//! Not smoothed afterwards: a zero-phase low-pass of the changed joints at 8 Hz lowered foot
//! skate from 535 to 488 cm/s on the held-out takes but PCC success from 56.5% to 53.6%, and at
//! 4 Hz to 46.4%.

use nalgebra::{DMatrix, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use super::additive::{DeltaJoint, RestyleError};
use super::joints::{order_of, rotation};
use crate::frame::Motion;
use crate::model::forest::params::ForestParams;
use crate::model::forest::{self, ClassData, Forest, ForestConfig};
use crate::skeleton::Skeleton;
use crate::skeleton::euler::from_matrix_near;

pub use super::dtw::pose_rows;

/// The transfer networks with the joints they pose.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseForest {
    /// The posed joints, in input order.
    pub joints: Vec<DeltaJoint>,
    /// Per action, a network per style (and one per action, unused for transfer).
    pub forest: Forest,
}

/// Its stored form (`restyle_forest` in the model file).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseForestParams {
    /// The posed joints.
    pub joints: Vec<DeltaJoint>,
    /// The networks and their input standardisation.
    pub forest: ForestParams,
}

impl PoseForest {
    /// Trains the networks on `takes` (action, style, take) of `skeleton`, posing `joints`.
    pub fn train(
        config: &ForestConfig,
        skeleton: &Skeleton,
        joints: &[usize],
        takes: &[(&str, &str, &Motion)],
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Option<PoseForest> {
        let dim = 3 * joints.len();
        let rows: Vec<(String, String, Vec<f64>)> = takes
            .iter()
            .map(|(a, s, m)| (a.to_string(), s.to_string(), pose_rows(skeleton, joints, m)))
            .collect();
        let n: usize = rows.iter().map(|r| r.2.len() / dim).sum();
        if n < 10 || dim == 0 {
            return None;
        }
        let mut mean = vec![0.0; dim];
        let mut var = vec![0.0; dim];
        for r in &rows {
            for row in r.2.chunks_exact(dim) {
                for (m, x) in mean.iter_mut().zip(row) {
                    *m += x / n as f64;
                }
            }
        }
        for r in &rows {
            for row in r.2.chunks_exact(dim) {
                for ((v, x), m) in var.iter_mut().zip(row).zip(&mean) {
                    *v += (x - m).powi(2) / n as f64;
                }
            }
        }
        let std: Vec<f64> = var.iter().map(|v| v.sqrt().max(1e-3)).collect();
        let standardised: Vec<(String, String, Vec<f64>)> = rows
            .into_iter()
            .map(|(a, s, r)| {
                let z = r
                    .chunks_exact(dim)
                    .flat_map(|row| {
                        row.iter()
                            .zip(&mean)
                            .zip(&std)
                            .map(|((x, m), s)| (x - m) / s)
                            .collect::<Vec<_>>()
                    })
                    .collect();
                (a, s, z)
            })
            .collect();
        let mut classes = Vec::new();
        let mut cells: Vec<(&String, &String)> =
            standardised.iter().map(|(a, s, _)| (a, s)).collect();
        cells.sort();
        cells.dedup();
        for (action, style) in cells {
            classes.push(ClassData {
                action: Some(action.clone()),
                name: style.clone(),
                sequences: standardised
                    .iter()
                    .filter(|(a, s, _)| a == action && s == style)
                    .map(|(_, _, z)| z.as_slice())
                    .collect(),
            });
        }
        let mut trained = forest::train(&classes, dim, config, (mean, std), progress);
        // Transfer needs no action networks; classification of the pose is not offered.
        trained.actions.clear();
        Some(PoseForest {
            joints: DeltaJoint::of(skeleton, joints),
            forest: trained,
        })
    }

    /// The styles it can transfer to, per action.
    pub fn styles(&self, action: &str) -> Vec<&str> {
        self.forest
            .styles
            .get(action)
            .map(|nets| nets.iter().map(|n| n.name.as_str()).collect())
            .unwrap_or_default()
    }

    /// `motion` (on `skeleton`) turned into style `to` of `action` by that style's network,
    /// at `weight`; same length and rate.
    pub fn transfer(
        &self,
        skeleton: &Skeleton,
        motion: &Motion,
        action: &str,
        to: &str,
        weight: f64,
    ) -> Result<Motion, RestyleError> {
        if !weight.is_finite() {
            return Err(RestyleError::Weight(weight));
        }
        let net = self
            .forest
            .styles
            .get(action)
            .and_then(|nets| nets.iter().find(|n| n.name == to))
            .ok_or_else(|| RestyleError::NoNetwork(format!("{action} {to}")))?;
        let joints: Vec<usize> = self
            .joints
            .iter()
            .map(|j| {
                skeleton
                    .find(&j.name)
                    .filter(|&i| order_of(skeleton, i) == j.order)
                    .ok_or_else(|| RestyleError::Joint(j.name.clone()))
            })
            .collect::<Result<_, _>>()?;
        let n = motion.len();
        if n < 2 {
            return Err(RestyleError::TooShort(n));
        }
        let dim = 3 * joints.len();
        let rows = self
            .forest
            .standardise(&pose_rows(skeleton, &joints, motion));
        let x = DMatrix::from_row_slice(n - 1, dim, &rows[..(n - 1) * dim]);
        let y = net.mlp.forward(&x);
        let width = motion.channels();
        let mut values = motion.values().to_vec();
        for t in 1..n {
            let frame = &mut values[t * width..(t + 1) * width];
            for (k, &j) in joints.iter().enumerate() {
                let v: Vec<f64> = (0..3)
                    .map(|d| {
                        let c = 3 * k + d;
                        y[(t - 1, c)] * self.forest.std[c] + self.forest.mean[c]
                    })
                    .collect();
                let predicted = UnitQuaternion::from_scaled_axis(Vector3::new(v[0], v[1], v[2]));
                let input = rotation(skeleton, j, frame);
                let step = (input.inverse() * predicted).scaled_axis() * weight;
                let q = input * UnitQuaternion::from_scaled_axis(step);
                let (axes, channels): (Vec<_>, Vec<usize>) =
                    skeleton.joints()[j].rotation_channels().into_iter().unzip();
                let reference: Vec<f64> = channels.iter().map(|&c| frame[c]).collect();
                let e = from_matrix_near(&axes, q.to_rotation_matrix().matrix(), &reference);
                for (i, &c) in channels.iter().enumerate() {
                    frame[c] = e[i];
                }
            }
        }
        Ok(Motion::new(motion.frame_time(), width, values).expect("same shape"))
    }

    /// The stored form.
    pub fn to_params(&self) -> PoseForestParams {
        PoseForestParams {
            joints: self.joints.clone(),
            forest: ForestParams::from_forest(&self.forest),
        }
    }
}

impl PoseForestParams {
    /// The networks, checked against their joints.
    pub fn to_pose_forest(&self) -> Result<PoseForest, String> {
        let forest = self
            .forest
            .to_forest_of(3 * self.joints.len(), false)
            .map_err(|e| format!("restyle {e}"))?;
        Ok(PoseForest {
            joints: self.joints.clone(),
            forest,
        })
    }
}
