//! Progress reporting on the terminal: an [`Observer`] that drives an indicatif spinner.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rlcontrol::observe::Observer;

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
    fn on_iteration(&mut self, iteration: usize, residual: f64) {
        self.bar.set_message(format!(
            "iteration {iteration}, {} {residual:.3e}",
            self.label
        ));
        self.bar.tick();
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
