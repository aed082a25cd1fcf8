//! Measures of the final policy of online runs: what a run ends with, not the best it touched.
//! Per run, the greedy return of the final policy from the test state, whether it is within
//! the margin of the reference at the end and whether it stays within over the last 10% of the
//! trials, and the system's task criterion on the final rollout; per experiment, the final
//! return's mean and 95% interval over the runs, the fractions of runs within at the end and
//! staying within, and the runs meeting the task criterion. The first trial whose greedy
//! return touched the band (`reached_at_trial`) is kept as a secondary figure only: a run
//! that touches the band once and drifts away has it too.

use super::ControlRun;
use crate::eval::{MeanInterval, mean_interval};

/// The least greedy return within the fraction `within` of `reference` (`reference (1 − within)`
/// for a positive reference, `reference (1 + within)` for a negative one).
pub(crate) fn target(reference: f64, within: f64) -> f64 {
    reference * (1.0 + within.copysign(-reference))
}

/// The trials of the last 10% of `trials`, at least one: `⌈trials / 10⌉`.
pub fn last_tenth(trials: usize) -> usize {
    trials.div_ceil(10).max(1)
}

/// Whether the last value of the greedy-return curve `greedy` is at least `target`, and
/// whether every value of its last 10% of trials ([`last_tenth`]) is (both false for an
/// empty curve or a NaN).
pub(crate) fn band_at_end(greedy: &[f64], target: f64) -> (bool, bool) {
    let within = |v: &f64| *v >= target;
    let at_end = greedy.last().is_some_and(within);
    let tail = last_tenth(greedy.len()).min(greedy.len());
    let stays = !greedy.is_empty() && greedy[greedy.len() - tail..].iter().all(within);
    (at_end, stays)
}

/// The measures of an experiment's final policies over its runs.
pub(crate) struct Finals {
    /// Mean and 95% interval of the runs' final greedy returns.
    pub(crate) final_return: MeanInterval,
    /// Fraction of runs within the margin at the end.
    pub(crate) within_at_end: f64,
    /// Fraction of runs staying within over the last 10% of trials.
    pub(crate) staying_within: f64,
    /// Runs meeting the task criterion.
    pub(crate) meeting_task: usize,
}

/// The [`Finals`] of `runs` (NaN fractions for none).
pub(crate) fn finals(runs: &[ControlRun]) -> Finals {
    let fraction = |count: usize| count as f64 / runs.len() as f64;
    let returns: Vec<f64> = runs.iter().map(|r| r.final_return).collect();
    Finals {
        final_return: mean_interval(&returns),
        within_at_end: fraction(runs.iter().filter(|r| r.within_at_end).count()),
        staying_within: fraction(runs.iter().filter(|r| r.stays_within).count()),
        meeting_task: runs.iter().filter(|r| r.task.met).count(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_band_is_around_the_reference_on_either_side_of_zero() {
        assert!((target(-440.0, 0.05) + 462.0).abs() < 1e-12);
        assert!((target(0.4, 0.05) - 0.38).abs() < 1e-15);
        assert_eq!(
            (last_tenth(0), last_tenth(1), last_tenth(20), last_tenth(21)),
            (1, 1, 2, 3)
        );
    }

    #[test]
    fn a_run_that_touches_the_band_once_and_drifts_away_is_not_within_at_the_end() {
        let t = target(-440.97, 0.05);
        // Touches the band at trial 3, then drifts to −770.9 (the DC motor's measured
        // approximate Q-learning): the first touch is trial 3, yet not within at the end.
        let drifting = [
            -900.0, -600.0, -450.0, -520.0, -640.0, -700.0, -770.9, -770.9,
        ];
        assert_eq!(drifting.iter().position(|&v| v >= t), Some(2));
        assert_eq!(band_at_end(&drifting, t), (false, false));
        // Within at the last trial only, after leaving it in the last tenth: within at the
        // end, not staying (the last 10% of 20 trials are 2).
        let mut late = vec![-500.0; 18];
        late.extend([-470.0, -445.0]);
        assert_eq!(band_at_end(&late, t), (true, false));
        let mut stays = vec![-500.0; 18];
        stays.extend([-450.0, -445.0]);
        assert_eq!(band_at_end(&stays, t), (true, true));
        assert_eq!(band_at_end(&[], t), (false, false));
        assert_eq!(band_at_end(&[f64::NAN], t), (false, false));
    }

    fn run(final_return: f64, within_at_end: bool, stays_within: bool, met: bool) -> ControlRun {
        ControlRun {
            run: 0,
            seed: 0,
            greedy_return: vec![final_return],
            trial_return: vec![final_return],
            steps: vec![1.0],
            reached_at_trial: Some(1),
            reached_at_step: Some(1),
            mean_return: f64::NAN,
            trajectory: Default::default(),
            final_return,
            within_at_end,
            stays_within,
            task: crate::systems::TaskOutcome {
                met,
                detail: String::new(),
            },
            learned: None,
        }
    }

    #[test]
    fn an_experiment_counts_what_its_runs_end_with() {
        let runs = [
            run(-450.0, true, true, true),
            run(-460.0, true, false, false),
            run(-770.0, false, false, false),
            run(-441.0, true, true, true),
        ];
        let f = finals(&runs);
        assert_eq!(f.final_return.n, 4);
        assert!((f.final_return.mean + 530.25).abs() < 1e-12);
        assert!(f.final_return.lower < f.final_return.mean && f.final_return.upper > -441.0);
        assert_eq!(
            (f.within_at_end, f.staying_within, f.meeting_task),
            (0.75, 0.5, 2)
        );
        assert!(finals(&[]).within_at_end.is_nan());
    }
}
