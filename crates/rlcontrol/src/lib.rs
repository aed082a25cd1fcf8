//! # rlcontrol
//!
//! Reinforcement learning and dynamic programming for control: exact dynamic programming on
//! finite MDPs, and the systems (cleaning robot, gridworld, DC motor, pendulum swing-up, ...)
//! that the literature uses to teach and compare the methods.
//!
//! The layout puts problems on one side and solvers on the other:
//!
//! - [`mdp`]: spaces, [`mdp::Transition`], the [`mdp::System`] trait, the tabulated
//!   [`mdp::FiniteMdp`] and the online [`mdp::Environment`];
//! - [`systems`]: the built-in problems and the `name:key=value` catalog;
//! - [`files`]: finite MDPs from `.npz` (MDPToolbox layout) and JSON files;
//! - [`tabular`]: Q-tables and greedy policies;
//! - [`dp`]: Q-iteration, policy evaluation and iteration, policy search, optimistic planning;
//! - [`eval`]: returns, horizons and rollouts; [`observe`]: progress reports from solvers;
//! - [`reference`](mod@reference): the literature's reference results, recomputed and checked.
//!
//! ```
//! use rlcontrol::dp::QIteration;
//! use rlcontrol::systems::cleaning_robot;
//!
//! let robot = cleaning_robot(); // γ = 0.5
//! let result = QIteration::default().solve(&robot).unwrap();
//! assert_eq!(result.q.state_values(), vec![0.0, 1.0, 1.25, 2.5, 5.0, 0.0]);
//! assert_eq!(result.q.greedy_policy()[1..5], [0, 1, 1, 1]); // left in 1, right elsewhere
//! ```

#![deny(missing_docs)]

pub mod approx;
pub mod data;
pub mod dp;
pub mod error;
pub mod eval;
pub mod experiment;
pub mod explore;
pub mod files;
pub mod learning;
pub mod mc;
pub mod mdp;
pub mod numeric;
pub mod observe;
pub mod offline;
pub mod online;
pub mod random;
pub mod reference;
pub mod solver;
pub mod systems;
pub mod tabular;
pub mod td;
pub mod validate;

pub use error::{Error, ModelError, Result};
pub use solver::{Solver, Termination};

/// The names most programs need: `use rlcontrol::prelude::*;`.
pub mod prelude {
    pub use crate::approx::{Features, LinearQ, QApproximator, QRegressor};
    pub use crate::data::{Samples, SamplesRef, VectorState};
    pub use crate::dp::{OptimisticPlanning, PolicyEvaluation, PolicyIteration, PolicySearch, QIteration};
    pub use crate::error::{Error, Result};
    pub use crate::explore::{Exploration, Schedule};
    pub use crate::learning::{Agent, TabularAgent};
    pub use crate::mdp::{DiscreteActions, Environment, FiniteMdp, System, Transition};
    pub use crate::observe::{NoObserver, Observer, TrialSummary};
    pub use crate::offline::{FittedQIteration, FuzzyQIteration, Lspi};
    pub use crate::solver::{Parallelism, Solver, Termination};
    pub use crate::tabular::QTable;
    pub use crate::validate::Settings;
}

/// The README's Rust examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeDoctests;
