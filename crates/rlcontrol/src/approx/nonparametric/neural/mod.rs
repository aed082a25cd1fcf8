//! Neural fitted Q-iteration (NFQ; Riedmiller 2005, "Neural fitted Q iteration — first
//! experiences with a data efficient neural reinforcement learning method", ECML 2005): a
//! multilayer perceptron as the regressor of fitted Q-iteration (Alg. 8.2).
//!
//! [`NeuralQ`] is one network `Q̂(x, u_j) = net([s(x), e_j])` with the state scaled to
//! `[−1, 1]^D` by the state box (`s`) and the action one-hot (`e_j`) as input, as Riedmiller's
//! one network with state and action inputs (the network shares its hidden features across
//! actions, and each fit trains on all the samples at once); hidden layers of sigmoid (or tanh)
//! units and a linear output. Every [`QRegressor::fit`] retrains it on all the targets, full
//! batch, for `epochs` epochs of either
//!
//! - **Rprop** (Riedmiller & Braun 1993, iRprop− of Igel & Hüsken 2000), Riedmiller's choice:
//!   per-weight steps `Δ_w`, from `Δ_0`; if `g_w g_w^prev > 0`, `Δ_w ← min(η⁺ Δ_w, Δ_max)`; if
//!   `< 0`, `Δ_w ← max(η⁻ Δ_w, Δ_min)` and `g_w ← 0`; then `w ← w − sign(g_w) Δ_w`,
//!   `g_w^prev ← g_w` (`η⁺ = 1.2`, `η⁻ = 0.5`, `Δ_min = 1e−6`, `Δ_max = 50`, `Δ_0 = 0.1`); or
//! - **Adam** (candle-nn's `AdamW` with weight decay 0).
//!
//! The gradients of the mean squared error are candle's autodiff (`Var`, `backward`), in `f64`.
//! The targets are standardized before training (mean and standard deviation of the targets of
//! the fit, undone at the output), a reparametrization: Riedmiller's costs lay in `[0, 1]`, the
//! returns here are in the hundreds.
//!
//! Defaults from the paper: 2 hidden layers of 5 sigmoid units (its pole and mountain-car
//! networks), Rprop, weights drawn uniformly in `[−0.5, 0.5]`, and the network initialized
//! once, before the first iteration (the paper's `NFQ_main`: `init_MLP() → Q_0`, then at each
//! iteration `Rprop_training(P) → Q_{k+1}` from the current weights, `warm_start = true`; each
//! training restarts Rprop's step sizes from `Δ_0`). `warm_start = false` draws new weights
//! before every fit instead. 300 epochs per training is this library's choice. The weights are
//! drawn from `seeded(derive_seed(seed, k))` before the fit `k = 0, 1, …` of this regressor
//! (only `k = 0` with a warm start), by this module, not by candle, so results depend only on
//! the seed.
//!
//! Predictions ([`QApproximator::q_values`]) are computed by this module in plain `f64` from the
//! trained weights, on the calling thread; training runs candle's CPU kernels, whose matrix
//! products (`gemm`) may split work over threads. `tests` checks that fits on rayon pools of 1
//! and 2 threads give the same bits on this project's machine; candle does not promise it.
//!
//! Speed: candle asks for its thread count at every matrix product, and without the
//! environment variable `RAYON_NUM_THREADS` it counts the physical cores from the system each
//! time; on a 2-core Linux machine a DC-motor iteration (15000 samples, 300 epochs) took 2.8 s
//! without it and 1.2 s with `RAYON_NUM_THREADS=2`.

use candle_core::{DType, Device, Tensor, Var};
use candle_nn::{AdamW, Optimizer, ParamsAdamW};
use rand::RngExt;
use serde::{Deserialize, Serialize};

use crate::approx::{QApproximator, QRegressor, StateActions};
use crate::error::{Error, Result};
use crate::random::{derive_seed, seeded};
use crate::validate::{self, Settings};

/// The hidden units' activation of [`NeuralQ`] (Riedmiller 2005 used sigmoids).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Activation {
    /// `σ(z) = 1 / (1 + e^{−z})` (computed as `(1 + tanh(z/2))/2`).
    Sigmoid,
    /// `tanh(z)`.
    Tanh,
}

/// The training rule of [`NeuralQ`]: full-batch Rprop (Riedmiller 2005) or Adam.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Training {
    /// iRprop− (Riedmiller & Braun 1993; Igel & Hüsken 2000): `η⁺ = 1.2`, `η⁻ = 0.5`,
    /// `Δ_0 = 0.1`, `Δ ∈ [1e−6, 50]`.
    Rprop,
    /// Adam (Kingma & Ba 2015; candle-nn's `AdamW`, weight decay 0) with `learning_rate`.
    Adam,
}

