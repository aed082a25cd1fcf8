//! Exact dynamic programming on finite MDPs (SPEC §3) and optimistic planning for
//! deterministic systems.
//!
//! - [`QIteration`] (Alg. 3.1/3.2): `Q_{ℓ+1} = T Q_ℓ` from `Q_0 = 0` until
//!   `‖Q_{ℓ+1} − Q_ℓ‖∞ ≤ ε_QI`.
//! - [`PolicyEvaluation`] (Alg. 3.4/3.5, or a linear solve) and [`PolicyIteration`] (Alg. 3.3).
//! - [`PolicySearch`]: every deterministic policy scored by its K-step returns.
//! - [`OptimisticPlanning`] (Alg. 3.6): a look-ahead tree built online at every step.
//!
//! Each solver is a struct of settings with a `solve` method returning a result with the
//! learned object, the per-iteration history, the notes' cost count (`evaluations`: function
//! evaluations of `f`, `ρ`, `h` and `Q`) and a [`Termination`].

mod bellman;
mod optimistic_planning;
mod policy_evaluation;
mod policy_iteration;
mod policy_search;
mod q_iteration;

use serde::Serialize;

pub use bellman::{BLOCK_STATES, bellman_optimality, bellman_policy};
pub use optimistic_planning::{OptimisticPlanning, PlanDecision, PlannedStep, PlannedTrajectory};
pub use policy_evaluation::{EvaluationMethod, PolicyEvaluation, PolicyEvaluationResult};
pub use policy_iteration::{PolicyIteration, PolicyIterationResult};
pub use policy_search::{PolicySearch, PolicySearchResult};
pub use q_iteration::{QIteration, QIterationResult, StoppingRule};

/// How an iterative solver ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Termination {
    /// The stopping criterion was met.
    Converged,
    /// The iteration limit was reached first.
    IterationLimit,
    /// The iterates cycle between nearby solutions (a limit cycle); the result says the period.
    Oscillating,
    /// The iterates became non-finite or grew without bound.
    Diverged,
}

impl std::fmt::Display for Termination {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Termination::Converged => "converged",
            Termination::IterationLimit => "iteration limit",
            Termination::Oscillating => "oscillating",
            Termination::Diverged => "diverged",
        })
    }
}

/// Whether a sweep runs on rayon's thread pool or on the calling thread. Both give
/// bit-identical results.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Parallelism {
    /// Blocks of states on rayon's pool (size it with `rayon::ThreadPoolBuilder`).
    #[default]
    Rayon,
    /// One thread.
    Sequential,
}

fn check_tolerance(name: &str, tolerance: f64) -> crate::Result<()> {
    if !(tolerance.is_finite() && tolerance >= 0.0) {
        return Err(crate::Error::setting(
            name,
            tolerance,
            "a finite number ≥ 0",
        ));
    }
    Ok(())
}

fn check_limit(name: &str, limit: usize) -> crate::Result<()> {
    if limit == 0 {
        return Err(crate::Error::setting(name, limit, "at least 1"));
    }
    Ok(())
}
