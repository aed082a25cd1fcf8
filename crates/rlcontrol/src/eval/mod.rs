//! Evaluation: returns, horizons, rollouts of a policy (of a closure, or of a learned
//! [`Policy`](crate::approx::Policy) on any system), greedy policies of approximate Q-functions, distances to the optimum, and statistics across runs (mean and 95%
//! confidence interval).

mod greedy;
mod metrics;
mod policy_rollout;
mod returns;
mod rollout;
mod statistics;

pub use greedy::{greedy_action, greedy_return, greedy_trajectory, mean_greedy_return};
pub use metrics::{q_error, wrong_actions};
pub use policy_rollout::{
    PolicyTrajectory, check_start, rollout_policy, rollout_policy_discrete, rollout_policy_on,
};
pub use returns::{discounted_return, gamma_for_settling, horizon};
pub use rollout::{Trajectory, rollout};
pub use statistics::{MeanInterval, mean_interval, t_quantile_975};
