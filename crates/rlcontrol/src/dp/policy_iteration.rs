//! Policy iteration (Alg. 3.3).
//!
//! From `h_0`, repeat: evaluate `Q^{h_ℓ}` (iteratively, Alg. 3.4/3.5, from `Q = 0`, or exactly),
//! improve `h_{ℓ+1}(x) ∈ argmax_u Q^{h_ℓ}(x,u)`, until `h_{ℓ+1} = h_ℓ`. The improvement keeps
//! `h_ℓ(x)` when it is tied with the best action (within the tie tolerance) and otherwise takes
//! the first best action; keeping it stops the method from cycling among equally good
//! policies. Cost: `4 |X||U|` per evaluation sweep plus `|X||U|` per improvement.
//!
//! MDPToolbox's `PolicyIteration` is this method with [`Improvement::FirstBestOnValues`] (the
//! first best action of one more backup of `V^{h_ℓ}`, whatever `h_ℓ(x)` was; with exact
//! evaluation the same as [`Improvement::FirstBest`]), the initial policy
//! [`greedy_on_rewards`] and, for its iterative evaluation, the residual of `V`
//! ([`ResidualOf::V`]), the sweep limit accepted
//! ([`PolicyIteration::accept_sweep_limit`]).

use serde::{Deserialize, Serialize};

use super::bellman::{backed_up, check_policy};
use super::policy_evaluation::evaluate;
use super::{EvaluationMethod, PolicyEvaluation, ResidualOf};
use crate::error::{Error, Result};
use crate::mdp::FiniteMdp;
use crate::numeric::first_argmax;
use crate::observe::{Iteration, Observer};
use crate::solver::{Parallelism, Solver, Termination};
use crate::tabular::QTable;
use crate::validate::{self, Settings};

/// How the improvement step chooses `h_{ℓ+1}(x)` from `Q^{h_ℓ}(x, ·)`.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum Improvement {
    /// Keep `h_ℓ(x)` when it is within the tie tolerance of the best value, otherwise take the
    /// first best action (the notes' rule; it cannot cycle among equally good policies).
    #[default]
    KeepTies,
    /// The first best action, `argmax_u Q^{h_ℓ}(x,u)` with ties to the first action, whatever
    /// `h_ℓ(x)` was; the tie tolerance is not used.
    FirstBest,
    /// The first best action of one more backup of the evaluated values,
    /// `argmax_u [r̄(x,u) + γ Σ_x' f̃(x,u,x') V^{h_ℓ}(x')]` with `V^{h_ℓ}(x) = Q^{h_ℓ}(x, h_ℓ(x))`
    /// and ties to the first action, whatever `h_ℓ(x)` was: MDPToolbox's rule, which evaluates
    /// `V` and improves with the Bellman operator. After an exact evaluation `Q^{h_ℓ}` is that
    /// backup and this is [`Improvement::FirstBest`]; after an iterative one it looks one sweep
    /// past the last `Q` iterate, whose rows were backed up from the `V` before the last.
    FirstBestOnValues,
}

/// The policy greedy on the expected rewards, `h(x) = argmax_u r̄(x,u)` (ties to the first
/// action): MDPToolbox's default initial policy of policy iteration, to pass as
/// [`PolicyIteration::initial_policy`].
///
/// ```
/// let forest = rlcontrol::systems::forest(3, 4.0, 2.0, 0.1, 0.9).unwrap();
/// assert_eq!(rlcontrol::dp::greedy_on_rewards(&forest), vec![0, 1, 0]);
/// ```
pub fn greedy_on_rewards(mdp: &FiniteMdp) -> Vec<usize> {
    mdp.expected_reward
        .chunks_exact(mdp.num_actions())
        .map(first_argmax)
        .collect()
}

