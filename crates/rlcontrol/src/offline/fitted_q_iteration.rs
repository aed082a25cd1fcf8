//! Fitted Q-iteration (Alg. 8.2, model-free, batch): with samples `(x_i, u_i, r_i, x'_i)`,
//! targets `q_i = r_i + γ max_u' Q̂_ℓ(x'_i, u')` (0 bootstrap at a terminal `x'_i`), then
//! `Q̂_{ℓ+1}` is the regressor fitted to `(x_i, u_i) ↦ q_i`. Stops when
//! `max_i |q_i^{ℓ+1} − q_i^ℓ| ≤ ε`; when the targets instead come back within `ε` of those of
//! an earlier iteration, the iterates cycle between nearby solutions and the run stops as
//! oscillating, with the period and the amplitude (the largest change between consecutive
//! iterations of the cycle). Targets beyond `10 (max |r| + 1)/(1−γ)` (far above every true
//! Q-value) stop the run as diverged, keeping the last iterate within the bound.

use rayon::prelude::*;

use super::Samples;
use crate::approx::{LinearSmoother, QApproximator, QRegressor, StateActions};
use crate::dp::Termination;
use crate::error::{Error, Result};

/// Settings of fitted Q-iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FittedQIteration {
    /// `ε` on the change of the targets.
    pub tolerance: f64,
    /// Iteration limit.
    pub max_iterations: usize,
    /// How many earlier iterations are compared to detect a limit cycle (0: none).
    pub oscillation_window: usize,
}

impl Default for FittedQIteration {
    fn default() -> Self {
        FittedQIteration {
            tolerance: 1e-3,
            max_iterations: 500,
            oscillation_window: 10,
        }
    }
}

/// What fitted Q-iteration returns.
#[derive(Debug, Clone, PartialEq)]
pub struct FittedQResult<R> {
    /// The last fitted approximator.
    pub q: R,
    /// Iterations performed (fits).
    pub iterations: usize,
    /// `max_i |q_i^{ℓ} − q_i^{ℓ−1}|` per iteration.
    pub residuals: Vec<f64>,
    /// Converged, oscillating, diverged or iteration limit.
    pub termination: Termination,
    /// The period of the limit cycle, when oscillating.
    pub period: Option<usize>,
    /// The amplitude of the limit cycle (largest change between consecutive iterations in it).
    pub amplitude: Option<f64>,
}

/// `r_i + γ max_u' Q̂(x'_i, u')` (0 bootstrap at terminal states), in parallel over samples.
pub(crate) fn targets<R: QApproximator>(q: &R, gamma: f64, samples: &Samples, out: &mut [f64]) {
    let actions = q.num_actions();
    out.par_iter_mut().enumerate().for_each_init(
        || (R::Scratch::default(), vec![0.0; actions]),
        |(scratch, values), (i, slot)| {
            *slot = if samples.terminal[i] {
                samples.rewards[i]
            } else {
                q.q_values(samples.next_state(i), scratch, values);
                let best = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                samples.rewards[i] + gamma * best
            };
        },
    );
}

impl FittedQIteration {
    fn check(&self, gamma: f64) -> Result<()> {
        if !(self.tolerance.is_finite() && self.tolerance >= 0.0) {
            return Err(Error::setting(
                "tolerance",
                self.tolerance,
                "a finite number ≥ 0",
            ));
        }
        if self.max_iterations == 0 {
            return Err(Error::setting("max_iterations", 0, "at least 1"));
        }
        if !(gamma.is_finite() && (0.0..1.0).contains(&gamma)) {
            return Err(Error::setting("gamma", gamma, "a number in [0, 1)"));
        }
        Ok(())
    }

    /// Runs fitted Q-iteration from `Q̂_0 = regressor` (usually 0) on `samples`.
    pub fn solve<R: QRegressor>(
        &self,
        mut regressor: R,
        gamma: f64,
        samples: &Samples,
    ) -> Result<FittedQResult<R>> {
        self.check(gamma)?;
        samples.check(regressor.num_actions())?;
        let inputs = StateActions {
            dimension: samples.dimension,
            states: samples.states.clone(),
            actions: samples.actions.clone(),
        };
        let n = samples.len();
        let mut history = Tracker::new(self.oscillation_window, n);
        let mut current = vec![0.0; n];
        let mut result_residuals = Vec::new();
        let (mut termination, mut period, mut amplitude) =
            (Termination::IterationLimit, None, None);
        let bound = divergence_bound(samples, gamma);
        while result_residuals.len() < self.max_iterations {
            targets(&regressor, gamma, samples, &mut current);
            if diverged(&current, bound) {
                termination = Termination::Diverged;
                break;
            }
            regressor.fit(&inputs, &current)?;
            let verdict = history.push(&current, self.tolerance);
            result_residuals.push(verdict.residual);
            if verdict.residual <= self.tolerance {
                termination = Termination::Converged;
                break;
            }
            if let Some((p, a)) = verdict.cycle {
                termination = Termination::Oscillating;
                period = Some(p);
                amplitude = Some(a);
                break;
            }
        }
        Ok(FittedQResult {
            q: regressor,
            iterations: result_residuals.len(),
            residuals: result_residuals,
            termination,
            period,
            amplitude,
        })
    }
}

