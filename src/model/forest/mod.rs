//! The neural "forest" (METHOD.md §2, thesis §4.4): one network per action and one per
//! (action, style), each an MLP that predicts the next feature frame from the current one.
//! A sample is classified by the least next-frame mean square error (eq. 4.8–4.9): the action
//! first, then the style among that action's networks.
//!
//! Frames are the recogniser's standardised feature rows (every column, so the upper body,
//! which carries style, is in). Each network is trained full batch with iRprop− ([`rprop`]) on
//! the (frame, next frame) pairs of its class's training clips (at most `max_pairs`, drawn
//! seeded), with a seeded tenth of the pairs held out: training stops when their error has not
//! improved for `patience` epochs, and the best weights are kept. Networks train in parallel
//! (rayon).

pub mod mlp;
pub mod params;
pub mod rprop;

use std::collections::BTreeMap;

use nalgebra::{DMatrix, DVector};
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use mlp::{Activation, Layer, Mlp};
use rprop::{Rprop, RpropConfig};

/// How the networks are built and trained (`[forest]` in a training config).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForestConfig {
    /// Hidden layer sizes (thesis: 70, 50).
    #[serde(default = "hidden")]
    pub hidden: Vec<usize>,
    /// One activation per weight layer (thesis: logsig, tanh, then linear out).
    #[serde(default = "activations")]
    pub activations: Vec<Activation>,
    /// Most epochs.
    #[serde(default = "epochs")]
    pub epochs: usize,
    /// Epochs without a better validation error before stopping.
    #[serde(default = "patience")]
    pub patience: usize,
    /// Most training pairs per network.
    #[serde(default = "max_pairs")]
    pub max_pairs: usize,
    /// The optimiser.
    #[serde(default)]
    pub rprop: RpropConfig,
    /// Seed of the weights and the draws.
    #[serde(default)]
    pub seed: u64,
}

fn hidden() -> Vec<usize> {
    vec![70, 50]
}
fn activations() -> Vec<Activation> {
    vec![Activation::Logsig, Activation::Tanh, Activation::Linear]
}
fn epochs() -> usize {
    500
}
fn patience() -> usize {
    30
}
fn max_pairs() -> usize {
    20_000
}

impl Default for ForestConfig {
    fn default() -> Self {
        ForestConfig {
            hidden: hidden(),
            activations: activations(),
            epochs: epochs(),
            patience: patience(),
            max_pairs: max_pairs(),
            rprop: RpropConfig::default(),
            seed: 0,
        }
    }
}

impl ForestConfig {
    /// What is wrong with the settings.
    pub fn problems(&self) -> Vec<String> {
        let mut p = self.rprop.problems();
        if self.activations.len() != self.hidden.len() + 1 {
            p.push(format!(
                "{} activations for {} weight layers",
                self.activations.len(),
                self.hidden.len() + 1
            ));
        }
        if self.hidden.iter().any(|&h| h == 0 || h > 4096) {
            p.push("hidden sizes must be in [1, 4096]".into());
        }
        if self.epochs == 0 || self.max_pairs < 10 {
            p.push("epochs must be ≥ 1 and max_pairs ≥ 10".into());
        }
        p
    }
}

/// A trained network with its class name and how its training went.
#[derive(Debug, Clone, PartialEq)]
pub struct Net {
    /// Action or style.
    pub name: String,
    /// The network.
    pub mlp: Mlp,
    /// Epochs run.
    pub epochs: usize,
    /// Best validation error (standardised units²).
    pub validation_error: f64,
}

/// The forest.
#[derive(Debug, Clone, PartialEq)]
pub struct Forest {
    /// One network per action.
    pub actions: Vec<Net>,
    /// Per action, one per style.
    pub styles: BTreeMap<String, Vec<Net>>,
    /// Feature column means (rows are standardised with them before the networks).
    pub mean: Vec<f64>,
    /// Feature column standard deviations.
    pub std: Vec<f64>,
}

/// One class's training data: sequences of standardised rows.
pub struct ClassData<'a> {
    /// `None` for an action network, else the action the style belongs to.
    pub action: Option<String>,
    /// The class name.
    pub name: String,
    /// Sequences, each frames × columns.
    pub sequences: Vec<&'a [f64]>,
}

/// (inputs, next frames) of a class, at most `max` pairs drawn with `rng`.
fn pairs(sequences: &[&[f64]], dim: usize, max: usize, rng: &mut ChaCha8Rng) -> Vec<usize> {
    let mut starts = Vec::new();
    let mut offset = 0;
    for s in sequences {
        let n = s.len() / dim;
        for t in 0..n.saturating_sub(1) {
            starts.push(offset + t);
        }
        offset += n;
    }
    starts.shuffle(rng);
    starts.truncate(max);
    starts
}

fn matrices(all: &[f64], dim: usize, index: &[usize]) -> (DMatrix<f64>, DMatrix<f64>) {
    let x = DMatrix::from_fn(index.len(), dim, |i, j| all[index[i] * dim + j]);
    let y = DMatrix::from_fn(index.len(), dim, |i, j| all[(index[i] + 1) * dim + j]);
    (x, y)
}

