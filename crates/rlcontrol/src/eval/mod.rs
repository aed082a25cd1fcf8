//! Evaluation: returns, horizons, rollouts of a policy, distances to the optimum, and
//! statistics across runs (mean and 95% confidence interval).

mod metrics;
mod returns;
mod rollout;
mod statistics;

pub use metrics::{q_error, wrong_actions};
pub use returns::{discounted_return, gamma_for_settling, horizon};
pub use rollout::{Trajectory, rollout};
pub use statistics::{MeanInterval, mean_interval, t_quantile_975};
