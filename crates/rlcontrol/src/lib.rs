//! # rlcontrol
//!
//! Reinforcement learning and dynamic programming for control: exact dynamic programming on
//! finite MDPs, model-free classical RL, and approximate DP/RL for continuous-state control
//! problems (the DC motor, the inverted-pendulum swing-up), following the numbering of the
//! lecture notes (Alg. 3.1, Ex. 5.1, Table 4.1, ...).
//!
//! ## One protocol
//!
//! Every algorithm is a struct of settings (serde-readable, with defaults) validated once
//! ([`validate::Settings`]) and run on a problem by [`Solver::solve`] or
//! [`Solver::solve_observed`]; the result holds the solution, its history, the cost counts and
//! a [`Termination`]. An [`observe::Observer`] sees every iteration, step or trial and may stop
//! the run (a time budget, Ctrl-C). `use rlcontrol::prelude::*;` brings the common names.
//!
//! ## Layers
//!
//! Modules only use the modules below them (a test checks it):
//!
//! | layer | modules | what they hold |
//! |---|---|---|
//! | reference | [`reference`](mod@reference) | the literature's results and the checks that reproduce them |
//! | experiments | [`experiment`] | experiment files, seeded runs in parallel, results and writers |
//! | online | [`online`] | actor-critic, online LSPI |
//! | offline | [`offline`] | fuzzy Q-iteration, fitted Q-iteration, LSTD-Q/LSPI, fitted policy iteration, cross-entropy policy search |
//! | solvers | [`dp`], [`mc`], [`td`] | exact DP and planning; Monte Carlo; TD learning for tables and approximators |
//! | running | [`learning`], [`eval`], [`files`] | the learning loop; returns, rollouts, statistics; file formats |
//! | parts | [`tabular`], [`approx`], [`explore`], [`systems`] | Q-tables; bases and regressors; exploration and schedules; the built-in systems |
//! | problems | [`mdp`] | spaces, transitions, systems, finite MDPs, environments |
//! | protocol | [`solver`] | the [`Solver`] trait, [`Termination`], [`solver::Parallelism`] |
//! | vocabulary | [`error`], [`random`], [`numeric`], [`validate`], [`memory`], [`observe`], [`data`] | errors, seeded generators, small numerics, setting checks, sizes against the memory, observers, samples |
//!
//! ```
//! use rlcontrol::prelude::*;
//! use rlcontrol::systems::cleaning_robot;
//!
//! let robot = cleaning_robot(); // γ = 0.5
//! let result = QIteration::default().solve(&robot).unwrap();
//! assert_eq!(result.q.state_values(), vec![0.0, 1.0, 1.25, 2.5, 5.0, 0.0]);
//! assert_eq!(result.q.greedy_policy()[1..5], [0, 1, 1, 1]); // left in 1, right elsewhere
//! assert_eq!(result.termination, Termination::Converged);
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
pub mod memory;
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
    pub use crate::dp::{
        FiniteHorizon, ModifiedPolicyIteration, OptimisticPlanning, PolicyEvaluation,
        PolicyIteration, PolicySearch, QIteration, RelativeValueIteration, StochasticPlanning,
        ValueIteration,
    };
    pub use crate::error::{Error, Result};
    pub use crate::explore::{Exploration, Schedule};
    pub use crate::learning::{Agent, TabularAgent};
    pub use crate::mdp::{DiscreteActions, Environment, FiniteMdp, System, Transition};
    pub use crate::observe::{Iteration, NoObserver, Observer, TrialSummary};
    pub use crate::offline::{CrossEntropyPolicySearch, FittedQIteration, FuzzyQIteration, Lspi};
    pub use crate::solver::{Parallelism, Solver, Termination};
    pub use crate::tabular::QTable;
    pub use crate::validate::Settings;
}

/// The README's Rust examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeDoctests;
