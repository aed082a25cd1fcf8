//! Observers: how solvers and learning runs report progress without printing, and how a
//! caller stops them.
//!
//! A solver calls the [`Observer`] methods as it runs; every method has a default that ignores
//! the report and lets the run go on, so an observer implements only what it needs. Each
//! method returns a [`ControlFlow`]: `Break` stops the solver after the iteration, step or
//! trial just reported, and the result says `Termination::Stopped`.
//! Progress bars, convergence traces, CSV writers, time budgets ([`Deadline`]) and Ctrl-C
//! handling ([`StopFlag`]) are observers; solvers themselves never print. Two observers run
//! side by side as a pair `(a, b)`.

use std::ops::ControlFlow;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use serde::Serialize;

/// What happened in one trial (episode) of a learning run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[non_exhaustive]
pub struct TrialSummary {
    /// Index of the trial, from 0.
    pub trial: usize,
    /// Steps taken.
    pub steps: usize,
    /// Sum of the rewards.
    pub total_reward: f64,
    /// `Σ_k γ^k r_{k+1}` from the initial state of the trial.
    pub discounted_return: f64,
    /// The trial ended in a terminal state.
    pub terminated: bool,
    /// The trial was cut by the step limit.
    pub truncated: bool,
}

impl TrialSummary {
    /// The summary of trial `trial` before its first step (from a terminal state if
    /// `terminated`).
    pub fn start(trial: usize, terminated: bool) -> Self {
        TrialSummary {
            trial,
            steps: 0,
            total_reward: 0.0,
            discounted_return: 0.0,
            terminated,
            truncated: false,
        }
    }
}

/// What one iteration of a solver reports: its index (from 1) and the quantities that solver
/// measures, by name; the first is the one its stopping rule looks at.
///
/// | solver | quantities |
/// |---|---|
/// | Q-iteration, value iteration, policy evaluation, fitted QI, finite horizon | `residual` |
/// | modified policy iteration, relative value iteration | `variation` (span of the change) |
/// | policy iteration, approximate policy iteration | `policy_changes` |
/// | LSPI | `residual` (`‖θ_{k+1} − θ_k‖∞`), `policy_changes` |
/// | exhaustive policy search | `best_return`, `policies_scored` |
/// | cross-entropy policy search | `spread`, `best_score`, `threshold` |
///
/// ```
/// use rlcontrol::observe::Iteration;
/// let record = Iteration::new(3, &[("residual", 0.5), ("policy_changes", 2.0)]);
/// assert_eq!((record.index, record.value(), record.name()), (3, 0.5, "residual"));
/// assert_eq!(record.get("policy_changes"), Some(2.0));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Iteration<'a> {
    /// The iteration, from 1.
    pub index: usize,
    /// The named quantities of the iteration; the first is the one the solver stops on.
    pub quantities: &'a [(&'static str, f64)],
}

impl<'a> Iteration<'a> {
    /// The report of iteration `index` with `quantities` (at least one).
    pub fn new(index: usize, quantities: &'a [(&'static str, f64)]) -> Self {
        Iteration { index, quantities }
    }

    /// The quantity the solver stops on (the first): the residual of Q-iteration, the spread
    /// of cross-entropy policy search; NaN if there is none.
    pub fn value(&self) -> f64 {
        self.quantities.first().map_or(f64::NAN, |q| q.1)
    }

    /// The name of [`Iteration::value`].
    pub fn name(&self) -> &'static str {
        self.quantities.first().map_or("", |q| q.0)
    }

    /// The quantity called `name`, if the solver reports it.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.quantities
            .iter()
            .find(|(n, _)| *n == name)
            .map(|q| q.1)
    }
}

/// Receives progress reports from solvers and may stop them.
pub trait Observer {
    /// An iteration of an iterative solver ended ([`Iteration`]: its index from 1 and the
    /// solver's named quantities, such as `‖Q_ℓ − Q_{ℓ−1}‖∞` for Q-iteration).
    fn on_iteration(&mut self, iteration: &Iteration<'_>) -> ControlFlow<()> {
        let _ = iteration;
        ControlFlow::Continue(())
    }

    /// An inner iteration of a nested solver ended: a sweep of the policy evaluation inside
    /// policy iteration, a fitted evaluation sweep inside approximate policy iteration. Lets
    /// an observer stop a long outer iteration.
    fn on_inner_iteration(&mut self, iteration: &Iteration<'_>) -> ControlFlow<()> {
        let _ = iteration;
        ControlFlow::Continue(())
    }

    /// Step `step` (from 0) of the current trial of a learning run earned `reward`.
    fn on_step(&mut self, step: usize, reward: f64) -> ControlFlow<()> {
        let _ = (step, reward);
        ControlFlow::Continue(())
    }

    /// A trial of a learning run ended.
    fn on_trial_end(&mut self, summary: &TrialSummary) -> ControlFlow<()> {
        let _ = summary;
        ControlFlow::Continue(())
    }
}

impl<O: Observer + ?Sized> Observer for &mut O {
    fn on_iteration(&mut self, iteration: &Iteration<'_>) -> ControlFlow<()> {
        (**self).on_iteration(iteration)
    }

    fn on_inner_iteration(&mut self, iteration: &Iteration<'_>) -> ControlFlow<()> {
        (**self).on_inner_iteration(iteration)
    }

    fn on_step(&mut self, step: usize, reward: f64) -> ControlFlow<()> {
        (**self).on_step(step, reward)
    }