/// Settings of policy iteration (Alg. 3.3): evaluate `Q^{h_ℓ}`, then
/// `h_{ℓ+1}(x) ∈ argmax_u Q^{h_ℓ}(x,u)`, until the policy is stable.
///
/// ```
/// use rlcontrol::prelude::*;
/// use rlcontrol::dp::EvaluationMethod;
/// let robot = rlcontrol::systems::cleaning_robot();
/// let exact_sweeps = EvaluationMethod::Iterative { tolerance: 0.0, max_sweeps: 1000 };
/// let result = PolicyIteration { evaluation: exact_sweeps, ..Default::default() }
///     .solve(&robot)
///     .unwrap();
/// assert_eq!(result.evaluation_sweeps, vec![6, 5, 4, 5]);
/// assert_eq!(result.evaluations, 1008);
/// assert_eq!(result.policy, vec![0, 0, 1, 1, 1, 0]);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct PolicyIteration {
    /// How each policy is evaluated: `{ kind = "iterative", tolerance, max_sweeps }` (sweeps
    /// of its Bellman operator, Alg. 3.4/3.5), `{ kind = "exact" }` (one sparse LU solve) or
    /// `{ kind = "krylov", tolerance, max_iterations }` (BiCGSTAB).
    pub evaluation: EvaluationMethod,
    /// Which residual an iterative evaluation compares with its tolerance: `Q` (default) or
    /// `V`.
    pub evaluation_residual: ResidualOf,
    /// How the improvement chooses among tied actions.
    pub improvement: Improvement,
    /// Limit on the number of evaluated policies (≥ 1).
    pub max_iterations: usize,
    /// `h_0`; `None` is the constant policy of action 0 ([`greedy_on_rewards`] gives
    /// MDPToolbox's).
    pub initial_policy: Option<Vec<usize>>,
    /// Values within this distance of the best count as tied ([`Improvement::KeepTies`]).
    /// `None`: `2γ ε_PE / (1−γ)` (the accuracy of an iterative or Krylov evaluation; `2 ε_PE` when
    /// `γ = 1`, where that bound is infinite) or `1e-12 · max(1, ‖Q‖∞)` for the exact method.
    pub tie_tolerance: Option<f64>,
    /// Start each iterative or Krylov evaluation from the previous `Q^h` instead of 0 (the
    /// notes' sweep counts assume 0).
    pub warm_start: bool,
    /// Keep `Q^{h_ℓ}` of every iteration in the result.
    pub record_q: bool,
    /// Rayon or one thread (the results are the same).
    pub parallelism: Parallelism,
    /// Go on with the last iterate of an iterative evaluation that reaches its sweep limit
    /// before its tolerance, as MDPToolbox does; `false` (the default) makes that an
    /// [`Error::Unsupported`].
    pub accept_sweep_limit: bool,
}

impl Default for PolicyIteration {
    fn default() -> Self {
        PolicyIteration {
            evaluation: EvaluationMethod::default(),
            evaluation_residual: ResidualOf::Q,
            improvement: Improvement::KeepTies,
            max_iterations: 1000,
            initial_policy: None,
            tie_tolerance: None,
            warm_start: false,
            record_q: false,
            parallelism: Parallelism::Rayon,
            accept_sweep_limit: false,
        }
    }
}

impl Settings for PolicyIteration {
    fn check(&self) -> Result<()> {
        self.evaluator().check()?;
        validate::at_least("max_iterations", self.max_iterations, 1)?;
        if let Some(t) = self.tie_tolerance {
            validate::tolerance("tie_tolerance", t)?;
        }
        Ok(())
    }
}

impl PolicyIteration {
    fn evaluator(&self) -> PolicyEvaluation {
        PolicyEvaluation {
            method: self.evaluation,
            residual: self.evaluation_residual,
            parallelism: self.parallelism,
        }
    }
}

/// What policy iteration returns.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct PolicyIterationResult {
    /// `Q^h` of the final policy.
    pub q: QTable,
    /// The final policy (action indices).
    pub policy: Vec<usize>,
    /// Number of evaluated policies (= improvements performed).
    pub iterations: usize,
    /// The evaluated policies `h_0, h_1, …`.
    pub policies: Vec<Vec<usize>>,
    /// Sweeps of each evaluation (0 for exact evaluation).
    pub evaluation_sweeps: Vec<usize>,
    /// `‖Q^{h_ℓ} − Q^{h_{ℓ−1}}‖∞` per iteration (`Q^{h_{−1}} = 0`).
    pub residuals: Vec<f64>,
    /// States whose action the improvement after each evaluation changed.
    pub policy_changes: Vec<usize>,
    /// The notes' cost: evaluation sweeps × `4|X||U|` + improvements × `|X||U|`.
    pub evaluations: u64,
    /// Converged (policy stable), iteration limit, or stopped by the observer.
    pub termination: Termination,
    /// `Q^{h_ℓ}` of every iteration when [`PolicyIteration::record_q`] is set.
    pub q_history: Vec<QTable>,
}

impl Solver<FiniteMdp> for PolicyIteration {
    type Output = PolicyIterationResult;

