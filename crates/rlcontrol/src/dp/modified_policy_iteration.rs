//! Modified policy iteration (Puterman and Shin 1978; Puterman 1994, §6.5), as MDPToolbox's
//! `PolicyIterationModified` runs it.
//!
//! From `V_0 = (min_{x,u} r̄(x,u)) / (1−γ)` (0 when `γ = 1`), each iteration improves and then
//! partially evaluates: `W(x) = max_u [r̄(x,u) + γ Σ_x' f̃(x,u,x') V(x')]` with `h(x)` its first
//! best action, `variation = span(W − V)`, `V ← W`; if the variation is at most the tolerance
//! the iteration stops, otherwise `h` is evaluated from `V` by at most `m` sweeps
//! `V ← r_h + γ P_h V`, stopping early once `‖V_new − V‖∞ ≤ ε_E`. With `m = 1` this is value
//! iteration (two Bellman steps per iteration); as `m → ∞` it is policy iteration with an
//! iterative evaluation warm-started from the improved values.
//!
//! The span rule guarantees the policy, not `V`: when `span(W − V) = 0`, `W = V + c` and the
//! greedy policy of `V` is optimal, while `V` may be off `V*` by about `c/(1−γ)` on every
//! state. With `γ = 1` on a model whose policies never terminate, `V` grows by the average
//! reward at every iteration and the span still goes to 0: the run converges with an
//! average-optimal policy and values that grow with the iterations.

use serde::{Deserialize, Serialize};

use super::bellman::{Backup, Sweeper, span};
use super::value_iteration::{check_values, values_for};
use crate::error::Result;
use crate::mdp::FiniteMdp;
use crate::observe::{Iteration, Observer};
use crate::solver::{Parallelism, Solver, Termination};
use crate::validate::{self, Settings};

/// Settings of modified policy iteration: `(h, W) = T V`, stop when `span(W − V) ≤ tolerance`,
/// else evaluate `h` from `W` by at most `evaluation_sweeps` sweeps.
///
/// ```
/// use rlcontrol::prelude::*;
/// let robot = rlcontrol::systems::cleaning_robot();
/// let result = ModifiedPolicyIteration::default().solve(&robot).unwrap();
/// assert_eq!(result.policy[1..5], [0, 1, 1, 1]);
/// assert!((result.v[2] - 1.25).abs() < 1e-9);
/// assert_eq!(result.termination, Termination::Converged);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct ModifiedPolicyIteration {
    /// The largest `span(W − V)` that stops the iteration (≥ 0).
    pub tolerance: f64,
    /// `ε_E`: an evaluation stops once a sweep changes `V` by at most this in max-norm (≥ 0).
    pub evaluation_tolerance: f64,
    /// `m`: the most sweeps of each evaluation (≥ 1).
    pub evaluation_sweeps: usize,
    /// Limit on the iterations (improvements) (≥ 1).
    pub max_iterations: usize,
    /// `V_0`, one value per state; `None` is `(min r̄)/(1−γ)` for `γ < 1`, else 0.
    pub initial_value: Option<Vec<f64>>,
    /// Rayon or one thread (the results are the same).
    pub parallelism: Parallelism,
}

impl Default for ModifiedPolicyIteration {
    fn default() -> Self {
        ModifiedPolicyIteration {
            tolerance: 1e-9,
            evaluation_tolerance: 1e-9,
            evaluation_sweeps: 10,
            max_iterations: 100_000,
            initial_value: None,
            parallelism: Parallelism::Rayon,
        }
    }
}

impl Settings for ModifiedPolicyIteration {
    fn check(&self) -> Result<()> {
        validate::tolerance("tolerance", self.tolerance)?;
        validate::tolerance("evaluation_tolerance", self.evaluation_tolerance)?;
        validate::at_least("evaluation_sweeps", self.evaluation_sweeps, 1)?;
        validate::at_least("max_iterations", self.max_iterations, 1)?;
        check_values("initial_value", self.initial_value.as_deref())
    }
}

/// What modified policy iteration returns.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct ModifiedPolicyIterationResult {
    /// The last values: `W` of the converged iteration, or the last evaluation's.
    pub v: Vec<f64>,
    /// The policy of the last improvement.
    pub policy: Vec<usize>,
    /// Number of iterations (improvements) performed.
    pub iterations: usize,
    /// `span(W − V)` per iteration.
    pub residuals: Vec<f64>,
    /// Evaluation sweeps per iteration (0 for the iteration that converged).
    pub evaluation_sweeps: Vec<usize>,
    /// Converged, stopped by the iteration limit or by the observer.
    pub termination: Termination,
    /// The span rule's estimate of `V*` (Puterman 1994, §6.6): with `W = T V` at the last
    /// improvement, `V* ∈ [W + γ/(1−γ)·min(W − V), W + γ/(1−γ)·max(W − V)]`, and this is the
    /// middle of that interval, `W + γ/(1−γ)·(min + max)/2`. `v` itself may be off `V*` by a
    /// constant up to `γ/(1−γ)·max|W − V|` (what pymdptoolbox returns as well). Empty for
    /// `γ = 1` or when no improvement ran.
    pub v_estimate: Vec<f64>,
    /// The half-width of that interval, `γ/(1−γ)·span(W − V)/2`: the largest distance of
    /// `v_estimate` from `V*` in max-norm (∞ for `γ = 1`).
    pub error_bound: f64,
}

