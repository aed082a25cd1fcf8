//! Approximate policy iteration with fitted policy evaluation (Alg. 8.3).
//!
//! Policy evaluation in the fitted style: with samples `(x_i, u_i, r_i, x'_i)` and the policy
//! `h`, repeat `q_i = r_i + γ Q̂(x'_i, h(x'_i))` (0 bootstrap at a terminal `x'_i`) and refit
//! `Q̂` to `(x_i, u_i) ↦ q_i` until `max_i |Δq_i| ≤ ε`. Policy improvement is greedy on
//! demand: `h_{k+1}(x) = argmax_u Q̂_k(x, u)`, evaluated only where it is needed, at the
//! samples' next states. The outer loop stops when the greedy actions at the next states stop
//! changing, or when they come back to an earlier set of actions (an oscillation).

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::batch::{Batch, NextValue, Tracker, diverged, divergence_bound, sample_targets};
use crate::approx::QRegressor;
use crate::error::Result;
use crate::numeric::first_argmax;
use crate::observe::{Iteration, Observer};
use crate::solver::{Solver, Termination};
use crate::validate::{self, Settings};

/// Settings of fitted policy evaluation: `q_i = r_i + γ Q̂(x'_i, h(x'_i))`, then `Q̂` fitted to
/// `(x_i, u_i) ↦ q_i`, until the targets change by at most `tolerance`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct FittedPolicyEvaluation {
    /// `ε` (≥ 0) on the change of the targets.
    pub tolerance: f64,
    /// Fitted sweeps, at most (≥ 1).
    pub max_sweeps: usize,
}

impl Default for FittedPolicyEvaluation {
    fn default() -> Self {
        FittedPolicyEvaluation {
            tolerance: 1e-3,
            max_sweeps: 500,
        }
    }
}

impl Settings for FittedPolicyEvaluation {
    fn check(&self) -> Result<()> {
        validate::tolerance("tolerance", self.tolerance)?;
        validate::at_least("max_sweeps", self.max_sweeps, 1)?;
        Ok(())
    }
}

/// The problem of fitted policy evaluation: a batch and the evaluated policy at the samples'
/// next states, `next_actions[i] = h(x'_i)`.
#[derive(Debug, Clone)]
pub struct BatchPolicy<'a, R> {
    /// The samples, discount and regressor.
    pub batch: Batch<'a, R>,
    /// `h(x'_i)` for every sample.
    pub next_actions: &'a [usize],
}

/// What fitted policy evaluation returns.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[non_exhaustive]
pub struct FittedEvaluationResult<R> {
    /// `Q̂^h`, the last fit.
    pub q: R,
    /// Fitted sweeps performed.
    pub sweeps: usize,
    /// `max_i |q_i^τ − q_i^{τ−1}|` per sweep.
    pub residuals: Vec<f64>,
    /// Converged, diverged, sweep limit, or stopped by the observer.
    pub termination: Termination,
}

impl<R: QRegressor + Clone> Solver<BatchPolicy<'_, R>> for FittedPolicyEvaluation {
    type Output = FittedEvaluationResult<R>;

    /// Evaluates the policy from the problem's regressor, reporting every sweep.
    fn solve_observed(
        &self,
        problem: &BatchPolicy<'_, R>,
        observer: &mut dyn Observer,
    ) -> Result<FittedEvaluationResult<R>> {
        let settings = self.checked()?;
        let batch = &problem.batch;
        let mut regressor = batch.approximator.clone();
        let actions = regressor.num_actions();
        batch.check(actions)?;
        if problem.next_actions.len() != batch.samples.len() {
            return Err(crate::Error::Shape(format!(
                "{} next actions for {} samples",
                problem.next_actions.len(),
                batch.samples.len()
            )));
        }
        if let Some(&u) = problem.next_actions.iter().find(|&&u| u >= actions) {
            validate::index("next action", u, actions, "action")?;
        }
        let inputs = batch.inputs();
        let next = NextValue::Policy(problem.next_actions);
        let (sweeps, residuals, termination) = evaluate_fitted(
            &settings,
            &mut regressor,
            batch,
            &inputs,
            next,
            &mut |sweep, residual| {
                observer.on_iteration(&Iteration::new(sweep, &[("residual", residual)]))
            },
        )?;
        Ok(FittedEvaluationResult {
            q: regressor,
            sweeps,
            residuals,
            termination,
        })
    }
}

/// The sweeps of fitted policy evaluation on checked settings and inputs; `report` sees every
/// sweep and may stop the evaluation.
fn evaluate_fitted<R: QRegressor>(
    settings: &FittedPolicyEvaluation,
    regressor: &mut R,
    batch: &Batch<'_, R>,
    inputs: &crate::approx::StateActions,
    next: NextValue<'_>,
    report: &mut dyn FnMut(usize, f64) -> std::ops::ControlFlow<()>,
) -> Result<(usize, Vec<f64>, Termination)> {
    let samples = batch.samples;
    let mut tracker = Tracker::new(0, samples.len(), settings.tolerance);
    let mut current = vec![0.0; samples.len()];
    let mut residuals = Vec::new();
    let bound = divergence_bound(samples.rewards, batch.gamma);
    while residuals.len() < settings.max_sweeps {
        sample_targets(&*regressor, batch.gamma, samples, next, &mut current);
        if diverged(&current, bound) {
            return Ok((residuals.len(), residuals, Termination::Diverged));
        }
        regressor.fit(inputs, &current)?;
        let verdict = tracker.push(&current);
        residuals.push(verdict.residual);
        let flow = report(residuals.len(), verdict.residual);
        if let Some(ending) = verdict.ending {
            return Ok((residuals.len(), residuals, ending));
        }
        if flow.is_break() {
            return Ok((residuals.len(), residuals, Termination::Stopped));
        }
    }
    Ok((residuals.len(), residuals, Termination::IterationLimit))
}