/// Settings of the NFQ regressor (Riedmiller 2005); see the module documentation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NeuralSettings {
    /// Units of each hidden layer (each ≥ 1; default `[5, 5]`, the paper's networks).
    pub hidden: Vec<usize>,
    /// Hidden activation (default sigmoid, the paper's).
    pub activation: Activation,
    /// Rprop (default, the paper's) or Adam.
    pub training: Training,
    /// Full-batch epochs per fit (≥ 1; default 300).
    pub epochs: usize,
    /// Adam's step size (> 0; default 0.01); unused by Rprop.
    pub learning_rate: f64,
    /// Rprop's initial step `Δ_0` (> 0; default 0.1).
    pub initial_step: f64,
    /// Train each fit from the last fit's weights (default true, the paper's algorithm);
    /// false draws new random weights before every fit.
    pub warm_start: bool,
    /// Seed of the initial weights.
    pub seed: u64,
}

impl Default for NeuralSettings {
    fn default() -> Self {
        NeuralSettings {
            hidden: vec![5, 5],
            activation: Activation::Sigmoid,
            training: Training::Rprop,
            epochs: 300,
            learning_rate: 0.01,
            initial_step: 0.1,
            warm_start: true,
            seed: 0,
        }
    }
}

impl Settings for NeuralSettings {
    fn check(&self) -> Result<()> {
        validate::at_least("hidden layers", self.hidden.len(), 1)?;
        for &units in &self.hidden {
            validate::at_least("hidden", units, 1)?;
        }
        validate::at_least("epochs", self.epochs, 1)?;
        validate::positive("learning_rate", self.learning_rate)?;
        validate::positive("initial_step", self.initial_step)?;
        Ok(())
    }
}

/// Elements of the largest tensor of one block of rows in training (8192 `f64`s, 64 KiB:
/// below the allocator's threshold for returning memory to the system).
const BLOCK_ELEMENTS: usize = 8192;

/// Rprop's constants (Riedmiller & Braun 1993).
const ETA_PLUS: f64 = 1.2;
const ETA_MINUS: f64 = 0.5;
const STEP_MIN: f64 = 1e-6;
const STEP_MAX: f64 = 50.0;

/// One dense layer, `y = a(W x + b)`, `W` row-major `outputs × inputs`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Layer {
    inputs: usize,
    outputs: usize,
    weights: Vec<f64>,
    bias: Vec<f64>,
}

/// The NFQ Q-function (Riedmiller 2005): one MLP over the scaled state and the one-hot action.
///
/// In files (serde) the network is written whole: its settings, state box, weights and biases
/// (exact floats), output scaling and fit count; reading one checks that the layers chain from
/// `D + M` inputs to one output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "NeuralParts")]
pub struct NeuralQ {
    settings: NeuralSettings,
    low: Vec<f64>,
    high: Vec<f64>,
    actions: usize,
    layers: Vec<Layer>,
    /// Output scale and offset (the targets' standardization).
    scale: f64,
    offset: f64,
    fits: u64,
}

/// A [`NeuralQ`] as read, before its layers are checked.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct NeuralParts {
    settings: NeuralSettings,
    low: Vec<f64>,
    high: Vec<f64>,
    actions: usize,
    layers: Vec<Layer>,
    scale: f64,
    offset: f64,
    fits: u64,
}

impl TryFrom<NeuralParts> for NeuralQ {
    type Error = Error;

    fn try_from(p: NeuralParts) -> Result<Self> {
        // The box, the settings and the action count as a new network checks them.
        NeuralQ::new(p.settings.clone(), &p.low, &p.high, p.actions)?;
        let mut inputs = p.low.len() + p.actions;
        for (k, layer) in p.layers.iter().enumerate() {
            if layer.inputs != inputs
                || layer.outputs == 0
                || layer.weights.len() != layer.inputs * layer.outputs
                || layer.bias.len() != layer.outputs
            {
                return Err(Error::Shape(format!(
                    "layer {k} of the network: {} inputs (expected {inputs}), {} outputs, {} weights, {} biases",
                    layer.inputs,
                    layer.outputs,
                    layer.weights.len(),
                    layer.bias.len()
                )));
            }
            inputs = layer.outputs;
        }
        if inputs != 1 || p.layers.is_empty() {
            return Err(Error::Shape(format!(
                "the network ends in {inputs} outputs; expected 1"
            )));
        }
        Ok(NeuralQ {
            settings: p.settings,
            low: p.low,
            high: p.high,
            actions: p.actions,
            layers: p.layers,
            scale: p.scale,
            offset: p.offset,
            fits: p.fits,
        })
    }
}

