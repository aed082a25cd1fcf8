//! The learned generalizing transition models of approximate Dyna: [`TransitionModel`], a
//! memory of the real transitions with a local-linear-regression or per-action linear
//! least-squares regression of the outcomes (described on the type).

use serde::{Deserialize, Serialize};

use crate::approx::nonparametric::llr::PivotedQr;
use crate::approx::nonparametric::{DEFAULT_RCOND, Llr, LlrScratch, LlrSettings, LocalFit};
use crate::approx::{QRegressor, StateActions};
use crate::error::{Error, Result};

/// The kind of learned model of approximate Dyna.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum LearnedModel {
    /// Local linear regression over the K nearest stored samples of the action.
    #[default]
    Llr,
    /// One affine least-squares model `[x'; r] ≈ W_u [x; 1]` per action.
    Linear,
}

/// What a prediction was made from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Prediction {
    /// The affine fit (of the K neighbours, or of all samples of the action).
    Affine,
    /// The mean of the neighbours' (or the action's samples') outcomes: too few samples for the
    /// affine fit, or a rank-deficient design.
    Mean,
}

/// The linear model of one action: the Givens-updated factor `R` (`p × p`, upper triangular,
/// row-major, `p = D + 1`) and `Qᵀ Y` (`p × o`, `o = D + 1` outputs), the sum of outcomes, the
/// sample count, and the solved coefficients `W_uᵀ` (`p × o`).
#[derive(Debug, Clone)]
struct LinearOutcomes {
    /// `p`.
    inputs: usize,
    factor: Vec<f64>,
    projected: Vec<f64>,
    sums: Vec<f64>,
    count: usize,
    coefficients: Vec<f64>,
    affine: bool,
}

impl LinearOutcomes {
    fn new(inputs: usize, outputs: usize) -> Self {
        LinearOutcomes {
            inputs,
            factor: vec![0.0; inputs * inputs],
            projected: vec![0.0; inputs * outputs],
            sums: vec![0.0; outputs],
            count: 0,
            coefficients: vec![0.0; inputs * outputs],
            affine: false,
        }
    }

    /// Adds the row `z` (destroyed) with outcome `y` (destroyed) by Givens rotations that zero
    /// `z` against the rows of `R`, applying the same rotations to `Qᵀ Y`.
    fn add(&mut self, z: &mut [f64], y: &mut [f64]) {
        let (p, o) = (z.len(), y.len());
        for (s, v) in self.sums.iter_mut().zip(y.iter()) {
            *s += v;
        }
        self.count += 1;
        for k in 0..p {
            if z[k] == 0.0 {
                continue;
            }
            let (a, b) = (self.factor[k * p + k], z[k]);
            let radius = a.hypot(b);
            let (cos, sin) = (a / radius, b / radius);
            let row = &mut self.factor[k * p..(k + 1) * p];
            for (r, w) in row[k..].iter_mut().zip(&mut z[k..]) {
                let (old, new) = (*r, *w);
                *r = cos * old + sin * new;
                *w = cos * new - sin * old;
            }
            for (c, v) in self.projected[k * o..(k + 1) * o]
                .iter_mut()
                .zip(y.iter_mut())
            {
                let (r, w) = (*c, *v);
                *c = cos * r + sin * w;
                *v = cos * w - sin * r;
            }
        }
    }

    /// Solves `R W_uᵀ = Qᵀ Y` by the pivoted QR of `R` (rank threshold [`DEFAULT_RCOND`]);
    /// a rank-deficient `R` (or fewer than `p` samples) leaves the mean as the prediction.
    fn solve(&mut self, qr: &mut PivotedQr) {
        let (p, o) = (self.inputs, self.sums.len());
        self.affine = false;
        if self.count < p {
            return;
        }
        let mut matrix = qr.matrix(p, p, p);
        for i in 0..p {
            for j in 0..p {
                matrix[(i, j)] = self.factor[i * p + j];
            }
        }
        if !qr.factor(DEFAULT_RCOND) {
            return;
        }
        for output in 0..o {
            for (i, b) in qr.rhs().iter_mut().enumerate() {
                *b = self.projected[i * o + output];
            }
            let solution = qr.solve();
            if solution.iter().any(|v| !v.is_finite()) {
                return;
            }
            for (i, &v) in solution.iter().enumerate() {
                self.coefficients[i * o + output] = v;
            }
        }
        self.affine = true;
    }
}

/// The regression of the outcomes.
#[derive(Debug, Clone)]
enum Regression {
    Llr {
        llr: Box<Llr>,
        /// Samples in the k-d trees.
        fitted: usize,
        /// Zero targets for [`QRegressor::fit`] (the outcomes are read through the weights).
        zeros: Vec<f64>,
        scratch: LlrScratch,
        weights: Vec<(u32, f64)>,
    },
    Linear {
        models: Vec<LinearOutcomes>,
        qr: PivotedQr,
        /// `[z; 1]` and `y` of the sample being added or queried.
        row: Vec<f64>,
        outcome: Vec<f64>,
    },
}

