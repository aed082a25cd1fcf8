//! Independent seeded runs in parallel, with their trials reported to one observer.
//!
//! Run `i` gets the seed `derive_seed(master, i)`; runs share nothing and their results are
//! collected in run order, so the outcome is bit-identical whatever the number of threads.
//! The runs execute on rayon's pool while the calling thread forwards every finished trial to
//! the observer; when the observer asks to stop, every run stops after its current trial. The
//! reports travel through a bounded channel, so the runs are never more than a few trials
//! ahead of the observer.

use std::ops::ControlFlow;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;

use rayon::prelude::*;

use crate::error::Result;
use crate::observe::{Observer, TrialSummary};

/// Reports that may wait for the observer before the runs block.
const REPORTS_IN_FLIGHT: usize = 64;

/// Where the runs send their reports: a bounded channel to the observer's thread, or an
/// unbounded one read when the runs are done.
enum Sender {
    Bounded(mpsc::SyncSender<TrialSummary>),
    Unbounded(mpsc::Sender<TrialSummary>),
}

/// What a run uses to report its trials and to learn that it should stop.
pub(crate) struct Reporter<'a> {
    sender: Sender,
    stop: &'a AtomicBool,
}

impl Reporter<'_> {
    /// Reports a finished trial; `Break` when the runs should stop.
    pub(crate) fn trial_end(&self, summary: &TrialSummary) -> ControlFlow<()> {
        // The receiver lives until every run has returned.
        let _ = match &self.sender {
            Sender::Bounded(sender) => sender.send(*summary),
            Sender::Unbounded(sender) => sender.send(*summary),
        };
        if self.stop.load(Ordering::Relaxed) {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }
}

/// Runs `run(i, reporter)` for `i < count` in parallel and returns the results in run order,
/// and whether the observer stopped the runs.
///
/// Called from inside rayon's pool (a nested experiment), the runs still execute in parallel
/// but the trials are reported to the observer only when all runs are done, and it cannot
/// stop them: the calling worker must not block waiting for reports that other workers
/// would have to produce.
pub(crate) fn parallel_runs<T: Send>(
    count: usize,
    observer: &mut dyn Observer,
    run: impl Fn(usize, &Reporter<'_>) -> Result<T> + Sync,
) -> Result<(Vec<T>, bool)> {
    let stop = AtomicBool::new(false);
    if rayon::current_thread_index().is_some() {
        // Every report is kept until the runs are done: the channel must not block.
        let (sender, receiver) = mpsc::channel();
        let reporter = Reporter {
            sender: Sender::Unbounded(sender),
            stop: &stop,
        };
        let results = (0..count)
            .into_par_iter()
            .map(|i| run(i, &reporter))
            .collect::<Result<Vec<T>>>();
        drop(reporter);
        for summary in receiver {
            let _ = observer.on_trial_end(&summary);
        }
        return Ok((results?, false));
    }
    std::thread::scope(|scope| {
        let (sender, receiver) = mpsc::sync_channel(REPORTS_IN_FLIGHT);
        let (stop, run) = (&stop, &run);
        let worker = scope.spawn(move || {
            let reporter = Reporter {
                sender: Sender::Bounded(sender),
                stop,
            };
            (0..count)
                .into_par_iter()
                .map(|i| run(i, &reporter))
                .collect::<Result<Vec<T>>>()
        });
        for summary in receiver {
            if observer.on_trial_end(&summary).is_break() {
                stop.store(true, Ordering::Relaxed);
            }
        }
        let results = match worker.join() {
            Ok(results) => results,
            Err(panic) => std::panic::resume_unwind(panic),
        };
        Ok((results?, stop.load(Ordering::Relaxed)))
    })
}