/// Trains one network.
pub fn train_net(data: &ClassData, dim: usize, config: &ForestConfig, seed: u64) -> Net {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let all: Vec<f64> = data.sequences.concat();
    let index = pairs(&data.sequences, dim, config.max_pairs, &mut rng);
    let held = (index.len() / 10).max(1).min(index.len().saturating_sub(1));
    let (x_val, y_val) = matrices(&all, dim, &index[..held]);
    let (x, y) = matrices(&all, dim, &index[held..]);
    let mut sizes = vec![dim];
    sizes.extend(&config.hidden);
    sizes.push(dim);
    let mut net = Mlp::new(&sizes, &config.activations, seed);
    let mut rprop = Rprop::new(&net, config.rprop);
    let (mut best, mut best_error, mut since) = (net.clone(), f64::INFINITY, 0);
    let mut epochs = 0;
    for _ in 0..config.epochs {
        let (_, g) = net.gradient(&x, &y);
        rprop.step(&mut net, &g);
        epochs += 1;
        let error = net.mse(&x_val, &y_val);
        if error < best_error {
            (best, best_error, since) = (net.clone(), error, 0);
        } else {
            since += 1;
            if since >= config.patience {
                break;
            }
        }
    }
    // Stored as f32 (a quarter of the JSON), so round now: what is stored is what was used.
    for layer in &mut best.layers {
        layer.weights.apply(|w| *w = *w as f32 as f64);
        layer.bias.apply(|w| *w = *w as f32 as f64);
    }
    let validation_error = best.mse(&x_val, &y_val);
    Net {
        name: data.name.clone(),
        mlp: best,
        epochs,
        validation_error,
    }
}

/// Trains every class's network in parallel on standardised rows; `progress(done, total)`
/// after each. `mean` and `std` are the standardisation, kept for classification.
pub fn train(
    classes: &[ClassData],
    dim: usize,
    config: &ForestConfig,
    standardisation: (Vec<f64>, Vec<f64>),
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Forest {
    let done = std::sync::atomic::AtomicUsize::new(0);
    let nets: Vec<Net> = classes
        .par_iter()
        .enumerate()
        .map(|(i, c)| {
            let net = train_net(c, dim, config, config.seed.wrapping_add(i as u64));
            let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            progress(n, classes.len());
            net
        })
        .collect();
    let mut forest = Forest {
        actions: Vec::new(),
        styles: BTreeMap::new(),
        mean: standardisation.0,
        std: standardisation.1,
    };
    for (c, net) in classes.iter().zip(nets) {
        match &c.action {
            None => forest.actions.push(net),
            Some(a) => forest.styles.entry(a.clone()).or_default().push(net),
        }
    }
    forest
}

/// A forest decision.
#[derive(Debug, Clone, PartialEq)]
pub struct Decision {
    /// Action.
    pub action: String,
    /// Style, when the action has style networks.
    pub style: Option<String>,
    /// Next-frame MSE per action network.
    pub action_errors: BTreeMap<String, f64>,
    /// Next-frame MSE per style network of the action.
    pub style_errors: BTreeMap<String, f64>,
    /// Runner-up margin `(e₂ − e₁) / e₂` of the action.
    pub confidence: f64,
    /// The same for the style.
    pub style_confidence: Option<f64>,
}

fn least(nets: &[Net], x: &DMatrix<f64>, y: &DMatrix<f64>) -> (String, f64, BTreeMap<String, f64>) {
    let errors: BTreeMap<String, f64> = nets
        .iter()
        .map(|n| (n.name.clone(), n.mlp.mse(x, y)))
        .collect();
    let mut sorted: Vec<(&String, f64)> = errors.iter().map(|(k, v)| (k, *v)).collect();
    sorted.sort_by(|a, b| a.1.total_cmp(&b.1));
    let margin = match sorted.as_slice() {
        [a, b, ..] if b.1 > 0.0 => (b.1 - a.1) / b.1,
        _ => 1.0,
    };
    let name = sorted.first().map(|e| e.0.clone()).unwrap_or_default();
    (name, margin, errors)
}

impl Forest {
    /// Standardises feature rows (frames × [`Forest::dim`]).
    pub fn standardise(&self, rows: &[f64]) -> Vec<f64> {
        let d = self.mean.len().max(1);
        rows.chunks_exact(d)
            .flat_map(|r| {
                r.iter()
                    .zip(&self.mean)
                    .zip(&self.std)
                    .map(|((x, m), s)| (x - m) / s)
            })
            .collect()
    }

    /// Classifies standardised rows (frames × `dim`); `None` with fewer than two frames.
    pub fn classify(&self, rows: &[f64], dim: usize) -> Option<Decision> {
        let n = rows.len() / dim.max(1);
        if n < 2 {
            return None;
        }
        let index: Vec<usize> = (0..n - 1).collect();
        let (x, y) = matrices(rows, dim, &index);
        let (action, confidence, action_errors) = least(&self.actions, &x, &y);
        let (style, style_confidence, style_errors) = match self.styles.get(&action) {
            Some(nets) if !nets.is_empty() => {
                let (s, c, e) = least(nets, &x, &y);
                (Some(s), Some(c), e)
            }
            _ => (None, None, BTreeMap::new()),
        };
        Some(Decision {
            action,
            style,
            action_errors,
            style_errors,
            confidence,
            style_confidence,
        })
    }

    /// Inputs of the networks (they all share them).
    pub fn dim(&self) -> usize {
        self.actions.first().map_or(0, |n| n.mlp.inputs())
    }
}

/// A network's stored form (`model export` schema): layer sizes, activations, and per layer
/// its weights (inputs × outputs, row-major) and biases.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NetParams {
    /// Input, hidden…, output sizes.
    pub sizes: Vec<usize>,
    /// One per weight layer.
    pub activations: Vec<Activation>,
    /// Per weight layer: inputs × outputs weights, row-major (single precision: the
    /// networks are trained and then rounded to it).
    pub weights: Vec<Vec<f32>>,
    /// Per weight layer: one bias per output.
    pub biases: Vec<Vec<f32>>,
    /// Epochs trained.
    pub epochs: usize,
    /// Best validation error.
    pub validation_error: f64,
}

