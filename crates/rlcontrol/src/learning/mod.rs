//! Online learning: the [`Agent`] trait every online learner implements and [`run_trials`],
//! the one loop that drives any agent on any [`Environment`](crate::mdp::Environment).
//!
//! The loop never learns across a reset: a trial ends when a transition is *terminated*
//! (terminal state, nothing to bootstrap) or *truncated* (step limit; the learner still
//! bootstraps from the next state), and the next trial starts from a fresh initial state.

mod agent;
mod episodes;
mod run;

pub use agent::{Agent, TabularAgent};
pub use episodes::{Episodes, LearningResult, TabularLearner};
pub use run::{Trials, run_trials};