/// Buffers of one [`NeuralQ`] evaluation.
#[derive(Debug, Clone, Default)]
pub struct NeuralScratch {
    a: Vec<f64>,
    b: Vec<f64>,
}

fn candle(e: candle_core::Error) -> Error {
    Error::Unsupported(format!("neural network (candle): {e}"))
}

impl NeuralQ {
    /// An NFQ network over the state box `[low, high]` with `actions` discrete actions, with
    /// `Q̂ = 0` until the first fit. Errors name the first invalid setting.
    pub fn new(
        settings: NeuralSettings,
        low: &[f64],
        high: &[f64],
        actions: usize,
    ) -> Result<Self> {
        settings.check()?;
        validate::at_least("actions", actions, 1)?;
        validate::at_least("dimension", low.len(), 1)?;
        if low.len() != high.len()
            || low
                .iter()
                .zip(high)
                .any(|(l, h)| l.is_nan() || h.is_nan() || h <= l)
        {
            return Err(Error::setting(
                "state box",
                format!("{low:?} to {high:?}"),
                "low < high in every dimension",
            ));
        }
        let mut q = NeuralQ {
            settings,
            low: low.to_vec(),
            high: high.to_vec(),
            actions,
            layers: Vec::new(),
            scale: 0.0,
            offset: 0.0,
            fits: 0,
        };
        q.layers = q.initial_layers(0);
        Ok(q)
    }

    /// The settings.
    pub fn settings(&self) -> &NeuralSettings {
        &self.settings
    }

    /// The number of weights and biases.
    pub fn num_parameters(&self) -> usize {
        self.layers
            .iter()
            .map(|l| l.weights.len() + l.bias.len())
            .sum()
    }

    /// State dimension `D`.
    pub fn dimension(&self) -> usize {
        self.low.len()
    }

    /// Weights uniform in `[−0.5, 0.5]` (Riedmiller 2005) from `seeded(derive_seed(seed, fit))`.
    fn initial_layers(&self, fit: u64) -> Vec<Layer> {
        let mut rng = seeded(derive_seed(self.settings.seed, fit));
        let mut sizes = vec![self.low.len() + self.actions];
        sizes.extend(&self.settings.hidden);
        sizes.push(1);
        sizes
            .windows(2)
            .map(|w| {
                let (inputs, outputs) = (w[0], w[1]);
                let mut draw =
                    |n: usize| -> Vec<f64> { (0..n).map(|_| rng.random::<f64>() - 0.5).collect() };
                Layer {
                    inputs,
                    outputs,
                    weights: draw(inputs * outputs),
                    bias: draw(outputs),
                }
            })
            .collect()
    }

    /// Writes the network input of `(x, u_j)` into `out`.
    fn input(&self, x: &[f64], action: usize, out: &mut Vec<f64>) {
        out.clear();
        out.extend(
            x.iter()
                .zip(self.low.iter().zip(&self.high))
                .map(|(&v, (&l, &h))| 2.0 * (v - l) / (h - l) - 1.0),
        );
        out.extend((0..self.actions).map(|j| f64::from(u8::from(j == action))));
    }

    fn activate(&self, z: f64) -> f64 {
        match self.settings.activation {
            Activation::Sigmoid => 0.5 * (1.0 + (0.5 * z).tanh()),
            Activation::Tanh => z.tanh(),
        }
    }

    /// `Q̂(x, u_j)` in plain `f64`.
    fn predict(&self, x: &[f64], action: usize, scratch: &mut NeuralScratch) -> f64 {
        self.input(x, action, &mut scratch.a);
        let last = self.layers.len() - 1;
        for (k, layer) in self.layers.iter().enumerate() {
            scratch.b.clear();
            for o in 0..layer.outputs {
                let row = &layer.weights[o * layer.inputs..(o + 1) * layer.inputs];
                let z = row
                    .iter()
                    .zip(&scratch.a)
                    .fold(layer.bias[o], |s, (w, a)| s + w * a);
                scratch.b.push(if k == last { z } else { self.activate(z) });
            }
            std::mem::swap(&mut scratch.a, &mut scratch.b);
        }
        self.offset + self.scale * scratch.a[0]
    }

