//! iRprop− (Igel & Hüsken 2000), the Rprop variant without weight backtracking (METHOD.md §2,
//! thesis eq. 4.10–4.11, after Riedmiller & Braun 1993): each parameter has its own step,
//! grown by η⁺ while its gradient keeps its sign and shrunk by η⁻ when the sign flips, in which
//! case that parameter's gradient is set to zero for the step (so it neither moves nor adapts
//! again until the next epoch). Only the gradient's sign is used. Full batch.

use serde::{Deserialize, Serialize};

use super::mlp::{Gradient, Mlp};

/// The settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RpropConfig {
    /// Step growth, η⁺ > 1.
    #[serde(default = "eta_plus")]
    pub eta_plus: f64,
    /// Step shrink, 0 < η⁻ < 1.
    #[serde(default = "eta_minus")]
    pub eta_minus: f64,
    /// First step.
    #[serde(default = "step_initial")]
    pub step_initial: f64,
    /// Smallest step.
    #[serde(default = "step_min")]
    pub step_min: f64,
    /// Largest step.
    #[serde(default = "step_max")]
    pub step_max: f64,
}

fn eta_plus() -> f64 {
    1.2
}
fn eta_minus() -> f64 {
    0.5
}
fn step_initial() -> f64 {
    0.01
}
fn step_min() -> f64 {
    1e-6
}
fn step_max() -> f64 {
    1.0
}

impl Default for RpropConfig {
    fn default() -> Self {
        RpropConfig {
            eta_plus: eta_plus(),
            eta_minus: eta_minus(),
            step_initial: step_initial(),
            step_min: step_min(),
            step_max: step_max(),
        }
    }
}

impl RpropConfig {
    /// What is wrong with the settings, if anything.
    pub fn problems(&self) -> Vec<String> {
        let mut p = Vec::new();
        if self.eta_plus <= 1.0 || self.eta_plus.is_nan() {
            p.push(format!("eta_plus {} must be > 1", self.eta_plus));
        }
        if !(self.eta_minus > 0.0 && self.eta_minus < 1.0) {
            p.push(format!("eta_minus {} must be in (0, 1)", self.eta_minus));
        }
        if !(self.step_min > 0.0
            && self.step_min <= self.step_initial
            && self.step_initial <= self.step_max)
        {
            p.push("steps must satisfy 0 < step_min ≤ step_initial ≤ step_max".into());
        }
        p
    }
}

/// Per-parameter state, laid out like the network.
pub struct Rprop {
    config: RpropConfig,
    steps: Vec<(Vec<f64>, Vec<f64>)>,
    previous: Vec<(Vec<f64>, Vec<f64>)>,
}

fn update(config: &RpropConfig, w: &mut [f64], g: &[f64], step: &mut [f64], prev: &mut [f64]) {
    for i in 0..w.len() {
        let mut gi = g[i];
        let sign = gi * prev[i];
        if sign > 0.0 {
            step[i] = (step[i] * config.eta_plus).min(config.step_max);
        } else if sign < 0.0 {
            step[i] = (step[i] * config.eta_minus).max(config.step_min);
            gi = 0.0;
        }
        if gi > 0.0 {
            w[i] -= step[i];
        } else if gi < 0.0 {
            w[i] += step[i];
        }
        prev[i] = gi;
    }
}

impl Rprop {
    /// Fresh state for `net`.
    pub fn new(net: &Mlp, config: RpropConfig) -> Rprop {
        let shape = |v: f64| {
            net.layers
                .iter()
                .map(|l| (vec![v; l.weights.len()], vec![v; l.bias.len()]))
                .collect::<Vec<_>>()
        };
        Rprop {
            config,
            steps: shape(config.step_initial),
            previous: shape(0.0),
        }
    }

    /// One step from the epoch's gradient.
    pub fn step(&mut self, net: &mut Mlp, gradient: &Gradient) {
        for (l, layer) in net.layers.iter_mut().enumerate() {
            let (step_w, step_b) = &mut self.steps[l];
            let (prev_w, prev_b) = &mut self.previous[l];
            update(
                &self.config,
                layer.weights.as_mut_slice(),
                gradient[l].0.as_slice(),
                step_w,
                prev_w,
            );
            update(
                &self.config,
                layer.bias.as_mut_slice(),
                gradient[l].1.as_slice(),
                step_b,
                prev_b,
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::mlp::Activation;
    use super::*;
    use nalgebra::DMatrix;

    fn xor() -> (DMatrix<f64>, DMatrix<f64>) {
        let x = DMatrix::from_row_slice(4, 2, &[0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 1.0]);
        let t = DMatrix::from_row_slice(4, 1, &[0.0, 1.0, 1.0, 0.0]);
        (x, t)
    }

    /// Epochs until the error is below `goal` (or `None` within `limit`).
    fn train(seed: u64, goal: f64, limit: usize) -> (Option<usize>, Mlp) {
        let (x, t) = xor();
        let mut net = Mlp::new(&[2, 4, 1], &[Activation::Tanh, Activation::Linear], seed);
        let mut rprop = Rprop::new(
            &net,
            RpropConfig {
                step_initial: 0.1,
                ..RpropConfig::default()
            },
        );
        for epoch in 0..limit {
            let (error, g) = net.gradient(&x, &t);
            if error < goal {
                return (Some(epoch), net);
            }
            rprop.step(&mut net, &g);
        }
        (None, net)
    }

    /// iRprop− learns XOR to an MSE of 1e-4 within 100 epochs (median over seeds), from most seeds
    /// (Rprop's published XOR runs take tens to hundreds of epochs).
    #[test]
    fn learns_xor_in_the_expected_number_of_epochs() {
        let epochs: Vec<Option<usize>> = (0..10).map(|s| train(s, 1e-4, 2000).0).collect();
        let solved: Vec<usize> = epochs.iter().flatten().copied().collect();
        println!("epochs to MSE 1e-4 per seed: {epochs:?}");
        assert!(solved.len() >= 8, "{epochs:?}");
        let mut sorted = solved.clone();
        sorted.sort();
        let median = sorted[sorted.len() / 2];
        assert!(median <= 100, "median {median} epochs: {epochs:?}");
    }

    #[test]
    fn training_is_deterministic_for_a_seed() {
        let (a, net_a) = train(4, 1e-6, 300);
        let (b, net_b) = train(4, 1e-6, 300);
        assert_eq!(a, b);
        assert_eq!(net_a, net_b);
        assert_ne!(net_a, train(5, 1e-6, 300).1);
    }

    /// A fitted sine: one input, 8 tanh units, one output, to MSE < 1e-3.
    #[test]
    fn fits_a_sine() {
        let x = DMatrix::from_fn(64, 1, |i, _| -3.0 + 6.0 * i as f64 / 63.0);
        let t = x.map(f64::sin);
        let mut net = Mlp::new(&[1, 8, 1], &[Activation::Tanh, Activation::Linear], 1);
        let mut rprop = Rprop::new(&net, RpropConfig::default());
        let mut epochs = None;
        for epoch in 0..3000 {
            let (error, g) = net.gradient(&x, &t);
            if error < 1e-3 {
                epochs = Some(epoch);
                break;
            }
            rprop.step(&mut net, &g);
        }
        let epochs = epochs.expect("the sine was not fitted in 3000 epochs");
        assert!(epochs < 1500, "{epochs} epochs");
    }
}