    /// Runs policy iteration, reporting each iteration (with the number of changed actions as
    /// its residual) and each evaluation sweep (as an inner iteration).
    fn solve_observed(
        &self,
        mdp: &FiniteMdp,
        observer: &mut dyn Observer,
    ) -> Result<PolicyIterationResult> {
        let settings = self.checked()?;
        let (states, actions) = (mdp.num_states(), mdp.num_actions());
        let mut policy = settings
            .initial_policy
            .clone()
            .unwrap_or_else(|| vec![0; states]);
        check_policy(mdp, &policy)?;
        let evaluator = settings.evaluator();
        let evaluator = evaluator.checked()?;
        let gamma = mdp.gamma();
        let mut q = QTable::zeros(states, actions);
        let mut result = PolicyIterationResult {
            q: q.clone(),
            policy: Vec::new(),
            iterations: 0,
            policies: Vec::new(),
            evaluation_sweeps: Vec::new(),
            residuals: Vec::new(),
            policy_changes: Vec::new(),
            evaluations: 0,
            termination: Termination::IterationLimit,
            q_history: Vec::new(),
        };
        while result.iterations < settings.max_iterations {
            let start = if settings.warm_start {
                q.values().to_vec()
            } else {
                vec![0.0; states * actions]
            };
            let evaluated = evaluate(evaluator, mdp, &policy, start, &mut |sweep, residual| {
                observer.on_inner_iteration(&Iteration::new(sweep, &[("residual", residual)]))
            })?;
            match evaluated.termination {
                Termination::Stopped => {
                    result.termination = Termination::Stopped;
                    break;
                }
                Termination::IterationLimit if !settings.accept_sweep_limit => {
                    return Err(Error::Unsupported(format!(
                        "policy evaluation of iteration {} did not converge within its sweep limit",
                        result.iterations + 1
                    )));
                }
                _ => {}
            }
            result.residuals.push(evaluated.q.max_distance(&q));
            q = evaluated.q;
            result.evaluation_sweeps.push(evaluated.sweeps);
            result.evaluations += evaluated.evaluations + (states * actions) as u64;
            result.policies.push(policy.clone());
            if settings.record_q {
                result.q_history.push(q.clone());
            }
            result.iterations += 1;
            let tie = settings
                .tie_tolerance
                .unwrap_or_else(|| match settings.evaluation {
                    EvaluationMethod::Iterative { tolerance, .. }
                    | EvaluationMethod::Krylov { tolerance, .. }
                        if gamma >= 1.0 =>
                    {
                        2.0 * tolerance
                    }
                    EvaluationMethod::Iterative { tolerance, .. }
                    | EvaluationMethod::Krylov { tolerance, .. } => {
                        2.0 * gamma * tolerance / (1.0 - gamma)
                    }
                    EvaluationMethod::Exact => {
                        1e-12 * q.values().iter().fold(1.0f64, |m, v| m.max(v.abs()))
                    }
                });
            let changes = match settings.improvement {
                Improvement::KeepTies => improve(&q, &mut policy, tie),
                Improvement::FirstBest => improve_first_best(&q, &mut policy),
                Improvement::FirstBestOnValues => improve_on_values(mdp, &q, &mut policy),
            };
            result.policy_changes.push(changes);
            let flow = observer.on_iteration(&Iteration::new(
                result.iterations,
                &[("policy_changes", changes as f64)],
            ));
            if changes == 0 {
                result.termination = Termination::Converged;
                break;
            }
            if flow.is_break() {
                result.termination = Termination::Stopped;
                break;
            }
        }
        result.q = q;
        result.policy = policy;
        Ok(result)
    }
}

/// Greedy improvement in place; returns how many states changed action.
fn improve(q: &QTable, policy: &mut [usize], tie: f64) -> usize {
    let mut changes = 0;
    for (x, action) in policy.iter_mut().enumerate() {
        let best = q.greedy_action(x);
        if q.get(x, *action) < q.get(x, best) - tie {
            *action = best;
            changes += 1;
        }
    }
    changes
}

/// `h(x) ← argmax_u [r̄(x,u) + γ Σ_x' f̃(x,u,x') V(x')]` with `V(x) = Q(x, h(x))` (ties to the
/// first action) in place; returns how many states changed action.
fn improve_on_values(mdp: &FiniteMdp, q: &QTable, policy: &mut [usize]) -> usize {
    let v = q.policy_values(policy);
    let (actions, gamma) = (mdp.num_actions(), mdp.gamma());
    let mut changes = 0;
    for (x, action) in policy.iter_mut().enumerate() {
        let (mut best, mut best_value) = (0, backed_up(mdp, x * actions, &v, gamma));
        for u in 1..actions {
            let value = backed_up(mdp, x * actions + u, &v, gamma);
            if value > best_value {
                (best, best_value) = (u, value);
            }
        }
        if best != *action {
            *action = best;
            changes += 1;
        }
    }
    changes
}

