//! Progress on the terminal and Ctrl-C: observers that drive indicatif bars and stop the
//! solvers when the user interrupts.
//!
//! Every observer of the command line checks the process-wide [`interruption`] flag, which
//! the Ctrl-C handler installed by `main` sets: the running solver or experiment then stops
//! after its current iteration or trial and reports `stopped`.

use std::ops::ControlFlow;
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use indicatif::{HumanDuration, ProgressBar, ProgressDrawTarget, ProgressStyle};
use rlcontrol::observe::{Iteration, Observer, StopFlag, TrialSummary};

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
    fn on_iteration(&mut self, iteration: &Iteration<'_>) -> ControlFlow<()> {
        self.bar.set_message(format!(
            "iteration {}, {} {:.3e}",
            iteration.index,
            self.label,
            iteration.value()
        ));
        self.bar.tick();
        interrupted()
    }

    fn on_inner_iteration(&mut self, _: &Iteration<'_>) -> ControlFlow<()> {
        interrupted()
    }

    fn on_step(&mut self, _: usize, _: f64) -> ControlFlow<()> {
        interrupted()
    }
}

/// Runs longer than this (estimated from the first ticks) get a note saying how to make them
/// shorter.
const LONG_RUN: Duration = Duration::from_secs(10);

/// A bar over a known number of trials, steps or iterations, on standard error (hidden when it
/// is not a terminal): one tick per trial (or per step with [`Bar::per_step`], per iteration
/// with [`Bar::iterations`]). With [`Bar::with_hint`], a run estimated to take more than 10 s
/// prints one note, terminal or not, with the estimate and the hint.
pub struct Bar {
    bar: ProgressBar,
    per_step: bool,
    hint: Option<String>,
    start: Instant,
    /// When the first tick came.
    first_tick: Option<Instant>,
    /// Whether the total is a limit the run may stop before (iterations).
    limit: bool,
}

impl Bar {
    fn new(bar: ProgressBar, per_step: bool) -> Self {
        Bar {
            bar,
            per_step,
            hint: None,
            start: Instant::now(),
            first_tick: None,
            limit: false,
        }
    }

    /// A bar over `total` trials.
    pub fn trials(total: u64, what: &str) -> Self {
        Bar::new(step_bar(total, what), false)
    }

    /// A bar over `total` steps.
    pub fn per_step(total: u64, what: &str) -> Self {
        Bar::new(step_bar(total, what), true)
    }

    /// A bar over at most `limit` iterations of a solver (it may stop earlier), showing the
    /// residual called `label`; its estimate is that of all `limit` iterations.
    pub fn iterations(limit: u64, label: &'static str) -> Self {
        let bar = ProgressBar::with_draw_target(Some(limit), ProgressDrawTarget::stderr());
        bar.set_style(
            ProgressStyle::with_template(&format!(
                "iteration {{pos}}/{{len}} {{bar:30}} {label} {{msg}}, {{elapsed}} (at most {{eta}} more)"
            ))
            .expect("valid template"),
        );
        Bar {
            limit: true,
            ..Bar::new(bar, false)
        }
    }

    /// Prints `hint` (how to make the run shorter) once the run is estimated to take more
    /// than 10 s.
    pub fn with_hint(mut self, hint: impl Into<String>) -> Self {
        self.hint = Some(hint.into());
        self
    }

    /// Removes the bar from the terminal.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }

    fn tick(&mut self) -> ControlFlow<()> {
        self.bar.inc(1);
        let (done, total) = (self.bar.position(), self.bar.length().unwrap_or(0));
        let first = *self.first_tick.get_or_insert_with(Instant::now);
        if self.hint.is_some() && done >= 3 && done < total {
            // The pace from the first tick on (set-up such as a reference solve comes before
            // it), measured over at least two seconds.
            let pace = first.elapsed();
            if pace >= Duration::from_secs(2) {
                let setup = first.duration_since(self.start);
                let estimate = setup + pace.mul_f64((total - 1) as f64 / (done - 1) as f64);
                if estimate > LONG_RUN {
                    let hint = self.hint.take().unwrap_or_default();
                    let (takes, unit) = if self.limit {
                        ("up to", "iterations")
                    } else {
                        ("about", "done")
                    };
                    let line = format!(
                        "note: at this pace the run takes {takes} {} ({done} of {total} {unit} in {}); {hint}",
                        HumanDuration(estimate),
                        HumanDuration(self.start.elapsed())
                    );
                    self.bar.suspend(|| eprintln!("{line}"));
                }
            }
        }
        interrupted()
    }
}

impl Observer for Bar {
    fn on_iteration(&mut self, iteration: &Iteration<'_>) -> ControlFlow<()> {
        self.bar.set_message(format!("{:.3e}", iteration.value()));
        self.tick()
    }

    fn on_inner_iteration(&mut self, _: &Iteration<'_>) -> ControlFlow<()> {
        interrupted()
    }

    fn on_step(&mut self, _: usize, _: f64) -> ControlFlow<()> {
        if self.per_step {
            self.tick()
        } else {
            interrupted()
        }
    }

    fn on_trial_end(&mut self, _: &TrialSummary) -> ControlFlow<()> {
        if self.per_step {
            interrupted()
        } else {
            self.tick()
        }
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
