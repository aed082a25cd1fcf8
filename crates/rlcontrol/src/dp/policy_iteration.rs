//! Policy iteration (Alg. 3.3).
//!
//! From `h_0`, repeat: evaluate `Q^{h_ℓ}` (iteratively, Alg. 3.4/3.5, from `Q = 0`, or exactly),
//! improve `h_{ℓ+1}(x) ∈ argmax_u Q^{h_ℓ}(x,u)`, until `h_{ℓ+1} = h_ℓ`. The improvement keeps
//! `h_ℓ(x)` when it is tied with the best action (within the tie tolerance) and otherwise takes
//! the first best action; keeping it stops the method from cycling among equally good
//! policies. Cost: `4 |X||U|` per evaluation sweep plus `|X||U|` per improvement.
//!
//! MDPToolbox's `PolicyIteration` is this method with [`Improvement::FirstBest`] (the first
//! best action whatever `h_ℓ(x)` was), the initial policy [`greedy_on_rewards`] and, for its
//! iterative evaluation, the residual of `V` ([`ResidualOf::V`]).

use serde::{Deserialize, Serialize};

use super::bellman::check_policy;
use super::policy_evaluation::evaluate;
use super::{EvaluationMethod, PolicyEvaluation, ResidualOf};
use crate::error::{Error, Result};
use crate::mdp::FiniteMdp;
use crate::numeric::first_argmax;
use crate::observe::Observer;
use crate::solver::{Parallelism, Solver, Termination};
use crate::tabular::QTable;
use crate::validate::{self, Settings};

/// How the improvement step chooses `h_{ℓ+1}(x)` from `Q^{h_ℓ}(x, ·)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Improvement {
    /// Keep `h_ℓ(x)` when it is within the tie tolerance of the best value, otherwise take the
    /// first best action (the notes' rule; it cannot cycle among equally good policies).
    #[default]
    KeepTies,
    /// The first best action, `argmax_u Q^{h_ℓ}(x,u)` with ties to the first action, whatever
    /// `h_ℓ(x)` was (MDPToolbox's rule); the tie tolerance is not used.
    FirstBest,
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PolicyIteration {
    /// How each policy is evaluated.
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
    /// `None`: `2γ ε_PE / (1−γ)` (the accuracy of an iterative evaluation; `2 ε_PE` when
    /// `γ = 1`, where that bound is infinite) or `1e-12 · max(1, ‖Q‖∞)` for the exact method.
    pub tie_tolerance: Option<f64>,
    /// Start each iterative evaluation from the previous `Q^h` instead of 0.
    pub warm_start: bool,
    /// Keep `Q^{h_ℓ}` of every iteration in the result.
    pub record_q: bool,
    /// Rayon or one thread (the results are the same).
    pub parallelism: Parallelism,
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
#[derive(Debug, Clone, PartialEq)]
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
                observer.on_inner_iteration(sweep, residual)
            })?;
            match evaluated.termination {
                Termination::Stopped => {
                    result.termination = Termination::Stopped;
                    break;
                }
                Termination::IterationLimit => {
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
                    EvaluationMethod::Iterative { tolerance, .. } if gamma >= 1.0 => {
                        2.0 * tolerance
                    }
                    EvaluationMethod::Iterative { tolerance, .. } => {
                        2.0 * gamma * tolerance / (1.0 - gamma)
                    }
                    EvaluationMethod::Exact => {
                        1e-12 * q.values().iter().fold(1.0f64, |m, v| m.max(v.abs()))
                    }
                });
            let changes = match settings.improvement {
                Improvement::KeepTies => improve(&q, &mut policy, tie),
                Improvement::FirstBest => improve_first_best(&q, &mut policy),
            };
            result.policy_changes.push(changes);
            let flow = observer.on_iteration(result.iterations, changes as f64);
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
