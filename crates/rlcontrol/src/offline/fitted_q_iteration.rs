//! Fitted Q-iteration (Alg. 8.2, model-free, batch): with samples `(x_i, u_i, r_i, x'_i)`,
//! targets `q_i = r_i + γ max_u' Q̂_ℓ(x'_i, u')` (0 bootstrap at a terminal `x'_i`), then
//! `Q̂_{ℓ+1}` is the regressor fitted to `(x_i, u_i) ↦ q_i`. Stops when
//! `max_i |q_i^{ℓ+1} − q_i^ℓ| ≤ ε`; when the targets instead come back within `ε` of those of
//! an earlier iteration, the iterates cycle between nearby solutions and the run stops as
//! oscillating, with the period and the amplitude (the largest change between consecutive
//! iterations of the cycle). Targets beyond `10 (max |r| + 1)/(1−γ)` (far above every true
//! Q-value) stop the run as diverged, keeping the last iterate within the bound. Each fit but
//! the last also gives `Q̂_{ℓ+1}(x'_i, u)` ([`QRegressor::fit_and_evaluate`]), from which the
//! next targets follow: extra-trees route the next states down their trees as they grow.
//!
//! For a regressor linear in its targets (local linear regression), the smoother weights of
//! every `(x'_i, u')` are computed once after the first fit and each iteration is
//! `q_i ← r_i + γ max_u' Σ_k w_k q_{i_k}` — `K·|U|` multiply-adds per sample (each sum clipped
//! to the range of its `q_{i_k}` when the regressor clips, as LLR does by default); the memory
//! keeps the samples and only its values change (the LLR variant of Alg. 8.2). The iterates
//! are those of the generic loop up to rounding.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::batch::{
    Batch, NextValue, Tracker, diverged, divergence_bound, sample_targets, targets_from_values,
};
use crate::approx::QRegressor;
use crate::error::Result;
use crate::numeric::max;
use crate::observe::{Iteration, Observer};
use crate::solver::{Solver, Termination};
use crate::validate::{self, Settings};

/// Settings of fitted Q-iteration (Alg. 8.2): `q_i = r_i + γ max_u' Q̂_ℓ(x'_i, u')`, then
/// `Q̂_{ℓ+1}` fitted to `(x_i, u_i) ↦ q_i`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct FittedQIteration {
    /// `ε` (≥ 0) on the change of the targets.
    pub tolerance: f64,
    /// Iteration limit (≥ 1).
    pub max_iterations: usize,
    /// How many earlier iterations are compared to detect a limit cycle (0: none).
    pub oscillation_window: usize,
    /// With a regressor linear in its targets (LLR), iterate on precomputed smoother weights,
    /// `q_i ← r_i + γ max_u' Σ_k w_k q_{i_k}` (each sum clipped to the range of its `q_{i_k}`
    /// with LLR's safeguard), instead of refitting: the same iterates up to rounding, much
    /// faster.
    pub smoother_shortcut: bool,
}

impl Default for FittedQIteration {
    fn default() -> Self {
        FittedQIteration {
            tolerance: 1e-3,
            max_iterations: 500,
            oscillation_window: 10,
            smoother_shortcut: true,
        }
    }
}

impl Settings for FittedQIteration {
    fn check(&self) -> Result<()> {
        validate::tolerance("tolerance", self.tolerance)?;
        validate::at_least("max_iterations", self.max_iterations, 1)?;
        Ok(())
    }
}

/// What fitted Q-iteration returns.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[non_exhaustive]
pub struct FittedQResult<R> {
    /// The last fitted approximator.
    pub q: R,
    /// Iterations performed (fits).
    pub iterations: usize,
    /// `max_i |q_i^{ℓ} − q_i^{ℓ−1}|` per iteration.
    pub residuals: Vec<f64>,
    /// Converged, oscillating (with period and amplitude), diverged, iteration limit or
    /// stopped by the observer.
    pub termination: Termination,
}