impl FittedQIteration {
    /// Fitted Q-iteration for a [`LinearSmoother`] (local linear regression): the same
    /// iterates as [`FittedQIteration::solve`] up to rounding, but after the first fit the
    /// smoother weights of every `(x'_i, u')` are computed once, and each iteration is
    /// `q_i ← r_i + γ max_u' Σ_k w_k q_{i_k}` — `K·|U|` multiply-adds per sample. The memory
    /// keeps the samples; only its values change (the LLR variant of Alg. 8.2).
    pub fn solve_smoother<R: LinearSmoother>(
        &self,
        mut regressor: R,
        gamma: f64,
        samples: &Samples,
    ) -> Result<FittedQResult<R>> {
        self.check(gamma)?;
        let actions = regressor.num_actions();
        samples.check(actions)?;
        let inputs = StateActions {
            dimension: samples.dimension,
            states: samples.states.clone(),
            actions: samples.actions.clone(),
        };
        let n = samples.len();
        // Q̂_0 = 0: the first targets are the rewards.
        let mut current = samples.rewards.clone();
        regressor.fit(&inputs, &current)?;
        let mut tracker = Tracker::new(self.oscillation_window, n);
        let mut residuals = vec![tracker.push(&current, self.tolerance).residual];
        // Smoother weights of every (x'_i, u'), flattened: offsets per (i, u').
        let weights: Vec<Vec<(u32, f64)>> = (0..n * actions)
            .into_par_iter()
            .map_init(
                || (R::Scratch::default(), Vec::new()),
                |(scratch, out), pair| {
                    let (i, u) = (pair / actions, pair % actions);
                    if samples.terminal[i] {
                        return Vec::new();
                    }
                    regressor.smoother_weights(samples.next_state(i), u, scratch, out);
                    out.clone()
                },
            )
            .collect();
        let mut next = vec![0.0; n];
        let bound = divergence_bound(samples, gamma);
        let (mut termination, mut period, mut amplitude) =
            (Termination::IterationLimit, None, None);
        if residuals[0] <= self.tolerance {
            termination = Termination::Converged;
        }
        while termination == Termination::IterationLimit && residuals.len() < self.max_iterations {
            let previous = &current;
            next.par_iter_mut().enumerate().for_each(|(i, slot)| {
                *slot = if samples.terminal[i] {
                    samples.rewards[i]
                } else {
                    let best = (0..actions)
                        .map(|u| {
                            weights[i * actions + u]
                                .iter()
                                .map(|&(k, w)| w * previous[k as usize])
                                .sum::<f64>()
                        })
                        .fold(f64::NEG_INFINITY, f64::max);
                    samples.rewards[i] + gamma * best
                };
            });
            if diverged(&next, bound) {
                termination = Termination::Diverged;
                break;
            }
            std::mem::swap(&mut current, &mut next);
            let verdict = tracker.push(&current, self.tolerance);
            residuals.push(verdict.residual);
            if verdict.residual <= self.tolerance {
                termination = Termination::Converged;
            } else if let Some((p, a)) = verdict.cycle {
                termination = Termination::Oscillating;
                period = Some(p);
                amplitude = Some(a);
            }
        }
        regressor.fit(&inputs, &current)?;
        Ok(FittedQResult {
            q: regressor,
            iterations: residuals.len(),
            residuals,
            termination,
            period,
            amplitude,
        })
    }
}

/// `10 (max |r| + 1) / (1 − γ)`, well above `max |r| / (1 − γ)`, which bounds every true
/// Q-value: iterates beyond it are diverging (an approximator that extrapolates can amplify
/// the targets).
fn divergence_bound(samples: &Samples, gamma: f64) -> f64 {
    let largest = samples.rewards.iter().fold(0.0f64, |m, r| m.max(r.abs()));
    10.0 * (largest + 1.0) / (1.0 - gamma)
}

fn diverged(values: &[f64], bound: f64) -> bool {
    values.iter().any(|v| v.is_nan() || v.abs() > bound)
}

/// The outcome of comparing a new iterate with the earlier ones.
pub(crate) struct Verdict {
    /// Distance to the previous iterate (∞ for the first, against 0 → its max norm).
    pub(crate) residual: f64,
    /// `(period, amplitude)` when the iterate is within tolerance of an earlier one.
    pub(crate) cycle: Option<(usize, f64)>,
}

/// The last few iterates (targets or parameters), to detect convergence and limit cycles.
pub(crate) struct Tracker {
    window: usize,
    past: std::collections::VecDeque<Vec<f64>>,
    steps: std::collections::VecDeque<f64>,
    size: usize,
}

impl Tracker {
    pub(crate) fn new(window: usize, size: usize) -> Self {
        Tracker {
            window,
            past: std::collections::VecDeque::new(),
            steps: std::collections::VecDeque::new(),
            size,
        }
    }

    pub(crate) fn push(&mut self, iterate: &[f64], tolerance: f64) -> Verdict {
        let zero;
        let previous = match self.past.back() {
            Some(p) => p.as_slice(),
            None => {
                zero = vec![0.0; self.size];
                zero.as_slice()
            }
        };
        let residual = distance(iterate, previous);
        // Earlier iterates, most recent first, skipping the previous one.
        let cycle = self
            .past
            .iter()
            .rev()
            .skip(1)
            .position(|old| distance(old, iterate) <= tolerance)
            .map(|back| {
                let period = back + 2;
                let amplitude = self
                    .steps
                    .iter()
                    .rev()
                    .take(period - 1)
                    .fold(residual, |m, &s| m.max(s));
                (period, amplitude)
            });
        self.past.push_back(iterate.to_vec());
        self.steps.push_back(residual);
        while self.past.len() > self.window.max(1) {
            self.past.pop_front();
            self.steps.pop_front();
        }
        Verdict { residual, cycle }
    }
}

fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .fold(0.0, |m, (x, y)| f64::max(m, (x - y).abs()))
}
