//! A small multi-layer perceptron: full-batch forward pass and the gradient of the mean square
//! error by backpropagation (nalgebra matrices; the matrix products are nalgebra's).

use nalgebra::{DMatrix, DVector};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// A layer's activation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Activation {
    /// 1 / (1 + e^−x) (MATLAB's `logsig`).
    Logsig,
    /// tanh x.
    Tanh,
    /// x.
    Linear,
}

impl Activation {
    fn apply(self, m: &mut DMatrix<f64>) {
        match self {
            Activation::Logsig => m.apply(|x| *x = 1.0 / (1.0 + (-*x).exp())),
            Activation::Tanh => m.apply(|x| *x = x.tanh()),
            Activation::Linear => {}
        }
    }

    /// The derivative, from the activation's output.
    fn derivative_from_output(self, h: f64) -> f64 {
        match self {
            Activation::Logsig => h * (1.0 - h),
            Activation::Tanh => 1.0 - h * h,
            Activation::Linear => 1.0,
        }
    }
}

/// One layer: `out = act(in · weights + bias)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Layer {
    /// Inputs × outputs.
    pub weights: DMatrix<f64>,
    /// One per output.
    pub bias: DVector<f64>,
    /// The activation.
    pub activation: Activation,
}

/// The network.
#[derive(Debug, Clone, PartialEq)]
pub struct Mlp {
    /// Input to output.
    pub layers: Vec<Layer>,
}

/// The gradient of every parameter, laid out like the network.
pub type Gradient = Vec<(DMatrix<f64>, DVector<f64>)>;

impl Mlp {
    /// A network of `sizes` (input, hidden…, output) with one activation per weight layer,
    /// weights drawn uniformly in ±√(6 / (fan-in + fan-out)) (Glorot), seeded.
    pub fn new(sizes: &[usize], activations: &[Activation], seed: u64) -> Mlp {
        assert_eq!(sizes.len(), activations.len() + 1);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let layers = sizes
            .windows(2)
            .zip(activations)
            .map(|(w, &activation)| {
                let limit = (6.0 / (w[0] + w[1]) as f64).sqrt();
                Layer {
                    weights: DMatrix::from_fn(w[0], w[1], |_, _| rng.random_range(-limit..limit)),
                    bias: DVector::zeros(w[1]),
                    activation,
                }
            })
            .collect();
        Mlp { layers }
    }

    /// Inputs.
    pub fn inputs(&self) -> usize {
        self.layers.first().map_or(0, |l| l.weights.nrows())
    }

    /// Outputs.
    pub fn outputs(&self) -> usize {
        self.layers.last().map_or(0, |l| l.weights.ncols())
    }

    /// Parameters.
    pub fn parameters(&self) -> usize {
        self.layers
            .iter()
            .map(|l| l.weights.len() + l.bias.len())
            .sum()
    }

    /// Every layer's output for a batch (rows are samples); the last is the prediction.
    pub fn forward_all(&self, x: &DMatrix<f64>) -> Vec<DMatrix<f64>> {
        let mut outs: Vec<DMatrix<f64>> = Vec::with_capacity(self.layers.len());
        for layer in &self.layers {
            let input = outs.last().unwrap_or(x);
            let mut z = input * &layer.weights;
            for mut row in z.row_iter_mut() {
                row += layer.bias.transpose();
            }
            layer.activation.apply(&mut z);
            outs.push(z);
        }
        outs
    }

    /// The prediction for a batch.
    pub fn forward(&self, x: &DMatrix<f64>) -> DMatrix<f64> {
        self.forward_all(x).pop().unwrap_or_else(|| x.clone())
    }

    /// Mean square error of the prediction against `target` (over samples and outputs).
    pub fn mse(&self, x: &DMatrix<f64>, target: &DMatrix<f64>) -> f64 {
        let y = self.forward(x);
        (y - target).norm_squared() / target.len().max(1) as f64
    }

    /// The error and its gradient with respect to every weight and bias.
    pub fn gradient(&self, x: &DMatrix<f64>, target: &DMatrix<f64>) -> (f64, Gradient) {
        let outs = self.forward_all(x);
        let y = outs.last().expect("a network has layers");
        let diff = y - target;
        let n = target.len().max(1) as f64;
        let error = diff.norm_squared() / n;
        let mut delta = diff * (2.0 / n);
        let mut grads: Gradient = Vec::with_capacity(self.layers.len());
        for (l, layer) in self.layers.iter().enumerate().rev() {
            let out = &outs[l];
            delta.zip_apply(out, |d, h| *d *= layer.activation.derivative_from_output(h));
            let input = if l == 0 { x } else { &outs[l - 1] };
            let gw = input.transpose() * &delta;
            let gb = DVector::from_iterator(delta.ncols(), delta.column_iter().map(|c| c.sum()));
            if l > 0 {
                delta = &delta * layer.weights.transpose();
            }
            grads.push((gw, gb));
        }
        grads.reverse();
        (error, grads)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The backpropagated gradient against central finite differences, on a small network with
    /// every activation.
    #[test]
    #[allow(clippy::needless_range_loop)]
    fn gradients_match_finite_differences() {
        let net = Mlp::new(
            &[3, 5, 4, 2],
            &[Activation::Logsig, Activation::Tanh, Activation::Linear],
            3,
        );
        let x = DMatrix::from_fn(7, 3, |i, j| ((i * 3 + j) as f64 * 0.37).sin());
        let t = DMatrix::from_fn(7, 2, |i, j| ((i + 2 * j) as f64 * 0.21).cos());
        let (_, grads) = net.gradient(&x, &t);
        let h = 1e-6;
        let mut worst: f64 = 0.0;
        for l in 0..net.layers.len() {
            for k in 0..net.layers[l].weights.len() + net.layers[l].bias.len() {
                let bump = |delta: f64| {
                    let mut n = net.clone();
                    let wl = n.layers[l].weights.len();
                    if k < wl {
                        n.layers[l].weights[k] += delta;
                    } else {
                        n.layers[l].bias[k - wl] += delta;
                    }
                    n.mse(&x, &t)
                };
                let numeric = (bump(h) - bump(-h)) / (2.0 * h);
                let wl = net.layers[l].weights.len();
                let analytic = if k < wl {
                    grads[l].0[k]
                } else {
                    grads[l].1[k - wl]
                };
                worst = worst
                    .max((numeric - analytic).abs() / (1e-8 + numeric.abs().max(analytic.abs())));
            }
        }
        assert!(worst < 1e-5, "worst relative difference {worst}");
    }
}
