//! Progress on the terminal and Ctrl-C: observers that drive indicatif bars and stop the
//! solvers when the user interrupts.
//!
//! Every observer of the command line checks the process-wide [`interruption`] flag, which
//! the Ctrl-C handler installed by `main` sets: the running solver or experiment then stops
//! after its current iteration or trial and reports `stopped`.

use std::ops::ControlFlow;
use std::sync::OnceLock;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rlcontrol::observe::{Observer, StopFlag, TrialSummary};

/// The flag the Ctrl-C handler sets.
pub fn interruption() -> &'static StopFlag {
    static FLAG: OnceLock<StopFlag> = OnceLock::new();
    FLAG.get_or_init(StopFlag::new)
}

fn interrupted() -> ControlFlow<()> {
    if interruption().is_stopped() {
        ControlFlow::Break(())
    } else {
        ControlFlow::Continue(())
    }
}

/// A spinner on standard error showing the iteration and its residual. It draws nothing when
/// standard error is not a terminal, so piped and JSON output stay clean.
pub struct Spinner {
    bar: ProgressBar,
    label: &'static str,
}

impl Spinner {
    /// A spinner for a solver whose residual is called `label`.
    pub fn new(label: &'static str) -> Self {
        let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
        bar.set_style(
            ProgressStyle::with_template("{spinner} {elapsed_precise} {msg}")
                .expect("valid template"),
        );
        Spinner { bar, label }
    }

    /// Removes the spinner from the terminal.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

impl Observer for Spinner {
    fn on_iteration(&mut self, iteration: usize, residual: f64) -> ControlFlow<()> {
        self.bar.set_message(format!(
            "iteration {iteration}, {} {residual:.3e}",
            self.label
        ));
        self.bar.tick();
        interrupted()
    }

    fn on_inner_iteration(&mut self, _: usize, _: f64) -> ControlFlow<()> {
        interrupted()
    }

    fn on_step(&mut self, _: usize, _: f64) -> ControlFlow<()> {
        interrupted()
    }
}

/// A bar over a known number of trials or steps, on standard error (hidden when it is not a
/// terminal): one tick per trial (or per step with [`Bar::per_step`]).
pub struct Bar {
    bar: ProgressBar,
    per_step: bool,
}

impl Bar {
    /// A bar over `total` trials.
    pub fn trials(total: u64, what: &str) -> Self {
        Bar {
            bar: step_bar(total, what),
            per_step: false,
        }
    }

    /// A bar over `total` steps.
    pub fn per_step(total: u64, what: &str) -> Self {
        Bar {
            bar: step_bar(total, what),
            per_step: true,
        }
    }

    /// Removes the bar from the terminal.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

impl Observer for Bar {
    fn on_iteration(&mut self, _: usize, _: f64) -> ControlFlow<()> {
        self.bar.inc(1);
        interrupted()
    }

    fn on_inner_iteration(&mut self, _: usize, _: f64) -> ControlFlow<()> {
        interrupted()
    }

    fn on_step(&mut self, _: usize, _: f64) -> ControlFlow<()> {
        if self.per_step {
            self.bar.inc(1);
        }
        interrupted()
    }

    fn on_trial_end(&mut self, _: &TrialSummary) -> ControlFlow<()> {
        if !self.per_step {
            self.bar.inc(1);
        }
        interrupted()
    }
}

/// A bar over a known number of steps, on standard error (hidden when it is not a terminal).
pub fn step_bar(steps: u64, what: &str) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(Some(steps), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template(&format!("{what} {{bar:40}} {{pos}}/{{len}} {{eta}}"))
            .expect("valid template"),
    );
    bar
}
