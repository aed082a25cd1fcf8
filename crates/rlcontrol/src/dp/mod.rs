//! Exact dynamic programming on finite MDPs, and optimistic planning for deterministic systems
//! and for stochastic finite MDPs.
//!
//! - [`QIteration`] (Alg. 3.1/3.2): `Q_{ℓ+1} = T Q_ℓ` from `Q_0 = 0` until
//!   `‖Q_{ℓ+1} − Q_ℓ‖∞ ≤ ε_QI`.
//! - [`PolicyEvaluation`] (Alg. 3.4/3.5, or a linear solve) and [`PolicyIteration`] (Alg. 3.3).
//! - [`PolicySearch`]: every deterministic policy scored by its K-step returns.
//! - [`OptimisticPlanning`] (Alg. 3.6): a look-ahead tree built online at every step.
//! - [`StochasticPlanning`]: optimistic planning for stochastic finite MDPs, closed loop
//!   (OP-MDP, Buşoniu & Munos 2012) or open loop over action sequences.
//!
//! Beyond the notes, the classical exact solvers of the literature (and of MDPToolbox):
//!
//! - [`ValueIteration`]: `V_{k+1}(x) = max_u [r̄(x,u) + γ Σ_x' f̃(x,u,x') V_k(x')]`, Jacobi or
//!   Gauss–Seidel sweeps, stopping on the max-norm or the span of the change.
//! - [`RelativeValueIteration`]: the average reward of an undiscounted model.
//! - [`ModifiedPolicyIteration`]: improvement, then a few evaluation sweeps from the improved
//!   values.
//! - [`FiniteHorizon`]: backward induction over `N` stages.
//!
//! A model with `γ = 1` is valid; the solvers and rules that need `γ < 1` refuse it, each
//! naming what needs it: Q-iteration's distance-to-optimum stopping rule, policy search
//! without a horizon, the exact evaluation of a policy that does not reach a terminal state,
//! [`ValueIteration::iteration_bound`].
//!
//! Each solver is a struct of settings implementing [`Solver`](crate::solver::Solver):
//! `solve(&problem)` or `solve_observed(&problem, &mut observer)` returns a result with the
//! learned object, the per-iteration history, the notes' cost count (`evaluations`: function
//! evaluations of `f`, `ρ`, `h` and `Q`) and a [`Termination`](crate::solver::Termination).

mod bellman;
mod finite_horizon;
mod krylov;
#[cfg(test)]
mod krylov_tests;
mod modified_policy_iteration;
mod optimistic_planning;
mod policy_evaluation;
mod policy_iteration;
mod policy_search;
mod q_iteration;
mod relative_value_iteration;
#[cfg(test)]
mod single_gather_tests;
mod stochastic_planning;
#[cfg(test)]
mod stochastic_planning_tests;
mod value_iteration;

pub use bellman::{BLOCK_STATES, bellman_optimality, bellman_policy};
pub use finite_horizon::{FiniteHorizon, FiniteHorizonResult};
pub use modified_policy_iteration::{ModifiedPolicyIteration, ModifiedPolicyIterationResult};
pub use optimistic_planning::{
    ClosedLoop, FINITE_CLOSED_LOOP_STEPS, OptimisticPlanning, PlanDecision, PlannedStep,
    PlannedTrajectory, RootValues,
};
pub use policy_evaluation::{
    EvaluationMethod, FixedPolicy, PolicyEvaluation, PolicyEvaluationResult, ResidualOf,
};
pub use policy_iteration::{
    Improvement, PolicyIteration, PolicyIterationResult, greedy_on_rewards,
};
pub use policy_search::{PolicySearch, PolicySearchResult};
pub use q_iteration::{QIteration, QIterationResult, StoppingRule};
pub use relative_value_iteration::{RelativeValueIteration, RelativeValueIterationResult};
pub use stochastic_planning::{Lookahead, StochasticDecision, StochasticPlanning};
pub use value_iteration::{Sweep, ValueIteration, ValueIterationResult, ValueStopping};

pub(crate) use bellman::Backup;
pub(crate) use q_iteration::iterate;