/// A learned generalizing model of the transitions of a system with a box of states and
/// discrete actions: a memory of the real transitions `(x, u, x', r, terminal)` and, per
/// discrete action `u`, a regression of the outcome `y = [x'; r]` on the state, either
///
/// - **local linear regression** (`llr`): the affine least-squares fit of the K nearest stored
///   samples of action `u` under the distance of the state scaled to the state box
///   (`W = diag(2 / (high − low))`), computed by the library's [`Llr`] as smoother weights
///   `ŷ = Σ_k w_k y_k` (one fit serves every output), each output clipped to its neighbours'
///   range as [`LlrSettings::clip`] does for Q-values; the terminal flag is the nearest
///   neighbour's. The k-d trees are rebuilt when the memory has grown by a quarter since the
///   last build (at least one sample), so rebuilding costs `O(n log n)` over `n` steps; samples
///   stored since the last build are not yet neighbours.
/// - **linear** (`linear`): `[x'; r] ≈ W_u [z; 1]` with `z = (x − c)/h` the state scaled to
///   `[−1, 1]^D` (`c`, `h` the box's centre and half-widths), the least-squares fit to every
///   sample of `u`. The triangular factor `R` of the design and `Qᵀ Y` are updated by Givens
///   rotations per sample (the square-root form of recursive least squares: no normal
///   equations, no inverse), and `W_u` is re-solved from them after each sample of `u` with the
///   pivoted QR of LLR's local fits (`PivotedQr`). With fewer samples than `D + 1` or a
///   rank-deficient design it predicts the mean outcome of `u`'s samples. A linear model has no
///   notion of events: its transitions never terminate (on systems with terminal states, use
///   `llr`).
///
/// Predictions allocate nothing once the buffers have grown. A state coordinate that wraps
/// (the pendulum's angle) is regressed as a plain coordinate: near the wrap, neighbours on
/// both sides are averaged.
#[derive(Debug, Clone)]
pub struct TransitionModel {
    low: Vec<f64>,
    high: Vec<f64>,
    actions: usize,
    /// The stored states and actions.
    inputs: StateActions,
    /// `[x'; r]` of each stored sample, row-major (`D + 1` values each).
    outcomes: Vec<f64>,
    terminated: Vec<bool>,
    regression: Regression,
}

impl TransitionModel {
    /// An empty model of `kind` over the state box `[low, high]` with `actions` discrete
    /// actions; `neighbours` is K of the `llr` model.
    pub fn new(
        kind: LearnedModel,
        neighbours: usize,
        low: &[f64],
        high: &[f64],
        actions: usize,
    ) -> Result<Self> {
        if low.is_empty() || low.len() != high.len() {
            return Err(Error::setting(
                "state box",
                format!("{} lower and {} upper bounds", low.len(), high.len()),
                "one finite lower and upper bound per state dimension",
            ));
        }
        if let Some(d) = (0..low.len())
            .find(|&d| !(low[d].is_finite() && high[d].is_finite() && high[d] > low[d]))
        {
            return Err(Error::setting(
                "state box",
                format!("[{}, {}] in dimension {d}", low[d], high[d]),
                "finite bounds with low < high (the model scales states to the box)",
            ));
        }
        let dimension = low.len();
        let regression = match kind {
            LearnedModel::Llr => {
                let weights = low.iter().zip(high).map(|(l, h)| 2.0 / (h - l)).collect();
                Regression::Llr {
                    llr: Box::new(Llr::new(LlrSettings::new(neighbours, weights, actions))?),
                    fitted: 0,
                    zeros: Vec::new(),
                    scratch: LlrScratch::default(),
                    weights: Vec::new(),
                }
            }
            LearnedModel::Linear => {
                crate::validate::at_least("actions", actions, 1)?;
                Regression::Linear {
                    models: vec![LinearOutcomes::new(dimension + 1, dimension + 1); actions],
                    qr: PivotedQr::default(),
                    row: vec![0.0; dimension + 1],
                    outcome: vec![0.0; dimension + 1],
                }
            }
        };
        Ok(TransitionModel {
            low: low.to_vec(),
            high: high.to_vec(),
            actions,
            inputs: StateActions {
                dimension,
                ..StateActions::default()
            },
            outcomes: Vec::new(),
            terminated: Vec::new(),
            regression,
        })
    }

    /// State dimension `D`.
    pub fn dimension(&self) -> usize {
        self.low.len()
    }

    /// Number of stored samples.
    pub fn len(&self) -> usize {
        self.inputs.len()
    }

    /// Whether no sample is stored.
    pub fn is_empty(&self) -> bool {
        self.inputs.is_empty()
    }

