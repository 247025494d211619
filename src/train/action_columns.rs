//! The action models' own columns (`model.action_joints`): which observation dimensions an
//! action model sees, and how a model trained on them is widened to every column so that it
//! scores the same observations as the style and background models.

use super::config::{self, EmissionConfig};
use super::error::TrainError;
use crate::model::hmm::{Emission, Hmm};
use crate::skeleton::canonical::CanonicalJoint;
use crate::transforms::features::JointSelection;

/// The columns the action models see, and what they emit in the others.
pub(super) struct ActionColumns {
    dims: Vec<usize>,
    fill: Fill,
    /// Values per observation frame, every column.
    dim: usize,
}

impl ActionColumns {
    /// For `model.action_joints` over the columns `names` (None when it is not set), with
    /// the training observations `sequences` (every column) for the binned fill.
    pub(super) fn new(
        config: &config::ModelConfig,
        names: &[String],
        sequences: &[&[f64]],
        symbols: usize,
    ) -> Result<Option<ActionColumns>, TrainError> {
        let Some(selection) = &config.action_joints else {
            return Ok(None);
        };
        let dims = action_dims(selection, names);
        if dims
            .iter()
            .all(|&d| names[d].starts_with("root.") || names[d].starts_with("body."))
        {
            return Err(TrainError::NoActionColumns(format!("{selection:?}")));
        }
        let dim = names.len();
        Ok(Some(ActionColumns {
            fill: Fill::new(config, sequences, dim, symbols),
            dims,
            dim,
        }))
    }

    /// Columns seen.
    pub(super) fn seen(&self) -> usize {
        self.dims.len()
    }

    /// A sequence of every column cut to the seen ones.
    pub(super) fn narrow(&self, sequence: &[f64]) -> Vec<f64> {
        sequence
            .chunks_exact(self.dim)
            .flat_map(|frame| self.dims.iter().map(|&d| frame[d]))
            .collect()
    }

    /// A model trained on the seen columns, widened to every column.
    pub(super) fn widen(&self, hmm: &Hmm) -> Result<Hmm, TrainError> {
        self.fill.widen(hmm, &self.dims, self.dim)
    }
}

/// The observation dimensions of the columns an action model sees (`model.action_joints`):
/// the columns of those joints, and the whole-body summaries (`root.*`, `body.*`).
fn action_dims(selection: &JointSelection, names: &[String]) -> Vec<usize> {
    let joints: Vec<CanonicalJoint> = match selection {
        JointSelection::Lower7 => CanonicalJoint::LOWER7.to_vec(),
        JointSelection::All => CanonicalJoint::ALL.to_vec(),
        JointSelection::List(list) => list.clone(),
    };
    names
        .iter()
        .enumerate()
        .filter(|(_, name)| {
            let prefix = name.split('.').next().unwrap_or_default();
            prefix == "root" || prefix == "body" || joints.iter().any(|j| j.name() == prefix)
        })
        .map(|(d, _)| d)
        .collect()
}

/// What an action model emits in the columns it does not see: the same in every state of
/// every action model, so those columns add the same log-likelihood to every action's score
/// and the decision between actions is made on the seen columns alone.
enum Fill {
    /// Standardised columns: the training frames' own distribution, mean 0 and variance 1.
    StandardNormal,
    /// Binned columns: each column's histogram over every training frame (with the
    /// pseudo-count), `[dim][symbol]` as log-probabilities.
    Histograms(Vec<f64>),
}

impl Fill {
    fn new(config: &config::ModelConfig, sequences: &[&[f64]], dim: usize, symbols: usize) -> Fill {
        match config.emission {
            EmissionConfig::Bins { pseudo_count, .. } => {
                let mut counts = vec![pseudo_count.max(1e-3); dim * symbols];
                for seq in sequences {
                    for frame in seq.chunks_exact(dim) {
                        for (d, &v) in frame.iter().enumerate() {
                            if let Some(s) = crate::model::hmm::emission::symbol(v, symbols) {
                                counts[d * symbols + s] += 1.0;
                            }
                        }
                    }
                }
                for row in counts.chunks_exact_mut(symbols) {
                    let total: f64 = row.iter().sum();
                    row.iter_mut().for_each(|c| *c = (*c / total).ln());
                }
                Fill::Histograms(counts)
            }
            _ => Fill::StandardNormal,
        }
    }

