//! Online approximate RL (SPEC §9): learning control on continuous-state systems while
//! interacting with them.

pub mod actor_critic;
mod approximate_td;
mod online_lspi;

pub use approximate_td::{ApproximateRule, ApproximateTd, ApproximateTdAgent};
pub use online_lspi::{OnlineLspi, OnlineLspiAgent};
