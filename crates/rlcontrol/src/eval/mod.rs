//! Evaluation: returns, horizons, rollouts of a policy.

mod returns;
mod rollout;

pub use returns::{discounted_return, gamma_for_settling, horizon};
pub use rollout::{Trajectory, rollout};