    /// `hmm`, trained on the observation dimensions `dims`, widened to all `dim` of them.
    fn widen(&self, hmm: &Hmm, dims: &[usize], dim: usize) -> Result<Hmm, TrainError> {
        let seen = dims.len();
        let emission = match (&hmm.emission, self) {
            (
                Emission::Gaussian {
                    means, variances, ..
                },
                _,
            ) => {
                let (mut m, mut v) = (Vec::new(), Vec::new());
                for (mean, var) in means.chunks_exact(seen).zip(variances.chunks_exact(seen)) {
                    let (mut row_m, mut row_v) = (vec![0.0; dim], vec![1.0; dim]);
                    for (k, &d) in dims.iter().enumerate() {
                        row_m[d] = mean[k];
                        row_v[d] = var[k];
                    }
                    m.extend(row_m);
                    v.extend(row_v);
                }
                Emission::gaussian(dim, m, v)
            }
            (
                Emission::PerDimension {
                    symbols, log_probs, ..
                },
                Fill::Histograms(histograms),
            ) => {
                let symbols = *symbols;
                let mut out = Vec::new();
                for state in log_probs.chunks_exact(seen * symbols) {
                    let mut row = histograms.clone();
                    for (k, &d) in dims.iter().enumerate() {
                        row[d * symbols..(d + 1) * symbols]
                            .copy_from_slice(&state[k * symbols..(k + 1) * symbols]);
                    }
                    out.extend(row);
                }
                Emission::PerDimension {
                    dims: dim,
                    symbols,
                    log_probs: out,
                }
            }
            // The config check refuses a codebook with action_joints; a config built in code
            // without that check gets the same refusal here instead of a panic.
            _ => return Err(TrainError::ActionColumnsEmission),
        };
        Ok(Hmm::new(&hmm.start_probs(), &hmm.trans_probs(), emission)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gaussian(means: Vec<f64>, variances: Vec<f64>) -> Hmm {
        Hmm::new(
            &[0.6, 0.4],
            &[0.8, 0.2, 0.3, 0.7],
            Emission::gaussian(2, means, variances),
        )
        .unwrap()
    }

    /// Widened action models differ from their seen-column selves by one amount, the same for
    /// every model, so they rank any sequence as the seen columns alone do.
    #[test]
    fn widened_models_differ_by_the_same_amount_so_they_decide_as_the_seen_columns() {
        let dims = [0, 2];
        let a = gaussian(vec![0.0, 1.0, 2.0, -1.0], vec![1.0, 0.5, 2.0, 1.0]);
        let b = gaussian(vec![0.5, 0.5, -1.0, 0.0], vec![0.3, 1.0, 1.0, 4.0]);
        let fill = Fill::StandardNormal;
        let (wa, wb) = (
            fill.widen(&a, &dims, 3).unwrap(),
            fill.widen(&b, &dims, 3).unwrap(),
        );
        let full = [0.1, 7.0, 0.9, 1.5, -3.0, -0.4, 0.2, 0.0, 2.2];
        let seen: Vec<f64> = full
            .chunks_exact(3)
            .flat_map(|f| dims.iter().map(|&d| f[d]))
            .collect();
        let gap_a = wa.log_likelihood(&full) - a.log_likelihood(&seen);
        let gap_b = wb.log_likelihood(&full) - b.log_likelihood(&seen);
        // The unseen column's standard-normal log-density, summed over the frames.
        let unseen: f64 = [7.0f64, -3.0, 0.0]
            .iter()
            .map(|x| -0.5 * (x * x + (2.0 * std::f64::consts::PI).ln()))
            .sum();
        assert!((gap_a - unseen).abs() < 1e-9, "{gap_a} vs {unseen}");
        assert!((gap_b - unseen).abs() < 1e-9, "{gap_b} vs {unseen}");
    }

    /// A codebook model (one symbol for every column) cannot be widened: an error, not a panic.
    #[test]
    fn a_codebook_model_is_refused_not_widened() {
        let codebook = Hmm::new(
            &[1.0],
            &[1.0],
            Emission::Categorical {
                symbols: 2,
                log_probs: vec![0.5f64.ln(), 0.5f64.ln()],
            },
        )
        .unwrap();
        let err = Fill::StandardNormal.widen(&codebook, &[0], 2).unwrap_err();
        assert!(matches!(err, TrainError::ActionColumnsEmission), "{err}");
    }

    #[test]
    fn binned_columns_not_seen_get_the_training_histogram_in_every_state() {
        let config: config::ModelConfig = toml::from_str(
            "states = 2\niterations = 1\nemission = { type = \"bins\", step = 3.0, max_bin = 1 }",
        )
        .unwrap();
        // Two columns, three symbols; column 1 is 2, 2, 0 over the frames.
        let frames = [0.0, 2.0, 1.0, 2.0, 2.0, 0.0];
        let fill = Fill::new(&config, &[&frames], 2, 3);
        let one = Hmm::new(
            &[1.0, 0.0],
            &[0.5, 0.5, 0.5, 0.5],
            Emission::PerDimension {
                dims: 1,
                symbols: 3,
                log_probs: [0.7f64, 0.2, 0.1, 0.1, 0.1, 0.8]
                    .iter()
                    .map(|p| p.ln())
                    .collect(),
            },
        )
        .unwrap();
        let wide = fill.widen(&one, &[0], 2).unwrap();
        let Emission::PerDimension { log_probs, .. } = &wide.emission else {
            panic!("per-dimension");
        };
        let p: Vec<f64> = log_probs.iter().map(|l| l.exp()).collect();
        // State 0: its own column 0, then column 1's histogram (pseudo-count 0.1 each).
        let histogram = [1.1 / 3.3, 0.1 / 3.3, 2.1 / 3.3];
        for (k, want) in [0.7, 0.2, 0.1].iter().chain(&histogram).enumerate() {
            assert!(
                (p[k] - want).abs() < 1e-12,
                "state 0, {k}: {} vs {want}",
                p[k]
            );
        }
        for (k, want) in [0.1, 0.1, 0.8].iter().chain(&histogram).enumerate() {
            assert!(
                (p[6 + k] - want).abs() < 1e-12,
                "state 1, {k}: {} vs {want}",
                p[6 + k]
            );
        }
    }
}