    /// The forward pass on candle tensors (`inputs` is `n × (D + M)`, each weight variable
    /// `inputs × outputs`), `n × 1` outputs.
    fn forward(&self, vars: &[(Var, Var)], inputs: &Tensor) -> candle_core::Result<Tensor> {
        let mut h = inputs.clone();
        for (k, (w, b)) in vars.iter().enumerate() {
            let z = h.matmul(w.as_tensor())?.broadcast_add(b.as_tensor())?;
            h = if k + 1 == vars.len() {
                z
            } else {
                match self.settings.activation {
                    Activation::Sigmoid => candle_nn::ops::sigmoid(&z)?,
                    Activation::Tanh => z.tanh()?,
                }
            };
        }
        Ok(h)
    }

    /// Trains the network on `(inputs, targets)` (targets already standardized).
    fn train(&mut self, inputs: &StateActions, targets: &[f64]) -> candle_core::Result<()> {
        let device = Device::Cpu;
        let n = inputs.len();
        let width = self.low.len() + self.actions;
        let mut rows = Vec::with_capacity(n * width);
        let mut buffer = Vec::with_capacity(width);
        for i in 0..n {
            self.input(inputs.state(i), inputs.actions[i], &mut buffer);
            rows.extend_from_slice(&buffer);
        }
        let x = Tensor::from_vec(rows, (n, width), &device)?;
        let y = Tensor::from_vec(targets.to_vec(), (n, 1), &device)?;
        let vars = self
            .layers
            .iter()
            .map(|l| {
                let w = Tensor::from_vec(
                    transposed(&l.weights, l.outputs, l.inputs),
                    (l.inputs, l.outputs),
                    &device,
                )?;
                let b = Tensor::from_vec(l.bias.clone(), l.outputs, &device)?;
                Ok((Var::from_tensor(&w)?, Var::from_tensor(&b)?))
            })
            .collect::<candle_core::Result<Vec<_>>>()?;
        let flat: Vec<Var> = vars
            .iter()
            .flat_map(|(w, b)| [w.clone(), b.clone()])
            .collect();
        // The mean squared error over all samples (full batch), summed over blocks of rows
        // whose tensors stay small: one n-row tensor per operation would be allocated and
        // freed by the system (mmap) at every operation of every epoch, and the page faults
        // cost more than the arithmetic.
        let widest = self
            .layers
            .iter()
            .map(|l| l.inputs.max(l.outputs))
            .max()
            .unwrap_or(1);
        let rows = (BLOCK_ELEMENTS / widest).max(1);
        let blocks = (0..n)
            .step_by(rows)
            .map(|start| {
                let len = rows.min(n - start);
                Ok((x.narrow(0, start, len)?, y.narrow(0, start, len)?))
            })
            .collect::<candle_core::Result<Vec<_>>>()?;
        let loss = |q: &Self| -> candle_core::Result<Tensor> {
            let mut total: Option<Tensor> = None;
            for (x, y) in &blocks {
                let sum = (q.forward(&vars, x)? - y)?.sqr()?.sum_all()?;
                total = Some(match total {
                    None => sum,
                    Some(t) => (t + sum)?,
                });
            }
            match total {
                Some(t) => t / n as f64,
                None => Tensor::zeros((), DType::F64, &device),
            }
        };
        match self.settings.training {
            Training::Adam => {
                let params = ParamsAdamW {
                    lr: self.settings.learning_rate,
                    weight_decay: 0.0,
                    ..ParamsAdamW::default()
                };
                let mut adam = AdamW::new(flat.clone(), params)?;
                for _ in 0..self.settings.epochs {
                    adam.backward_step(&loss(self)?)?;
                }
            }
            Training::Rprop => {
                let mut host: Vec<Vec<f64>> = flat
                    .iter()
                    .map(|v| v.as_tensor().flatten_all()?.to_vec1::<f64>())
                    .collect::<candle_core::Result<_>>()?;
                let mut steps: Vec<Vec<f64>> = host
                    .iter()
                    .map(|w| vec![self.settings.initial_step; w.len()])
                    .collect();
                let mut previous: Vec<Vec<f64>> = host.iter().map(|w| vec![0.0; w.len()]).collect();
                for _ in 0..self.settings.epochs {
                    let grads = loss(self)?.backward()?;
                    for (k, var) in flat.iter().enumerate() {
                        let Some(g) = grads.get(var) else { continue };
                        let g = g.flatten_all()?.to_vec1::<f64>()?;
                        rprop_step(&mut host[k], &g, &mut steps[k], &mut previous[k]);
                        let shape = var.as_tensor().shape().clone();
                        var.set(&Tensor::from_vec(host[k].clone(), shape, &device)?)?;
                    }
                }
            }
        }
        for (layer, (w, b)) in self.layers.iter_mut().zip(&vars) {
            let columns: Vec<f64> = w
                .as_tensor()
                .flatten_all()?
                .to_dtype(DType::F64)?
                .to_vec1()?;
            layer.weights = transposed(&columns, layer.inputs, layer.outputs);
            layer.bias = b.as_tensor().to_vec1()?;
        }
        Ok(())
    }
}