/// `h(x) ← argmax_u Q(x,u)` (ties to the first action) in place; returns how many states
/// changed action.
fn improve_first_best(q: &QTable, policy: &mut [usize]) -> usize {
    let mut changes = 0;
    for (x, action) in policy.iter_mut().enumerate() {
        let best = q.greedy_action(x);
        if best != *action {
            *action = best;
            changes += 1;
        }
    }
    changes
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mdp::FiniteMdpBuilder;
    use crate::systems::{forest, random_mdp};

    /// State 0 earns 1 and stays (action 0) or earns 0 and moves to state 1 (action 1); state 1
    /// earns 3 and stays, whatever the action. γ = 0.9.
    fn lure() -> FiniteMdp {
        let mut b = FiniteMdpBuilder::new(2, 2);
        b.transition(0, 0, 0, 1.0, 1.0)
            .transition(0, 1, 1, 1.0, 0.0)
            .transition(1, 0, 1, 1.0, 3.0)
            .transition(1, 1, 1, 1.0, 3.0);
        b.build(0.9).unwrap()
    }

    fn one_sweep(improvement: Improvement) -> PolicyIteration {
        PolicyIteration {
            evaluation: EvaluationMethod::Iterative {
                tolerance: 0.0,
                max_sweeps: 1,
            },
            evaluation_residual: ResidualOf::V,
            improvement,
            initial_policy: Some(vec![0, 0]),
            accept_sweep_limit: true,
            ..PolicyIteration::default()
        }
    }

    #[test]
    fn the_improvement_on_values_looks_one_sweep_further() {
        let mdp = lure();
        // One sweep from 0 gives Q_1 = r̄ = [[1, 0], [3, 3]] and V_1 = (1, 3). On Q_1 the first
        // best action of state 0 is 0, so the policy is stable at once.
        let on_q = one_sweep(Improvement::FirstBest).solve(&mdp).unwrap();
        assert_eq!((on_q.policy, on_q.iterations), (vec![0, 0], 1));
        // One more backup of V_1: 1 + 0.9·1 = 1.9 against 0 + 0.9·3 = 2.7, so state 0 moves on.
        // Then h = (1, 0) evaluates to V_1 = (0, 3): 1 against 2.7, stable.
        let on_v = one_sweep(Improvement::FirstBestOnValues)
            .solve(&mdp)
            .unwrap();
        assert_eq!(on_v.policies, vec![vec![0, 0], vec![1, 0]]);
        assert_eq!(on_v.policy_changes, vec![1, 0]);
        assert_eq!(on_v.termination, Termination::Converged);
        assert_eq!(on_v.evaluation_sweeps, vec![1, 1]);
    }

    #[test]
    fn an_evaluation_at_its_sweep_limit_fails_unless_accepted() {
        let refused = PolicyIteration {
            accept_sweep_limit: false,
            ..one_sweep(Improvement::FirstBestOnValues)
        };
        let message = refused.solve(&lure()).unwrap_err().to_string();
        assert!(message.contains("sweep limit"), "{message}");
    }

    #[test]
    fn after_an_exact_evaluation_both_first_best_rules_agree() {
        let models = [
            forest(30, 4.0, 2.0, 0.1, 0.95).unwrap(),
            random_mdp(200, 4, 5, 7, 0.9).unwrap(),
        ];
        for mdp in &models {
            let solve = |improvement| {
                PolicyIteration {
                    evaluation: EvaluationMethod::Exact,
                    improvement,
                    initial_policy: Some(greedy_on_rewards(mdp)),
                    ..PolicyIteration::default()
                }
                .solve(mdp)
                .unwrap()
            };
            let (first, on_values) = (
                solve(Improvement::FirstBest),
                solve(Improvement::FirstBestOnValues),
            );
            assert_eq!(first.policies, on_values.policies);
            assert_eq!(first.policy_changes, on_values.policy_changes);
            assert_eq!(first.q, on_values.q);
        }
    }

    #[test]
    fn the_new_settings_read_from_json() {
        let settings: PolicyIteration = serde_json::from_str(
            r#"{"improvement": "first-best-on-values", "accept_sweep_limit": true}"#,
        )
        .unwrap();
        assert_eq!(settings.improvement, Improvement::FirstBestOnValues);
        assert!(settings.accept_sweep_limit);
        assert!(!PolicyIteration::default().accept_sweep_limit);
    }
}