impl Solver<FiniteMdp> for ModifiedPolicyIteration {
    type Output = ModifiedPolicyIterationResult;

    /// Runs modified policy iteration, reporting every iteration (its residual is
    /// `span(W − V)`) and every evaluation sweep (an inner iteration, its residual the
    /// max-norm change of `V`); either report may stop the run.
    fn solve_observed(
        &self,
        mdp: &FiniteMdp,
        observer: &mut dyn Observer,
    ) -> Result<ModifiedPolicyIterationResult> {
        let settings = self.checked()?;
        let gamma = mdp.gamma();
        let start = if gamma < 1.0 {
            mdp.expected_reward
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min)
                / (1.0 - gamma)
        } else {
            0.0
        };
        let v0 = values_for(
            mdp,
            "initial_value",
            settings.initial_value.as_deref(),
            start,
        )?;
        let mut sweeper = Sweeper::from_values(mdp, v0);
        let mut policy = vec![0; mdp.num_states()];
        let mut residuals = Vec::new();
        let mut evaluation_sweeps = Vec::new();
        let mut termination = Termination::IterationLimit;
        // `W` and `min/max (W − V)` of the last improvement.
        let mut last: Option<(Vec<f64>, (f64, f64))> = None;
        while residuals.len() < settings.max_iterations {
            sweeper.sweep(mdp, Backup::Optimal, settings.parallelism);
            let change = sweeper.value_change();
            let variation = span(change);
            if !variation.is_finite() {
                sweeper.undo();
                termination = Termination::Diverged;
                break;
            }
            sweeper.greedy_into(mdp, &mut policy);
            residuals.push(variation);
            if gamma < 1.0 {
                last = Some((sweeper.v.clone(), change));
            }
            if variation <= settings.tolerance {
                evaluation_sweeps.push(0);
                // The run has converged; the observer's answer changes nothing.
                let _ = observer.on_iteration(&Iteration::new(
                    residuals.len(),
                    &[("variation", variation)],
                ));
                termination = Termination::Converged;
                break;
            }
            let mut sweeps = 0;
            let mut stop = false;
            let mut diverged = false;
            while sweeps < settings.evaluation_sweeps {
                let change = sweeper.sweep(mdp, Backup::PolicyValue(&policy), settings.parallelism);
                if !change.is_finite() {
                    sweeper.undo();
                    diverged = true;
                    break;
                }
                sweeps += 1;
                stop = observer
                    .on_inner_iteration(&Iteration::new(sweeps, &[("residual", change)]))
                    .is_break();
                if change <= settings.evaluation_tolerance || stop {
                    break;
                }
            }
            evaluation_sweeps.push(sweeps);
            if diverged {
                termination = Termination::Diverged;
                break;
            }
            stop |= observer
                .on_iteration(&Iteration::new(
                    residuals.len(),
                    &[("variation", variation)],
                ))
                .is_break();
            if stop {
                termination = Termination::Stopped;
                break;
            }
        }
        let factor = gamma / (1.0 - gamma);
        let (v_estimate, error_bound) = match last {
            Some((w, (low, high))) => {
                let shift = factor * (low + high) / 2.0;
                let estimate = w.iter().map(|x| x + shift).collect();
                (estimate, factor * (high - low) / 2.0)
            }
            None => (Vec::new(), f64::INFINITY),
        };
        Ok(ModifiedPolicyIterationResult {
            v: sweeper.v,
            policy,
            iterations: residuals.len(),
            residuals,
            evaluation_sweeps,
            termination,
            v_estimate,
            error_bound,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::systems::{cleaning_robot, forest};

    #[test]
    fn the_cleaning_robot_by_hand() {
        // min r̄ = 0, so V_0 = 0. Iteration 1: W = (0, 1, 0, 0, 5, 0), span 5; h = (0, 0, 0, 0,
        // 1, 0) (ties to left). One evaluation sweep of h from W: V(2) = W(1)/2 = 0.5,
        // V(3) = W(2)/2 = 0. Iteration 2: W(3) = max(0.25, 2.5) turns h right in 3; iteration
        // 3: W(2) = max(0.5, 1.25) turns it right in 2.
        let robot = cleaning_robot();
        let run = |iterations| {
            ModifiedPolicyIteration {
                evaluation_sweeps: 1,
                max_iterations: iterations,
                ..ModifiedPolicyIteration::default()
            }
            .solve(&robot)
            .unwrap()
        };
        let first = run(1);
        assert_eq!(first.residuals, vec![5.0]);
        assert_eq!(first.policy, vec![0, 0, 0, 0, 1, 0]);
        assert_eq!(first.v, vec![0.0, 1.0, 0.5, 0.0, 5.0, 0.0]);
        assert_eq!(first.evaluation_sweeps, vec![1]);
        assert_eq!(first.termination, Termination::IterationLimit);
        assert_eq!(run(2).policy, vec![0, 0, 0, 1, 1, 0]);
        let third = run(3);
        assert_eq!(third.policy, vec![0, 0, 1, 1, 1, 0]);
        assert_eq!(third.residuals, vec![5.0, 2.5, 0.75]);
        let done = ModifiedPolicyIteration::default().solve(&robot).unwrap();
        assert_eq!(done.v, vec![0.0, 1.0, 1.25, 2.5, 5.0, 0.0]);
        assert_eq!(done.termination, Termination::Converged);
        assert_eq!(done.evaluation_sweeps.last(), Some(&0));
    }

    #[test]
    fn mdptoolbox_forest_values() {
        // PolicyIterationModified(P, R, 0.9): ε = 0.01, threshold ε(1−γ)/γ on the span and
        // for the evaluation, at most 10 sweeps per evaluation.
        let forest = forest(3, 4.0, 2.0, 0.1, 0.9).unwrap();
        let result = ModifiedPolicyIteration {
            tolerance: 0.01 * (1.0 - 0.9) / 0.9,
            evaluation_tolerance: (1.0 - 0.9) / 0.9 * 0.01,
            evaluation_sweeps: 10,
            ..ModifiedPolicyIteration::default()
        }
        .solve(&forest)
        .unwrap();
        let expected = [21.81408652334702, 25.054086523347017, 29.054086523347017];
        for (v, e) in result.v.iter().zip(expected) {
            assert!((v - e).abs() < 1e-9, "{:?}", result.v);
        }
        assert_eq!(result.policy, vec![0, 0, 0]);
        assert_eq!(result.iterations, 3);
    }

    #[test]
    fn the_initial_value_is_the_least_reward_over_one_minus_gamma() {
        // Cutting the oldest forest earns −2, the least expected reward: V_0 = −2/(1−0.5) = −4.
        let forest = forest(3, 4.0, -2.0, 0.1, 0.5).unwrap();
        let run = |initial_value| {
            ModifiedPolicyIteration {
                max_iterations: 1,
                initial_value,
                ..ModifiedPolicyIteration::default()
            }
            .solve(&forest)
            .unwrap()
        };
        let default = run(None);
        // W = max_u r̄ + 0.5 · (−4) = (−2, −1, 2); W − V_0 = (2, 3, 6): span 4.
        assert_eq!(default.residuals, vec![4.0]);
        assert_eq!(default, run(Some(vec![-4.0; 3])));
        // γ = 1: V_0 = 0.
        let undiscounted = ModifiedPolicyIteration {
            max_iterations: 1,
            ..ModifiedPolicyIteration::default()
        }
        .solve(&forest.clone().with_gamma(1.0).unwrap())
        .unwrap();
        // W = max_u r̄ = (0, 1, 4): span 4 from V_0 = 0.
        assert_eq!(undiscounted.residuals, vec![4.0]);
        let bad = ModifiedPolicyIteration {
            initial_value: Some(vec![0.0; 2]),
            ..ModifiedPolicyIteration::default()
        };
        assert!(bad.solve(&forest).is_err());
    }

    /// The span rule stops with `v` off `V*` by a constant; the estimate at the middle of
    /// Puterman's bounds is within `error_bound` of the exact values (policy iteration's),
    /// and much closer than `v` on pymdptoolbox's forest.
    #[test]
    fn the_estimate_between_the_span_bounds_is_within_its_error_bound() {
        use crate::dp::{EvaluationMethod, PolicyIteration};
        let forest = forest(3, 4.0, 2.0, 0.1, 0.9).unwrap();
        let settings = ModifiedPolicyIteration {
            tolerance: 1e-12,
            ..ModifiedPolicyIteration::default()
        };
        let r = settings.solve(&forest).unwrap();
        assert_eq!(r.termination, Termination::Converged);
        let exact = PolicyIteration {
            evaluation: EvaluationMethod::Exact,
            ..PolicyIteration::default()
        }
        .solve(&forest)
        .unwrap();
        let v_star = exact.q.policy_values(&exact.policy);
        let off = |v: &[f64]| {
            v.iter()
                .zip(&v_star)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
        };
        assert!(
            off(&r.v_estimate) <= r.error_bound + 1e-9,
            "{} > {}",
            off(&r.v_estimate),
            r.error_bound
        );
        assert!(
            off(&r.v_estimate) < 1e-6 && off(&r.v) > 1e-3,
            "{} {}",
            off(&r.v_estimate),
            off(&r.v)
        );
    }
}
