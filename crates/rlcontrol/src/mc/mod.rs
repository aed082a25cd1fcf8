//! Monte Carlo control on finite MDPs (chapter 4 of the notes): Monte Carlo policy iteration (Alg. 4.1) and
//! optimistic Monte Carlo (Alg. 4.2), as [`Agent`](crate::learning::Agent)s driven by
//! [`run_trials`](crate::learning::run_trials).
//!
//! Both learn from whole trials: each step is recorded, and when the trial ends the returns
//! `G_k = r_{k+1} + γ G_{k+1}` are computed backwards and averaged per state-action pair,
//! `Q(x,u) = A(x,u)/C(x,u)` (sum of the returns observed after the visits of `(x,u)` divided
//! by their number), counting the first visit in each trial or every visit ([`Visits`]). A
//! trial ends at a terminal state or when the [`Environment`](crate::mdp::Environment)
//! truncates it; for problems without terminal states use [`mc_horizon`] as the step limit,
//! so that the truncated sums estimate the infinite-horizon returns within the chosen accuracy.

mod core;
mod mc_policy_iteration;
mod optimistic_mc;

pub use self::core::Visits;
pub use mc_policy_iteration::{McPolicyIteration, McPolicyIterationAgent};
pub use optimistic_mc::{OptimisticMc, OptimisticMcAgent};

use crate::error::Result;
use crate::mdp::FiniteMdp;

/// The trial length `K = ⌈log_γ(ε_MC (1−γ) / ‖ρ‖∞)⌉` (chapter 1 of the notes) for `mdp`'s `γ` and
/// `‖ρ‖∞` = [`FiniteMdp::reward_bound`]: use it as the step limit of the
/// [`Environment`](crate::mdp::Environment), so that the return of a trial truncated after `K`
/// steps differs from the infinite-horizon return by at most `accuracy`.
///
/// The result is at least 1 (a trial takes a step even when every reward is 0). Errors name
/// `accuracy` when it is not a finite number > 0.
///
/// ```
/// let robot = rlcontrol::systems::cleaning_robot(); // γ = 0.5, ‖ρ‖∞ = 5
/// assert_eq!(rlcontrol::mc::mc_horizon(&robot, 0.01).unwrap(), 10);
/// ```
pub fn mc_horizon(mdp: &FiniteMdp, accuracy: f64) -> Result<usize> {
    Ok(crate::eval::horizon(mdp.gamma(), accuracy, mdp.reward_bound())?.max(1))
}
