//! The observer of a run on a Python environment: it stops the library's learning loop after
//! the step at which the environment raised or Ctrl-C was pressed, calls the Python layer's
//! per-episode callback (SB3's convention: `False` stops the run) and ends the run at the end
//! of the episode in which a step budget (`total_timesteps`) is reached.

use std::ops::ControlFlow;

use pyo3::prelude::*;
use pyo3::types::PyBool;
use rlcontrol::observe::{Observer, TrialSummary};

use super::Shared;

/// Why a run ended before its last trial (a Python exception is raised instead).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Stop {
    /// The callback returned `False`.
    Callback,
    /// The step budget was reached.
    Budget,
}

impl Stop {
    /// The name the Python layer sees (`stopped_by`).
    pub(crate) fn name(self) -> &'static str {
        match self {
            Stop::Callback => "callback",
            Stop::Budget => "total_timesteps",
        }
    }
}

/// Stops the loop on an exception or Ctrl-C; with a callback and a budget, after the episodes
/// they end.
pub(crate) struct Watch {
    progress: Shared,
    /// Called after every episode as `(episode, return, length, terminated, truncated)`.
    on_episode: Option<Py<PyAny>>,
    /// The run ends after the episode in which this many steps are reached.
    budget: Option<u64>,
    /// Steps of the episodes ended so far.
    steps: u64,
    stopped: Option<Stop>,
}

impl Watch {
    /// The observer of the run whose progress is `progress`, with the optional per-episode
    /// callback and step budget.
    pub(crate) fn new(
        progress: Shared,
        on_episode: Option<Py<PyAny>>,
        budget: Option<u64>,
    ) -> Self {
        Watch {
            progress,
            on_episode,
            budget,
            steps: 0,
            stopped: None,
        }
    }

    /// Why the run ended early, if it did (not by an exception).
    pub(crate) fn stopped(&self) -> Option<Stop> {
        self.stopped
    }

    fn check(&mut self) -> ControlFlow<()> {
        if let Err(error) = Python::attach(|py| py.check_signals()) {
            self.progress.fail(error);
        }
        if self.progress.failed() {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }

    /// Calls the callback with the episode just ended; `Break` when it returned `False` or
    /// raised (the exception is kept).
    fn call_back(&mut self, summary: &TrialSummary) -> ControlFlow<()> {
        let Some(callback) = &self.on_episode else {
            return ControlFlow::Continue(());
        };
        let stop = Python::attach(|py| {
            let arguments = (
                summary.trial,
                summary.total_reward,
                summary.steps,
                summary.terminated,
                summary.truncated,
            );
            match callback.call1(py, arguments) {
                Ok(answer) => Ok(answer.bind(py).cast::<PyBool>().is_ok_and(|b| !b.is_true())),
                Err(error) => Err(error),
            }
        });
        match stop {
            Ok(false) => ControlFlow::Continue(()),
            Ok(true) => {
                self.stopped = Some(Stop::Callback);
                ControlFlow::Break(())
            }
            Err(error) => {
                self.progress.fail(error);
                ControlFlow::Break(())
            }
        }
    }
}

impl Observer for Watch {
    fn on_step(&mut self, _: usize, _: f64) -> ControlFlow<()> {
        self.check()
    }

    /// After the episode: the exception or Ctrl-C, then the callback, then the budget.
    fn on_trial_end(&mut self, summary: &TrialSummary) -> ControlFlow<()> {
        self.check()?;
        self.steps += summary.steps as u64;
        self.call_back(summary)?;
        if self.budget.is_some_and(|budget| self.steps >= budget) {
            self.stopped = Some(Stop::Budget);
            return ControlFlow::Break(());
        }
        ControlFlow::Continue(())
    }
}