    /// The state of stored sample `i`.
    pub fn state(&self, i: usize) -> &[f64] {
        self.inputs.state(i)
    }

    /// The action of stored sample `i`.
    pub fn action(&self, i: usize) -> usize {
        self.inputs.actions[i]
    }

    /// Stores a real transition and updates the regression. Transitions with non-finite
    /// numbers or an action out of range are not stored.
    pub fn record(&mut self, x: &[f64], u: usize, next: &[f64], reward: f64, terminated: bool) {
        let finite = x.iter().chain(next).all(|v| v.is_finite()) && reward.is_finite();
        if !finite || u >= self.actions || x.len() != self.dimension() || next.len() != x.len() {
            return;
        }
        self.inputs.states.extend_from_slice(x);
        self.inputs.actions.push(u);
        self.outcomes.extend_from_slice(next);
        self.outcomes.push(reward);
        self.terminated.push(terminated);
        let n = self.inputs.len();
        match &mut self.regression {
            Regression::Llr {
                llr, fitted, zeros, ..
            } => {
                if n - *fitted >= (*fitted / 4).max(1) {
                    zeros.resize(n, 0.0);
                    // The stored states are finite and the actions in range: the fit succeeds.
                    if llr.fit(&self.inputs, zeros).is_ok() {
                        *fitted = n;
                    }
                }
            }
            Regression::Linear {
                models,
                qr,
                row,
                outcome,
            } => {
                scale(&self.low, &self.high, x, row);
                outcome[..next.len()].copy_from_slice(next);
                outcome[next.len()] = reward;
                models[u].add(row, outcome);
                models[u].solve(qr);
            }
        }
    }

    /// The predicted outcome of `(x, u)`: the next state into `next` (clipped to the state
    /// box), and the reward, whether the next state is terminal and how the prediction was
    /// made; `None` when the model holds no sample of `u` (for `llr`: none in its last build of
    /// the k-d trees).
    pub fn predict(
        &mut self,
        x: &[f64],
        u: usize,
        next: &mut [f64],
    ) -> Option<(f64, bool, Prediction)> {
        let d = self.dimension();
        debug_assert!(x.len() == d && next.len() == d);
        let (reward, terminated, how) = match &mut self.regression {
            Regression::Llr {
                llr,
                scratch,
                weights,
                ..
            } => {
                let fit = llr.query_weights(x, u, scratch, weights);
                let how = match fit {
                    LocalFit::NoSamples => return None,
                    LocalFit::Affine => Prediction::Affine,
                    LocalFit::Mean => Prediction::Mean,
                };
                let clip = llr.settings().clip;
                let outcome = |i: u32, output: usize| self.outcomes[i as usize * (d + 1) + output];
                let value = |output: usize| {
                    let sum: f64 = weights.iter().map(|&(i, w)| w * outcome(i, output)).sum();
                    if !clip {
                        return sum;
                    }
                    let (low, high) = weights.iter().fold(
                        (f64::INFINITY, f64::NEG_INFINITY),
                        |(low, high), &(i, _)| {
                            let v = outcome(i, output);
                            (low.min(v), high.max(v))
                        },
                    );
                    sum.clamp(low, high)
                };
                for (output, n) in next.iter_mut().enumerate() {
                    *n = value(output);
                }
                let reward = value(d);
                // The neighbours come nearest first.
                (reward, self.terminated[weights[0].0 as usize], how)
            }
            Regression::Linear { models, row, .. } => {
                let model = models.get(u)?;
                if model.count == 0 {
                    return None;
                }
                let o = d + 1;
                let (reward, how) = if model.affine {
                    scale(&self.low, &self.high, x, row);
                    let row = &*row;
                    let value = |output: usize| -> f64 {
                        (0..o)
                            .map(|i| row[i] * model.coefficients[i * o + output])
                            .sum()
                    };
                    for (output, n) in next.iter_mut().enumerate() {
                        *n = value(output);
                    }
                    (value(d), Prediction::Affine)
                } else {
                    let count = model.count as f64;
                    for (n, s) in next.iter_mut().zip(&model.sums) {
                        *n = s / count;
                    }
                    (model.sums[d] / count, Prediction::Mean)
                };
                (reward, false, how)
            }
        };
        for ((n, l), h) in next.iter_mut().zip(&self.low).zip(&self.high) {
            *n = n.clamp(*l, *h);
        }
        Some((reward, terminated, how))
    }
}

/// `[z; 1]` with `z = (x − c)/h` the state scaled to `[−1, 1]^D` into `row`.
fn scale(low: &[f64], high: &[f64], x: &[f64], row: &mut [f64]) {
    for (((z, x), l), h) in row.iter_mut().zip(x).zip(low).zip(high) {
        let half = 0.5 * (h - l);
        *z = (x - (l + half)) / half;
    }
    row[x.len()] = 1.0;
}
