//! Exact dynamic programming on finite MDPs and optimistic planning for
//! deterministic systems.
//!
//! - [`QIteration`] (Alg. 3.1/3.2): `Q_{ℓ+1} = T Q_ℓ` from `Q_0 = 0` until
//!   `‖Q_{ℓ+1} − Q_ℓ‖∞ ≤ ε_QI`.
//! - [`PolicyEvaluation`] (Alg. 3.4/3.5, or a linear solve) and [`PolicyIteration`] (Alg. 3.3).
//! - [`PolicySearch`]: every deterministic policy scored by its K-step returns.
//! - [`OptimisticPlanning`] (Alg. 3.6): a look-ahead tree built online at every step.
//!
//! Each solver is a struct of settings implementing [`Solver`](crate::solver::Solver):
//! `solve(&problem)` or `solve_observed(&problem, &mut observer)` returns a result with the
//! learned object, the per-iteration history, the notes' cost count (`evaluations`: function
//! evaluations of `f`, `ρ`, `h` and `Q`) and a [`Termination`](crate::solver::Termination).

mod bellman;
mod optimistic_planning;
mod policy_evaluation;
mod policy_iteration;
mod policy_search;
mod q_iteration;

pub use bellman::{BLOCK_STATES, bellman_optimality, bellman_policy};
pub use optimistic_planning::{
    ClosedLoop, OptimisticPlanning, PlanDecision, PlannedStep, PlannedTrajectory,
};
pub use policy_evaluation::{
    EvaluationMethod, FixedPolicy, PolicyEvaluation, PolicyEvaluationResult,
};
pub use policy_iteration::{PolicyIteration, PolicyIterationResult};
pub use policy_search::{PolicySearch, PolicySearchResult};
pub use q_iteration::{QIteration, QIterationResult, StoppingRule};

pub(crate) use bellman::Backup;
pub(crate) use q_iteration::iterate;