impl NetParams {
    /// The stored form of a network.
    pub fn from_net(net: &Net) -> NetParams {
        let mut sizes = vec![net.mlp.inputs()];
        sizes.extend(net.mlp.layers.iter().map(|l| l.weights.ncols()));
        NetParams {
            sizes,
            activations: net.mlp.layers.iter().map(|l| l.activation).collect(),
            weights: net
                .mlp
                .layers
                .iter()
                .map(|l| l.weights.transpose().iter().map(|w| *w as f32).collect())
                .collect(),
            biases: net
                .mlp
                .layers
                .iter()
                .map(|l| l.bias.iter().map(|w| *w as f32).collect())
                .collect(),
            epochs: net.epochs,
            validation_error: net.validation_error,
        }
    }

    /// The network, checking every shape and value.
    pub fn to_net(&self, name: &str) -> Result<Net, String> {
        let layers = self.sizes.len().saturating_sub(1);
        if layers == 0
            || self.activations.len() != layers
            || self.weights.len() != layers
            || self.biases.len() != layers
            || self.sizes.iter().any(|&s| s == 0 || s > 1 << 16)
        {
            return Err(format!("network {name}: layer shapes disagree"));
        }
        let mut out = Vec::with_capacity(layers);
        for l in 0..layers {
            let (i, o) = (self.sizes[l], self.sizes[l + 1]);
            if self.weights[l].len() != i * o || self.biases[l].len() != o {
                return Err(format!("network {name}: layer {l} has the wrong size"));
            }
            if self.weights[l]
                .iter()
                .chain(&self.biases[l])
                .any(|v| !v.is_finite())
            {
                return Err(format!("network {name}: layer {l} has a non-finite value"));
            }
            let wide = |v: &[f32]| v.iter().map(|x| *x as f64).collect::<Vec<f64>>();
            out.push(Layer {
                weights: DMatrix::from_row_slice(i, o, &wide(&self.weights[l])),
                bias: DVector::from_column_slice(&wide(&self.biases[l])),
                activation: self.activations[l],
            });
        }
        Ok(Net {
            name: name.to_string(),
            mlp: Mlp { layers: out },
            epochs: self.epochs,
            validation_error: self.validation_error,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two kinds of motion (a slow and a fast oscillation in 3 columns): each class's network
    /// predicts its own class's next frames best, and the stored form round-trips.
    #[test]
    fn each_network_predicts_its_own_class_best() {
        let wave = |speed: f64, phase: f64, n: usize| -> Vec<f64> {
            (0..n)
                .flat_map(|t| {
                    let a = speed * t as f64 + phase;
                    [a.sin(), a.cos(), (2.0 * a).sin() * 0.5]
                })
                .collect()
        };
        let slow: Vec<Vec<f64>> = (0..3).map(|k| wave(0.1, k as f64, 120)).collect();
        let fast: Vec<Vec<f64>> = (0..3).map(|k| wave(0.6, k as f64, 120)).collect();
        let classes = vec![
            ClassData {
                action: None,
                name: "slow".into(),
                sequences: slow.iter().map(|s| s.as_slice()).collect(),
            },
            ClassData {
                action: None,
                name: "fast".into(),
                sequences: fast.iter().map(|s| s.as_slice()).collect(),
            },
        ];
        let config = ForestConfig {
            hidden: vec![8],
            activations: vec![Activation::Tanh, Activation::Linear],
            epochs: 300,
            ..ForestConfig::default()
        };
        let forest = train(
            &classes,
            3,
            &config,
            (vec![0.0; 3], vec![1.0; 3]),
            &|_, _| {},
        );
        assert_eq!(
            forest.classify(&wave(0.1, 5.0, 60), 3).unwrap().action,
            "slow"
        );
        assert_eq!(
            forest.classify(&wave(0.6, 5.0, 60), 3).unwrap().action,
            "fast"
        );
        for net in &forest.actions {
            let back = NetParams::from_net(net).to_net(&net.name).unwrap();
            assert_eq!(&back, net);
        }
    }
}
