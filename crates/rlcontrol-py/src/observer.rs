//! Running a solver with the interpreter released, while still honouring Ctrl-C.
//!
//! [`run_detached`] runs a solve with the thread detached from the interpreter (other Python
//! threads run meanwhile) and a [`Watcher`] as its observer. At most every
//! [`CHECK_INTERVAL`] of wall time the watcher re-attaches and runs the interpreter's signal
//! handlers; a pending `KeyboardInterrupt` (or any exception a handler raises) stops the
//! solver cleanly at its next report, and is raised once the solver has returned. An
//! optional Python callback sees every iteration (or step) as `(iteration, residual)` and
//! stops the run by returning `False`; an exception it raises is raised in the same way.

use std::ops::ControlFlow;
use std::time::{Duration, Instant};

use pyo3::prelude::*;
use pyo3::types::PyBool;
use rlcontrol::observe::{Iteration, Observer, TrialSummary};

/// How often the watcher runs the signal handlers at most.
pub(crate) const CHECK_INTERVAL: Duration = Duration::from_millis(20);

/// The observer of a solve run from Python.
pub(crate) struct Watcher {
    callback: Option<Py<PyAny>>,
    last_check: Instant,
    error: Option<PyErr>,
}

impl Watcher {
    /// A watcher calling `callback` (if any) at every iteration.
    pub(crate) fn new(callback: Option<Py<PyAny>>) -> Self {
        Watcher {
            callback,
            last_check: Instant::now(),
            error: None,
        }
    }

    /// Runs the signal handlers if the interval has passed.
    fn check_signals(&mut self, py: Python<'_>) -> ControlFlow<()> {
        let now = Instant::now();
        if now.duration_since(self.last_check) < CHECK_INTERVAL {
            return ControlFlow::Continue(());
        }
        self.last_check = now;
        match py.check_signals() {
            Ok(()) => ControlFlow::Continue(()),
            Err(e) => {
                self.error = Some(e);
                ControlFlow::Break(())
            }
        }
    }

    /// A report without a value for the callback: only the signals are checked.
    pub(crate) fn quiet(&mut self) -> ControlFlow<()> {
        if self.error.is_some() {
            return ControlFlow::Break(());
        }
        if Instant::now().duration_since(self.last_check) < CHECK_INTERVAL {
            return ControlFlow::Continue(());
        }
        Python::attach(|py| self.check_signals(py))
    }

    /// A report that the callback sees as `(index, value)`.
    pub(crate) fn report(&mut self, index: usize, value: f64) -> ControlFlow<()> {
        if self.error.is_some() {
            return ControlFlow::Break(());
        }
        let Some(callback) = self.callback.take() else {
            return self.quiet();
        };
        let flow = Python::attach(|py| {
            match callback.call1(py, (index, value)) {
                // `False` stops the run; anything else (None, True) lets it go on.
                Ok(answer) => {
                    let stop = answer.bind(py).cast::<PyBool>().is_ok_and(|b| !b.is_true());
                    if stop {
                        return ControlFlow::Break(());
                    }
                }
                Err(e) => {
                    self.error = Some(e);
                    return ControlFlow::Break(());
                }
            }
            self.check_signals(py)
        });
        self.callback = Some(callback);
        flow
    }

    /// The exception that stopped the run, if any.
    pub(crate) fn into_error(self) -> Option<PyErr> {
        self.error
    }
}

impl Observer for Watcher {
    /// The callback sees `(index, value)`: the iteration and the quantity the solver stops on.
    fn on_iteration(&mut self, iteration: &Iteration<'_>) -> ControlFlow<()> {
        self.report(iteration.index, iteration.value())
    }

    fn on_inner_iteration(&mut self, _: &Iteration<'_>) -> ControlFlow<()> {
        self.quiet()
    }

    fn on_step(&mut self, step: usize, reward: f64) -> ControlFlow<()> {
        self.report(step, reward)
    }

    fn on_trial_end(&mut self, _: &TrialSummary) -> ControlFlow<()> {
        self.quiet()
    }
}

/// Runs `solve` detached from the interpreter with a [`Watcher`] around `callback`; raises
/// the exception that stopped it (Ctrl-C, the callback's), else returns its result.
pub(crate) fn run_detached<T, F>(
    py: Python<'_>,
    callback: Option<Py<PyAny>>,
    solve: F,
) -> PyResult<rlcontrol::Result<T>>
where
    T: Send,
    F: FnOnce(&mut Watcher) -> rlcontrol::Result<T> + Send,
{
    if let Some(callback) = &callback
        && !callback.bind(py).is_callable()
    {
        let shown = callback
            .bind(py)
            .repr()
            .map(|r| r.to_string())
            .unwrap_or_default();
        return Err(crate::errors::invalid(
            py,
            format!("observer = {shown}: expected a callable f(index, value) or None"),
        ));
    }
    let mut watcher = Watcher::new(callback);
    let result = py.detach(|| solve(&mut watcher));
    match watcher.into_error() {
        Some(error) => Err(error),
        None => Ok(result),
    }
}
