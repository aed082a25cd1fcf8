//! Approximate policy iteration with fitted policy evaluation (Alg. 8.3).
//!
//! Policy evaluation in the fitted style: with samples `(x_i, u_i, r_i, x'_i)` and the policy
//! `h`, repeat `q_i = r_i + γ Q̂(x'_i, h(x'_i))` (0 bootstrap at a terminal `x'_i`) and refit
//! `Q̂` to `(x_i, u_i) ↦ q_i` until `max_i |Δq_i| ≤ ε`. Policy improvement is greedy on
//! demand: `h_{k+1}(x) = argmax_u Q̂_k(x, u)`, evaluated only where it is needed, at the
//! samples' next states. The outer loop stops when the greedy actions at the next states stop
//! changing, or when they come back to an earlier set of actions (an oscillation).

use rayon::prelude::*;

use super::Samples;
use crate::approx::{QRegressor, StateActions};
use crate::dp::Termination;
use crate::error::{Error, Result};
use crate::tabular::first_argmax;

/// Settings of approximate policy iteration with fitted policy evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ApproximatePolicyIteration {
    /// `ε` of each fitted policy evaluation.
    pub tolerance: f64,
    /// Fitted sweeps per evaluation, at most.
    pub max_sweeps: usize,
    /// Policy improvements, at most.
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

/// What approximate policy iteration returns.
#[derive(Debug, Clone, PartialEq)]
pub struct ApproximatePolicyIterationResult<R> {
    /// `Q̂` of the last evaluated policy.
    pub q: R,
    /// Policies evaluated.
    pub iterations: usize,
    /// Fitted sweeps of each evaluation.
    pub evaluation_sweeps: Vec<usize>,
    /// Samples whose greedy next action changed after each evaluation.
    pub policy_changes: Vec<usize>,
    /// Converged (policy stable), oscillating or iteration limit.
    pub termination: Termination,
    /// The period of the policy cycle, when oscillating.
    pub period: Option<usize>,
}

/// Fitted policy evaluation of the policy giving `next_actions[i] = h(x'_i)`: sweeps
/// `q_i = r_i + γ Q̂(x'_i, h(x'_i))` and refits until the targets change by at most
/// `tolerance`. Returns the number of sweeps and whether it converged.
pub fn fitted_policy_evaluation<R: QRegressor>(
    regressor: &mut R,
    next_actions: &[usize],
    gamma: f64,
    samples: &Samples,
    tolerance: f64,
    max_sweeps: usize,
) -> Result<(usize, bool)> {
    let inputs = StateActions {
        dimension: samples.dimension,
        states: samples.states.clone(),
        actions: samples.actions.clone(),
    };
    let actions = regressor.num_actions();
    let mut previous = vec![0.0; samples.len()];
    let mut current = vec![0.0; samples.len()];
    for sweep in 1..=max_sweeps {
        let q = &*regressor;
        current.par_iter_mut().enumerate().for_each_init(
            || (R::Scratch::default(), vec![0.0; actions]),
            |(scratch, values), (i, slot)| {
                *slot = if samples.terminal[i] {
                    samples.rewards[i]
                } else {
                    q.q_values(samples.next_state(i), scratch, values);
                    samples.rewards[i] + gamma * values[next_actions[i]]
                };
            },
        );
        if current.iter().any(|v| !v.is_finite()) {
            return Err(Error::Unsupported(
                "fitted policy evaluation diverged".into(),
            ));
        }
        regressor.fit(&inputs, &current)?;
        let change = current
            .iter()
            .zip(&previous)
            .fold(0.0, |m, (a, b)| f64::max(m, (a - b).abs()));
        if change <= tolerance {
            return Ok((sweep, true));
        }
        std::mem::swap(&mut previous, &mut current);
    }
    Ok((max_sweeps, false))
}

impl ApproximatePolicyIteration {
    /// Runs approximate policy iteration from `h_0 ≡ initial_action` with `regressor`.
    pub fn solve<R: QRegressor>(
        &self,
        mut regressor: R,
        gamma: f64,
        samples: &Samples,
    ) -> Result<ApproximatePolicyIterationResult<R>> {
        let actions = regressor.num_actions();
        samples.check(actions)?;
        if self.initial_action >= actions {
            return Err(Error::setting(
                "initial_action",
                self.initial_action,
                "an action index",
            ));
        }
        if self.max_iterations == 0 || self.max_sweeps == 0 {
            return Err(Error::setting("max_iterations", 0, "at least 1"));
        }
        if !(self.tolerance.is_finite() && self.tolerance >= 0.0) {
            return Err(Error::setting(
                "tolerance",
                self.tolerance,
                "a finite number ≥ 0",
            ));
        }
        let n = samples.len();
        let mut next_actions = vec![self.initial_action; n];
        let mut history: Vec<Vec<usize>> = Vec::new();
        let mut result = ApproximatePolicyIterationResult {
            q: (),
            iterations: 0,
            evaluation_sweeps: Vec::new(),
            policy_changes: Vec::new(),
            termination: Termination::IterationLimit,
            period: None,
        };
        while result.iterations < self.max_iterations {
            let (sweeps, _) = fitted_policy_evaluation(
                &mut regressor,
                &next_actions,
                gamma,
                samples,
                self.tolerance,
                self.max_sweeps,
            )?;
            result.iterations += 1;
            result.evaluation_sweeps.push(sweeps);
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
            history.push(std::mem::replace(&mut next_actions, improved));
            if changes == 0 {
                result.termination = Termination::Converged;
                break;
            }
            if let Some(back) = history
                .iter()
                .rev()
                .skip(1)
                .position(|old| *old == next_actions)
            {
                result.termination = Termination::Oscillating;
                result.period = Some(back + 2);
                break;
            }
        }
        Ok(ApproximatePolicyIterationResult {
            q: regressor,
            iterations: result.iterations,
            evaluation_sweeps: result.evaluation_sweeps,
            policy_changes: result.policy_changes,
            termination: result.termination,
            period: result.period,
        })
    }
}