impl NeuralQ {
    /// Re-expresses the network in the target units `(mean, std)` without changing `Q̂`: the
    /// output layer `z` becomes `(offset + scale z − mean) / std`, so a warm-started training
    /// begins at `Q̂_k` exactly (up to rounding).
    fn restandardize(&mut self, mean: f64, std: f64) {
        let ratio = self.scale / std;
        let shift = (self.offset - mean) / std;
        if let Some(output) = self.layers.last_mut() {
            output.weights.iter_mut().for_each(|w| *w *= ratio);
            output.bias.iter_mut().for_each(|b| *b = *b * ratio + shift);
        }
        (self.scale, self.offset) = (std, mean);
    }
}

/// The transpose of the row-major `rows × columns` matrix `m`, row-major.
fn transposed(m: &[f64], rows: usize, columns: usize) -> Vec<f64> {
    (0..columns)
        .flat_map(|c| (0..rows).map(move |r| m[r * columns + c]))
        .collect()
}

/// One iRprop− step on the weights `w` with gradient `g` (Riedmiller & Braun 1993; Igel &
/// Hüsken 2000): per-weight steps grow by `η⁺` while the gradient keeps its sign, shrink by `η⁻`
/// (and the gradient is forgotten) when it changes sign; each weight moves by `−sign(g) Δ`.
fn rprop_step(w: &mut [f64], g: &[f64], steps: &mut [f64], previous: &mut [f64]) {
    for (((w, &g), step), prev) in w.iter_mut().zip(g).zip(steps).zip(previous) {
        let mut g = g;
        let sign = g * *prev;
        if sign > 0.0 {
            *step = (*step * ETA_PLUS).min(STEP_MAX);
        } else if sign < 0.0 {
            *step = (*step * ETA_MINUS).max(STEP_MIN);
            g = 0.0;
        }
        if g > 0.0 {
            *w -= *step;
        } else if g < 0.0 {
            *w += *step;
        }
        *prev = g;
    }
}

impl QApproximator for NeuralQ {
    type Scratch = NeuralScratch;

    fn num_actions(&self) -> usize {
        self.actions
    }

    /// `Q̂(x, u_j)` for every action: one forward pass per action, in `f64` on this thread.
    fn q_values(&self, x: &[f64], scratch: &mut NeuralScratch, out: &mut [f64]) {
        for (j, q) in out.iter_mut().enumerate() {
            *q = self.predict(x, j, scratch);
        }
    }
}

impl QRegressor for NeuralQ {
    /// Trains the network on all `(x_i, u_i) ↦ q_i` (NFQ's supervised step, Riedmiller
    /// 2005): from the current weights (`warm_start`, the default) or new random ones, full
    /// batch, `epochs` epochs.
    fn fit(&mut self, inputs: &StateActions, targets: &[f64]) -> Result<()> {
        if targets.len() != inputs.len() || inputs.dimension != self.low.len() {
            return Err(Error::Shape(format!(
                "{} targets for {} inputs of dimension {} (the network takes {})",
                targets.len(),
                inputs.len(),
                inputs.dimension,
                self.low.len()
            )));
        }
        if let Some(&bad) = inputs.actions.iter().find(|&&a| a >= self.actions) {
            validate::index("action", bad, self.actions, "actions")?;
        }
        if !self.settings.warm_start {
            // The first fit starts from the weights `new` drew, like a warm start's.
            self.layers = self.initial_layers(self.fits);
        }
        self.fits += 1;
        if targets.is_empty() {
            (self.scale, self.offset) = (0.0, 0.0);
            return Ok(());
        }
        let n = targets.len() as f64;
        let mean = targets.iter().sum::<f64>() / n;
        let var = targets.iter().map(|t| (t - mean) * (t - mean)).sum::<f64>() / n;
        let std = if var > 0.0 { var.sqrt() } else { 1.0 };
        if self.settings.warm_start && self.scale > 0.0 {
            self.restandardize(mean, std);
        }
        let scaled: Vec<f64> = targets.iter().map(|t| (t - mean) / std).collect();
        self.train(inputs, &scaled).map_err(candle)?;
        (self.scale, self.offset) = (std, mean);
        Ok(())
    }
}

#[cfg(test)]
mod tests;
