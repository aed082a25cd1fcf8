//! Temporal-difference learning on finite MDPs (SPEC §5–§6): Q-learning, SARSA, expected
//! SARSA, Q(λ) and SARSA(λ) with sparse eligibility traces, experience replay, Dyna-Q.
//!
//! Each learner is a struct of settings (serde-readable from experiment files) whose `agent`
//! method validates them and returns a running [`Agent`](crate::learning::Agent) with its own
//! seeded generator. A terminal next state bootstraps 0; a truncated one bootstraps normally.

mod core;
mod dyna;
mod logged;
mod q_learning;
mod replay;
mod sarsa;
mod traces;

pub use dyna::{DynaAgent, DynaModel, DynaQ};
pub use logged::{LoggedLearning, LoggedRule};
pub use q_learning::{QLearning, QLearningAgent};
pub use replay::{ExperienceReplay, ReplayAgent, ReplayOrder, ReplayRule, ReplayUnit, ReplayWhen};
pub use sarsa::{ExpectedSarsa, ExpectedSarsaAgent, Sarsa, SarsaAgent};
pub use traces::{
    QLambda, QLambdaAgent, SarsaLambda, SarsaLambdaAgent, SparseTraces, TRACE_THRESHOLD, TraceKind,
};
