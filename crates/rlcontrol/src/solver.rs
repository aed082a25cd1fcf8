//! The solver protocol every algorithm of the library follows.
//!
//! A solver is a struct of settings (serde-readable, with [`Default`]s) that is validated once
//! ([`Settings::check`](crate::validate::Settings::check)) and then run on a *problem* — a
//! finite MDP, a system, a batch of samples — by [`Solver::solve`] or
//! [`Solver::solve_observed`]. The result holds the solution, its history (residuals per
//! iteration or summaries per trial), the cost counts and a [`Termination`] saying how the run
//! ended. An [`Observer`] passed to `solve_observed` sees every iteration or trial and can stop
//! the run early; the result then says [`Termination::Stopped`].
//!
//! ```
//! use rlcontrol::prelude::*;
//! use std::ops::ControlFlow;
//!
//! // Stop Q-iteration after its second iteration.
//! struct StopAfterTwo;
//! impl Observer for StopAfterTwo {
//!     fn on_iteration(&mut self, iteration: &Iteration<'_>) -> ControlFlow<()> {
//!         if iteration.index == 2 { ControlFlow::Break(()) } else { ControlFlow::Continue(()) }
//!     }
//! }
//! let robot = rlcontrol::systems::cleaning_robot();
//! let result = QIteration::default().solve_observed(&robot, &mut StopAfterTwo).unwrap();
//! assert_eq!((result.iterations, result.termination), (2, Termination::Stopped));
//! ```

use serde::{Serialize, Serializer};

use crate::error::Result;
use crate::observe::{NoObserver, Observer};

/// A validated algorithm that solves problems of type `P`.
pub trait Solver<P: ?Sized> {
    /// What a run returns: the solution, its history, cost counts and a [`Termination`].
    type Output;

    /// Runs the solver on `problem`, reporting every iteration or trial to `observer`, which
    /// may stop the run ([`Termination::Stopped`]).
    fn solve_observed(&self, problem: &P, observer: &mut dyn Observer) -> Result<Self::Output>;

    /// Runs the solver on `problem` without an observer.
    fn solve(&self, problem: &P) -> Result<Self::Output> {
        self.solve_observed(problem, &mut NoObserver)
    }
}

/// How an iterative solver ended.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Termination {
    /// The stopping criterion was met.
    Converged,
    /// The iteration (or sweep, or trial) limit was reached first.
    IterationLimit,
    /// The iterates cycle between nearby solutions: they came back within the tolerance of
    /// the iterate `period` iterations before.
    Oscillating {
        /// The length of the cycle.
        period: usize,
        /// The largest change between consecutive iterates within the cycle.
        amplitude: f64,
    },
    /// The iterates became non-finite or grew beyond what any true value can reach; the
    /// result keeps the last iterate before it happened.
    Diverged,
    /// An observer asked the solver to stop (a time budget, Ctrl-C, early stopping).
    Stopped,
}

impl Termination {
    /// The name of the variant, as written in JSON output: `converged`, `iteration-limit`,
    /// `oscillating`, `diverged` or `stopped`.
    pub fn name(&self) -> &'static str {
        match self {
            Termination::Converged => "converged",
            Termination::IterationLimit => "iteration-limit",
            Termination::Oscillating { .. } => "oscillating",
            Termination::Diverged => "diverged",
            Termination::Stopped => "stopped",
        }
    }

    /// Whether the stopping criterion was met.
    pub fn is_converged(&self) -> bool {
        matches!(self, Termination::Converged)
    }

    /// The period of an oscillation.
    pub fn period(&self) -> Option<usize> {
        match self {
            Termination::Oscillating { period, .. } => Some(*period),
            _ => None,
        }
    }

    /// The amplitude of an oscillation.
    pub fn amplitude(&self) -> Option<f64> {
        match self {
            Termination::Oscillating { amplitude, .. } => Some(*amplitude),
            _ => None,
        }
    }
}

impl std::fmt::Display for Termination {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Termination::IterationLimit => "iteration limit",
            other => other.name(),
        })
    }
}

/// Serialized as its [name](Termination::name); the details of an oscillation are reported
/// beside it by the results that have one.
impl Serialize for Termination {
    fn serialize<S: Serializer>(&self, serializer: S) -> std::result::Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

/// Whether work runs on rayon's thread pool or on the calling thread. Both give bit-identical
/// results.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, serde::Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum Parallelism {
    /// Blocks of work on rayon's pool (size it with `rayon::ThreadPoolBuilder`).
    #[default]
    Rayon,
    /// One thread.
    Sequential,
}
