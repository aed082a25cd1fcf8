//! Observers: how solvers and learning runs report progress without printing.
//!
//! A solver calls the [`Observer`] methods as it runs; every method has a no-op default, so an
//! observer implements only what it needs. Progress bars, convergence traces and CSV writers
//! are observers; solvers themselves never print.

/// Receives progress reports from solvers.
pub trait Observer {
    /// Iteration `iteration` (from 1) of an iterative solver ended with `residual`
    /// (`‖Q_ℓ − Q_{ℓ−1}‖∞` for Q-iteration, the analogous quantity elsewhere).
    fn on_iteration(&mut self, iteration: usize, residual: f64) {
        let _ = (iteration, residual);
    }

    /// Step `step` (from 0) of the current trial of a learning run earned `reward`.
    fn on_step(&mut self, step: usize, reward: f64) {
        let _ = (step, reward);
    }

    /// A trial of a learning run ended.
    fn on_trial_end(&mut self, summary: &crate::learning::TrialSummary) {
        let _ = summary;
    }
}

/// The observer that ignores everything.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoObserver;

impl Observer for NoObserver {}

/// Records every `(iteration, residual)` report; handy in tests and notebooks.
#[derive(Debug, Clone, Default)]
pub struct IterationLog {
    /// The reports, in order.
    pub iterations: Vec<(usize, f64)>,
}

impl Observer for IterationLog {
    fn on_iteration(&mut self, iteration: usize, residual: f64) {
        self.iterations.push((iteration, residual));
    }
}
