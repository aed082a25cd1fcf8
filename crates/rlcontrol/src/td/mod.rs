//! Temporal-difference learning: Q-learning, SARSA, expected SARSA, Q(λ) and SARSA(λ) with
//! sparse eligibility traces, experience replay, Dyna-Q (tabular, and approximate with a learned
//! generalizing model), and learning from logged data.
//!
//! One implementation of each rule serves tables and approximators: a learner updates any
//! [`ActionValues`] — a [`QTable`](crate::tabular::QTable) (Alg. 5.1–6.4) or a linear
//! approximator [`LinearQ`](crate::approx::LinearQ) (Alg. 9.1, 9.2, 10.1, 10.2) — by
//! `θ ← θ + α δ ∇_θ Q(x,u)`. With one-hot features the approximate learners are the tabular
//! ones, bit for bit.
//!
//! Each learner is a struct of settings (serde-readable from experiment files) whose `agent`
//! (on a finite MDP) or `agent_with` (on any action-value function) method validates them and
//! returns a running [`Agent`](crate::learning::Agent) with its own seeded generator. A
//! terminal next state bootstraps 0; a truncated one bootstraps normally.
//!
//! ```
//! use rlcontrol::prelude::*;
//! use rlcontrol::learning::run_trials;
//! use rlcontrol::td::QLearning;
//! use std::ops::ControlFlow;
//!
//! let robot = rlcontrol::systems::cleaning_robot();
//! let mut agent = QLearning::default().agent(&robot, 1)?;
//! let mut env = Environment::new(robot, 100, 2);
//! run_trials(&mut env, &mut agent, 2000, &mut NoObserver, |_, _| ControlFlow::Continue(()));
//! assert_eq!(&agent.q().greedy_policy()[1..5], &[0, 1, 1, 1]);
//! # Ok::<(), rlcontrol::Error>(())
//! ```

mod approx_dyna;
mod core;
mod dyna;
mod logged;
mod q_learning;
mod replay;
mod sarsa;
mod traces;
mod values;

pub use approx_dyna::{
    ApproxDyna, ApproxDynaAgent, LearnedModel, PlanningActions, Prediction, TransitionModel,
};
pub use dyna::{DynaAgent, DynaModel, DynaQ, MAX_PLANNING_STEPS};
pub use logged::{LoggedLearning, LoggedRule};
pub use q_learning::{QLearning, QLearningAgent};
pub use replay::{ExperienceReplay, ReplayAgent, ReplayOrder, ReplayRule, ReplayUnit, ReplayWhen};
pub use sarsa::{ExpectedSarsa, ExpectedSarsaAgent, Sarsa, SarsaAgent};
pub use traces::{
    QLambda, QLambdaAgent, SarsaLambda, SarsaLambdaAgent, SparseTraces, TRACE_THRESHOLD, TraceKind,
};
pub use values::{ActionValues, FeatureCache};