    fn on_trial_end(&mut self, summary: &TrialSummary) -> ControlFlow<()> {
        (**self).on_trial_end(summary)
    }
}

impl<O: Observer + ?Sized> Observer for Box<O> {
    fn on_iteration(&mut self, iteration: &Iteration<'_>) -> ControlFlow<()> {
        (**self).on_iteration(iteration)
    }

    fn on_inner_iteration(&mut self, iteration: &Iteration<'_>) -> ControlFlow<()> {
        (**self).on_inner_iteration(iteration)
    }

    fn on_step(&mut self, step: usize, reward: f64) -> ControlFlow<()> {
        (**self).on_step(step, reward)
    }

    fn on_trial_end(&mut self, summary: &TrialSummary) -> ControlFlow<()> {
        (**self).on_trial_end(summary)
    }
}

/// Both observers see every report; the run stops when either asks.
impl<A: Observer, B: Observer> Observer for (A, B) {
    fn on_iteration(&mut self, iteration: &Iteration<'_>) -> ControlFlow<()> {
        let first = self.0.on_iteration(iteration);
        let second = self.1.on_iteration(iteration);
        either(first, second)
    }

    fn on_inner_iteration(&mut self, iteration: &Iteration<'_>) -> ControlFlow<()> {
        let first = self.0.on_inner_iteration(iteration);
        let second = self.1.on_inner_iteration(iteration);
        either(first, second)
    }

    fn on_step(&mut self, step: usize, reward: f64) -> ControlFlow<()> {
        let first = self.0.on_step(step, reward);
        let second = self.1.on_step(step, reward);
        either(first, second)
    }

    fn on_trial_end(&mut self, summary: &TrialSummary) -> ControlFlow<()> {
        let first = self.0.on_trial_end(summary);
        let second = self.1.on_trial_end(summary);
        either(first, second)
    }
}

fn either(a: ControlFlow<()>, b: ControlFlow<()>) -> ControlFlow<()> {
    if a.is_break() || b.is_break() {
        ControlFlow::Break(())
    } else {
        ControlFlow::Continue(())
    }
}

/// The observer that ignores everything.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoObserver;

impl Observer for NoObserver {}

/// Records every iteration as `(index, value)` (the quantity the solver stops on); handy in
/// tests and notebooks.
#[derive(Debug, Clone, Default)]
pub struct IterationLog {
    /// The reports, in order.
    pub iterations: Vec<(usize, f64)>,
}

impl Observer for IterationLog {
    fn on_iteration(&mut self, iteration: &Iteration<'_>) -> ControlFlow<()> {
        self.iterations.push((iteration.index, iteration.value()));
        ControlFlow::Continue(())
    }
}

/// Stops the run once a shared flag is set — from a Ctrl-C handler, another thread, or a
/// Python signal check. Checked at every report, so a run stops within one step or iteration.
///
/// ```
/// use rlcontrol::observe::{Iteration, Observer, StopFlag};
/// let flag = StopFlag::new();
/// let mut observer = flag.clone();
/// assert!(observer.on_iteration(&Iteration::new(1, &[("residual", 0.5)])).is_continue());
/// flag.stop();
/// assert!(observer.on_iteration(&Iteration::new(2, &[("residual", 0.25)])).is_break());
/// ```
#[derive(Debug, Clone, Default)]
pub struct StopFlag(Arc<AtomicBool>);

impl StopFlag {
    /// A flag that is not set.
    pub fn new() -> Self {
        StopFlag::default()
    }

    /// Sets the flag: every observer sharing it stops its run.
    pub fn stop(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    /// Whether the flag is set.
    pub fn is_stopped(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }

    fn flow(&self) -> ControlFlow<()> {
        if self.is_stopped() {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }
}

impl Observer for StopFlag {
    fn on_iteration(&mut self, _: &Iteration<'_>) -> ControlFlow<()> {
        self.flow()
    }

    fn on_inner_iteration(&mut self, _: &Iteration<'_>) -> ControlFlow<()> {
        self.flow()
    }

    fn on_step(&mut self, _: usize, _: f64) -> ControlFlow<()> {
        self.flow()
    }

    fn on_trial_end(&mut self, _: &TrialSummary) -> ControlFlow<()> {
        self.flow()
    }
}

/// Stops the run once a time budget is spent (checked at every iteration and trial, and every
/// 1024 steps).
#[derive(Debug, Clone, Copy)]
pub struct Deadline {
    end: Instant,
    steps: u32,
}

impl Deadline {
    /// A budget of `budget` from now.
    pub fn after(budget: Duration) -> Self {
        Deadline {
            end: Instant::now() + budget,
            steps: 0,
        }
    }

    fn flow(&self) -> ControlFlow<()> {
        if Instant::now() >= self.end {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }
}

impl Observer for Deadline {
    fn on_iteration(&mut self, _: &Iteration<'_>) -> ControlFlow<()> {
        self.flow()
    }

    fn on_inner_iteration(&mut self, _: &Iteration<'_>) -> ControlFlow<()> {
        self.flow()
    }

    fn on_step(&mut self, _: usize, _: f64) -> ControlFlow<()> {
        self.steps = self.steps.wrapping_add(1);
        if self.steps % 1024 == 0 {
            self.flow()
        } else {
            ControlFlow::Continue(())
        }
    }

    fn on_trial_end(&mut self, _: &TrialSummary) -> ControlFlow<()> {
        self.flow()
    }
}