/// Settings of approximate policy iteration with fitted policy evaluation (Alg. 8.3):
/// evaluate `Q̂^{h_k}` by fitted policy evaluation, then `h_{k+1}(x) = argmax_u Q̂^{h_k}(x,u)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct ApproximatePolicyIteration {
    /// `ε` (≥ 0) of each fitted policy evaluation.
    pub tolerance: f64,
    /// Fitted sweeps per evaluation, at most (≥ 1).
    pub max_sweeps: usize,
    /// Policy improvements, at most (≥ 1).
    pub max_iterations: usize,
    /// The action of the constant initial policy `h_0`.
    pub initial_action: usize,
}

impl Default for ApproximatePolicyIteration {
    fn default() -> Self {
        ApproximatePolicyIteration {
            tolerance: 1e-3,
            max_sweeps: 500,
            max_iterations: 50,
            initial_action: 0,
        }
    }
}

impl Settings for ApproximatePolicyIteration {
    fn check(&self) -> Result<()> {
        self.evaluation().check()?;
        validate::at_least("max_iterations", self.max_iterations, 1)?;
        Ok(())
    }
}

impl ApproximatePolicyIteration {
    fn evaluation(&self) -> FittedPolicyEvaluation {
        FittedPolicyEvaluation {
            tolerance: self.tolerance,
            max_sweeps: self.max_sweeps,
        }
    }
}

/// What approximate policy iteration returns.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[non_exhaustive]
pub struct ApproximatePolicyIterationResult<R> {
    /// `Q̂` of the last evaluated policy.
    pub q: R,
    /// Policies evaluated.
    pub iterations: usize,
    /// Fitted sweeps of each evaluation.
    pub evaluation_sweeps: Vec<usize>,
    /// Samples whose greedy next action changed after each evaluation.
    pub policy_changes: Vec<usize>,
    /// Converged (policy stable), oscillating (a policy cycle), diverged (an evaluation
    /// diverged), iteration limit, or stopped by the observer.
    pub termination: Termination,
}

impl<R: QRegressor + Clone> Solver<Batch<'_, R>> for ApproximatePolicyIteration {
    type Output = ApproximatePolicyIterationResult<R>;

    /// Runs approximate policy iteration from `h_0 ≡ initial_action`, reporting every policy
    /// (with the number of changed next actions as the residual) and every fitted sweep (as an
    /// inner iteration).
    fn solve_observed(
        &self,
        problem: &Batch<'_, R>,
        observer: &mut dyn Observer,
    ) -> Result<ApproximatePolicyIterationResult<R>> {
        let settings = self.checked()?;
        let mut regressor = problem.approximator.clone();
        let actions = regressor.num_actions();
        problem.check(actions)?;
        validate::index("initial_action", settings.initial_action, actions, "action")?;
        let samples = problem.samples;
        let inputs = problem.inputs();
        let evaluation = settings.evaluation();
        let n = samples.len();
        let mut next_actions = vec![settings.initial_action; n];
        // Policies at the next states, compared exactly (tolerance 0) to detect a cycle.
        let mut policies = Tracker::new(settings.max_iterations + 1, n, 0.0);
        policies.start(&as_values(&next_actions));
        let mut result = ApproximatePolicyIterationResult {
            q: (),
            iterations: 0,
            evaluation_sweeps: Vec::new(),
            policy_changes: Vec::new(),
            termination: Termination::IterationLimit,
        };
        while result.iterations < settings.max_iterations {
            let (sweeps, _, ending) = evaluate_fitted(
                &evaluation,
                &mut regressor,
                problem,
                &inputs,
                NextValue::Policy(&next_actions),
                &mut |sweep, residual| {
                    observer.on_inner_iteration(&Iteration::new(sweep, &[("residual", residual)]))
                },
            )?;
            result.iterations += 1;
            result.evaluation_sweeps.push(sweeps);
            if matches!(ending, Termination::Diverged | Termination::Stopped) {
                result.termination = ending;
                break;
            }
            // Greedy improvement on demand, at the next states only.
            let q = &regressor;
            let improved: Vec<usize> = (0..n)
                .into_par_iter()
                .map_init(
                    || (R::Scratch::default(), vec![0.0; actions]),
                    |(scratch, values), i| {
                        q.q_values(samples.next_state(i), scratch, values);
                        first_argmax(values)
                    },
                )
                .collect();
            let changes = improved
                .iter()
                .zip(&next_actions)
                .filter(|(a, b)| a != b)
                .count();
            result.policy_changes.push(changes);
            next_actions = improved;
            let verdict = policies.push(&as_values(&next_actions));
            let flow = observer.on_iteration(&Iteration::new(
                result.iterations,
                &[("policy_changes", changes as f64)],
            ));
            if let Some(ending) = verdict.ending {
                result.termination = match ending {
                    // The amplitude of a policy cycle: the most next actions changed within it.
                    Termination::Oscillating { period, .. } => Termination::Oscillating {
                        period,
                        amplitude: result
                            .policy_changes
                            .iter()
                            .rev()
                            .take(period)
                            .fold(0.0, |m: f64, &c| m.max(c as f64)),
                    },
                    other => other,
                };
                break;
            }
            if flow.is_break() {
                result.termination = Termination::Stopped;
                break;
            }
        }
        Ok(ApproximatePolicyIterationResult {
            q: regressor,
            iterations: result.iterations,
            evaluation_sweeps: result.evaluation_sweeps,
            policy_changes: result.policy_changes,
            termination: result.termination,
        })
    }
}

fn as_values(actions: &[usize]) -> Vec<f64> {
    actions.iter().map(|&u| u as f64).collect()
}