impl<R: QRegressor + Clone> Solver<Batch<'_, R>> for FittedQIteration {
    type Output = FittedQResult<R>;

    /// Runs fitted Q-iteration from `Q̂_0` = the problem's approximator (usually 0), reporting
    /// the residual of every iteration.
    fn solve_observed(
        &self,
        problem: &Batch<'_, R>,
        observer: &mut dyn Observer,
    ) -> Result<FittedQResult<R>> {
        let settings = self.checked()?;
        let regressor = problem.approximator.clone();
        problem.check(regressor.num_actions())?;
        if settings.smoother_shortcut && regressor.is_linear_smoother() {
            return smoother(&settings, regressor, problem, observer);
        }
        let samples = problem.samples;
        let mut regressor = regressor;
        let inputs = problem.inputs();
        let n = samples.len();
        let mut tracker = Tracker::new(settings.oscillation_window, n, settings.tolerance);
        let mut current = vec![0.0; n];
        let mut residuals = Vec::new();
        let mut termination = Termination::IterationLimit;
        let bound = divergence_bound(samples.rewards, problem.gamma);
        // Q̂_ℓ(x'_i, u) of the last fit, from which the next targets follow (the first targets
        // come from Q̂_0; a fit but the last also evaluates the next states).
        let actions = regressor.num_actions();
        let mut next_values: Option<Vec<f64>> = None;
        while residuals.len() < settings.max_iterations {
            match &next_values {
                Some(values) => targets_from_values(
                    values,
                    actions,
                    problem.gamma,
                    samples,
                    NextValue::Greedy,
                    &mut current,
                ),
                None => sample_targets(
                    &regressor,
                    problem.gamma,
                    samples,
                    NextValue::Greedy,
                    &mut current,
                ),
            }
            if diverged(&current, bound) {
                termination = Termination::Diverged;
                break;
            }
            if residuals.len() + 1 < settings.max_iterations {
                let values = next_values.get_or_insert_with(|| vec![0.0; n * actions]);
                regressor.fit_and_evaluate(&inputs, &current, samples.next_states, values)?;
            } else {
                regressor.fit(&inputs, &current)?;
            }
            let verdict = tracker.push(&current);
            residuals.push(verdict.residual);
            let flow = observer.on_iteration(&Iteration::new(
                residuals.len(),
                &[("residual", verdict.residual)],
            ));
            if let Some(ending) = verdict.ending {
                termination = ending;
                break;
            }
            if flow.is_break() {
                termination = Termination::Stopped;
                break;
            }
        }
        Ok(FittedQResult {
            q: regressor,
            iterations: residuals.len(),
            residuals,
            termination,
        })
    }
}

/// Fitted Q-iteration on the smoother weights of a regressor linear in its targets.
fn smoother<R: QRegressor>(
    settings: &FittedQIteration,
    mut regressor: R,
    problem: &Batch<'_, R>,
    observer: &mut dyn Observer,
) -> Result<FittedQResult<R>> {
    let (samples, gamma) = (problem.samples, problem.gamma);
    let actions = regressor.num_actions();
    let inputs = problem.inputs();
    let n = samples.len();
    // Q̂_0 = 0: the first targets are the rewards.
    let mut current = samples.rewards.to_vec();
    regressor.fit(&inputs, &current)?;
    let mut tracker = Tracker::new(settings.oscillation_window, n, settings.tolerance);
    let first = tracker.push(&current);
    let mut residuals = vec![first.residual];
    let mut termination = match first.ending {
        Some(Termination::Converged) => Termination::Converged,
        _ => Termination::IterationLimit,
    };
    let quantities = [("residual", first.residual)];
    let record = Iteration::new(1, &quantities);
    if observer.on_iteration(&record).is_break() && !termination.is_converged() {
        termination = Termination::Stopped;
    }
    // Smoother weights of every (x'_i, u'), one list per (i, u').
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
    let clip = regressor.clips_to_neighbours();
    let bound = divergence_bound(samples.rewards, gamma);
    while termination == Termination::IterationLimit && residuals.len() < settings.max_iterations {
        let previous = &current;
        next.par_iter_mut()
            .enumerate()
            .for_each_init(Vec::new, |values, (i, slot)| {
                *slot = if samples.terminal[i] {
                    samples.rewards[i]
                } else {
                    values.clear();
                    values.extend((0..actions).map(|u| {
                        let list = &weights[i * actions + u];
                        let sum = list
                            .iter()
                            .map(|&(k, w)| w * previous[k as usize])
                            .sum::<f64>();
                        if clip && !list.is_empty() {
                            let (low, high) = list.iter().fold(
                                (f64::INFINITY, f64::NEG_INFINITY),
                                |(low, high), &(k, _)| {
                                    let q = previous[k as usize];
                                    (low.min(q), high.max(q))
                                },
                            );
                            sum.clamp(low, high)
                        } else {
                            sum
                        }
                    }));
                    samples.rewards[i] + gamma * max(values)
                };
            });
        if diverged(&next, bound) {
            termination = Termination::Diverged;
            break;
        }
        std::mem::swap(&mut current, &mut next);
        let verdict = tracker.push(&current);
        residuals.push(verdict.residual);
        let flow = observer.on_iteration(&Iteration::new(
            residuals.len(),
            &[("residual", verdict.residual)],
        ));
        if let Some(ending) = verdict.ending {
            termination = ending;
        } else if flow.is_break() {
            termination = Termination::Stopped;
        }
    }
    regressor.fit(&inputs, &current)?;
    Ok(FittedQResult {
        q: regressor,
        iterations: residuals.len(),
        residuals,
        termination,
    })
}
