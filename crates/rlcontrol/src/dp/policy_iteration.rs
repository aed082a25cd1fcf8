//! Policy iteration (Alg. 3.3).
//!
//! From `h_0`, repeat: evaluate `Q^{h_ℓ}` (iteratively, Alg. 3.4/3.5, from `Q = 0`, or exactly),
//! improve `h_{ℓ+1}(x) ∈ argmax_u Q^{h_ℓ}(x,u)`, until `h_{ℓ+1} = h_ℓ`. The improvement keeps
//! `h_ℓ(x)` when it is tied with the best action (within the tie tolerance) and otherwise takes
//! the first best action; keeping it stops the method from cycling among equally good
//! policies. Cost: `4 |X||U|` per evaluation sweep plus `|X||U|` per improvement.

use super::bellman::check_policy;
use super::{EvaluationMethod, Parallelism, PolicyEvaluation, Termination, check_limit};
use crate::error::{Error, Result};
use crate::mdp::FiniteMdp;
use crate::observe::{NoObserver, Observer};
use crate::tabular::QTable;

/// Settings of policy iteration.
///
/// ```
/// use rlcontrol::dp::{EvaluationMethod, PolicyIteration};
/// let robot = rlcontrol::systems::cleaning_robot();
/// let exact_sweeps = EvaluationMethod::Iterative { tolerance: 0.0, max_sweeps: 1000 };
/// let result = PolicyIteration { evaluation: exact_sweeps, ..Default::default() }
///     .solve(&robot)
///     .unwrap();
/// assert_eq!(result.evaluation_sweeps, vec![6, 5, 4, 5]);
/// assert_eq!(result.evaluations, 1008);
/// assert_eq!(result.policy, vec![0, 0, 1, 1, 1, 0]);
/// ```
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PolicyIteration {
    /// How each policy is evaluated.
    pub evaluation: EvaluationMethod,
    /// Limit on the number of evaluated policies (0 means 1000).
    pub max_iterations: usize,
    /// `h_0`; `None` is the constant policy of action 0.
    pub initial_policy: Option<Vec<usize>>,
    /// Values within this distance of the best count as tied. `None`: `2γ ε_PE / (1−γ)` (the
    /// accuracy of an iterative evaluation) or `1e-12 · max(1, ‖Q‖∞)` for the exact method.
    pub tie_tolerance: Option<f64>,
    /// Start each iterative evaluation from the previous `Q^h` instead of 0.
    pub warm_start: bool,
    /// Keep `Q^{h_ℓ}` of every iteration in the result.
    pub record_q: bool,
    /// Rayon or one thread.
    pub parallelism: Parallelism,
}

/// What policy iteration returns.
#[derive(Debug, Clone, PartialEq)]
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
    /// Converged (policy stable) or iteration limit.
    pub termination: Termination,
    /// `Q^{h_ℓ}` of every iteration when [`PolicyIteration::record_q`] is set.
    pub q_history: Vec<QTable>,
}

impl PolicyIteration {
    /// Runs policy iteration.
    pub fn solve(&self, mdp: &FiniteMdp) -> Result<PolicyIterationResult> {
        self.solve_with(mdp, &mut NoObserver)
    }

    /// Runs policy iteration, reporting each iteration (with the number of changed actions as
    /// its residual) to `observer`.
    pub fn solve_with(
        &self,
        mdp: &FiniteMdp,
        observer: &mut dyn Observer,
    ) -> Result<PolicyIterationResult> {
        let (states, actions) = (mdp.num_states(), mdp.num_actions());
        let max_iterations = if self.max_iterations == 0 {
            1000
        } else {
            self.max_iterations
        };
        check_limit("max_iterations", max_iterations)?;
        let mut policy = self
            .initial_policy
            .clone()
            .unwrap_or_else(|| vec![0; states]);
        check_policy(mdp, &policy)?;
        if let Some(t) = self.tie_tolerance {
            if !(t.is_finite() && t >= 0.0) {
                return Err(Error::setting("tie_tolerance", t, "a finite number ≥ 0"));
            }
        }
        let evaluator = PolicyEvaluation {
            method: self.evaluation,
            parallelism: self.parallelism,
        };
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
        while result.iterations < max_iterations {
            let start = if self.warm_start {
                q.clone()
            } else {
                QTable::zeros(states, actions)
            };
            let evaluated = evaluator.evaluate_from(mdp, &policy, start)?;
            if evaluated.termination == Termination::IterationLimit {
                return Err(Error::Unsupported(format!(
                    "policy evaluation of iteration {} did not converge within its sweep limit",
                    result.iterations + 1
                )));
            }
            result.residuals.push(evaluated.q.max_distance(&q));
            q = evaluated.q;
            result.evaluation_sweeps.push(evaluated.sweeps);
            result.evaluations += evaluated.evaluations + (states * actions) as u64;
            result.policies.push(policy.clone());
            if self.record_q {
                result.q_history.push(q.clone());
            }
            result.iterations += 1;
            let tie = self.tie_tolerance.unwrap_or_else(|| match self.evaluation {
                EvaluationMethod::Iterative { tolerance, .. } => {
                    2.0 * gamma * tolerance / (1.0 - gamma)
                }
                EvaluationMethod::Exact => {
                    1e-12 * q.values().iter().fold(1.0f64, |m, v| m.max(v.abs()))
                }
            });
            let changes = improve(&q, &mut policy, tie);
            result.policy_changes.push(changes);
            observer.on_iteration(result.iterations, changes as f64);
            if changes == 0 {
                result.termination = Termination::Converged;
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
