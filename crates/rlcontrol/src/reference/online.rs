//! Chapter 9: every online approximate learner — approximate Q-learning (Alg. 9.1), SARSA
//! (Alg. 9.2), actor-critic (Alg. 9.3), Q(λ) (Alg. 10.1), experience replay (Alg. 10.2) and
//! online LSPI — on the DC motor and on the pendulum swing-up, run as [`ControlExperiment`]s
//! from the files of `experiments/` against the fuzzy-Q-iteration reference; and the two
//! near-optimal references of the pendulum (fuzzy Q-iteration and optimistic planning, Alg. 3.6)
//! against each other. Per learner: the final greedy return against the reference's band, on
//! the pendulum the swing-up itself (a pendulum held part-way up can be within the band), and
//! the final policy against the best of its learning curve (a learner can reach the band and
//! lose it again). The learners' checks are statistical (the outcome depends on the runs'
//! random numbers) and take minutes; the references' check is exact.

use std::f64::consts::{FRAC_PI_2, PI};

use super::{Check, Content, Curve, Figure, Report, Source, experiment, number, wrong_kind};
use crate::approx::basis::TriangularGrid;
use crate::dp::{ClosedLoop, OptimisticPlanning};
use crate::error::Result;
use crate::eval::greedy_return;
use crate::experiment::{ControlExperiment, ControlResult, Experiment, TrajectoryRecord};
use crate::mdp::{DiscreteActions, System};
use crate::offline::{FuzzyQIteration, ModelBased};
use crate::solver::Solver;
use crate::systems::Pendulum;

const SECTION: &str = "§9 online approximate RL";

/// The experiment files, by name, with their text.
const FILES: &[(&str, &str)] = &[
    experiment_file!("online_dc_motor_approx_q_learning.toml"),
    experiment_file!("online_dc_motor_approx_sarsa.toml"),
    experiment_file!("online_dc_motor_approx_q_lambda.toml"),
    experiment_file!("online_dc_motor_approx_replay.toml"),
    experiment_file!("online_dc_motor_online_lspi.toml"),
    experiment_file!("online_dc_motor_actor_critic.toml"),
    experiment_file!("online_pendulum_approx_q_learning.toml"),
    experiment_file!("online_pendulum_approx_sarsa.toml"),
    experiment_file!("online_pendulum_approx_q_lambda.toml"),
    experiment_file!("online_pendulum_approx_replay.toml"),
    experiment_file!("online_pendulum_online_lspi.toml"),
    experiment_file!("online_pendulum_actor_critic.toml"),
];

/// Within this angle (rad) of upright the pendulum counts as up.
const UPRIGHT: f64 = 0.2;

/// The swing-up of one greedy trajectory: the first time (s) from which `|α| < 0.2` holds to
/// the end of the trajectory (the pendulum is up and stays up), `None` when it is not up at
/// the end.
fn stays_up(record: &TrajectoryRecord, sampling_time: f64) -> Option<f64> {
    let d = record.dimension.max(1);
    let angles: Vec<f64> = record.states.chunks(d).map(|x| x[0]).collect();
    let last_down = angles.iter().rposition(|a| a.abs() >= UPRIGHT);
    match last_down {
        None => Some(0.0),
        Some(k) if k + 1 < angles.len() => Some((k + 1) as f64 * sampling_time),
        Some(_) => None,
    }
}

/// The final greedy return against the reference: within the experiment's band? The computed
/// side leads with the final policies (return with its 95% interval, the system's task
/// criterion k/N, the runs within the band at the end and staying there); the first trial
/// that touched the band follows as a secondary figure. The band is the toolbox's own margin
/// (`within`), not a threshold of the notes.
fn return_check(config: &ControlExperiment, result: &ControlResult, name: &str) -> Check {
    let last = result.greedy_return.last().map_or(f64::NAN, |m| m.mean);
    let gap = (last - result.reference) / result.reference.abs() * 100.0;
    let margin = format!("{:.0}%", config.within * 100.0);
    let runs = result.runs.len();
    let count = |fraction: f64| (fraction * runs as f64).round() as usize;
    let touched = match &result.trials_to_reach {
        Some(t) => format!(
            "first touched the {margin} band at trial {} ({}/{runs} runs)",
            number(t.mean),
            result.runs_reaching,
        ),
        None => format!("never touched the {margin} band"),
    };
    let f = &result.final_return;
    Check::claim(
        SECTION,
        Source::Toolbox,
        format!("{name}: final greedy return"),
        format!(
            "{} [{}, {}] ({gap:+.1}%); task criterion {}/{runs}; within {margin} at the end \
             {}/{runs}, staying {}/{runs}; secondary: {touched}",
            number(last),
            number(f.lower),
            number(f.upper),
            result.runs_meeting_task,
            count(result.fraction_within_at_end),
            count(result.fraction_staying_within),
        ),
        format!(
            "within {margin} of the reference {} (the toolbox's own margin, not the notes')",
            number(result.reference)
        ),
        last >= result.reference * (1.0 + config.within),
    )
}

/// The pendulum's swing-up, part of the comparison: a policy that holds the pendulum still
/// part-way up can be within the return band, so every run's final greedy trajectory must end
/// up and stay up (`|α| < 0.2` rad to the end of the 3 s).
fn swing_up_check(result: &ControlResult, name: &str, sampling_time: f64) -> Check {
    let times: Vec<Option<f64>> = result
        .runs
        .iter()
        .map(|r| stays_up(&r.trajectory, sampling_time))
        .collect();
    let up: Vec<f64> = times.iter().flatten().copied().collect();
    let ends: Vec<String> = result
        .runs
        .iter()
        .filter(|r| stays_up(&r.trajectory, sampling_time).is_none())
        .map(|r| number(r.trajectory.final_state()[0]))
        .collect();
    let computed = if up.is_empty() {
        format!(
            "up in 0/{} runs; final angles {}",
            times.len(),
            ends.join(", ")
        )
    } else {
        format!(
            "up and staying up in {}/{} runs, from {:.2} s on average{}",
            up.len(),
            times.len(),
            up.iter().sum::<f64>() / up.len() as f64,
            if ends.is_empty() {
                String::new()
            } else {
                format!("; the others end at {} rad", ends.join(", "))
            }
        )
    };
    Check::claim(
        SECTION,
        Source::Toolbox,
        format!("{name}: swing-up"),
        computed,
        "swings up and stabilizes (|alpha| < 0.2 rad to the end, every run)",
        up.len() == times.len(),
    )
}

/// The final policy against the best one of the learning curve: a learner that reaches the
/// band and then loses it ends worse than it was.
fn degradation_check(config: &ControlExperiment, result: &ControlResult, name: &str) -> Check {
    let curve: Vec<f64> = result.greedy_return.iter().map(|m| m.mean).collect();
    let (best_at, best) =
        curve
            .iter()
            .copied()
            .enumerate()
            .fold((0, f64::NEG_INFINITY), |(at, best), (t, v)| {
                if v > best { (t, v) } else { (at, best) }
            });
    let last = curve.last().copied().unwrap_or(f64::NAN);
    let loss = (best - last) / best.abs() * 100.0;
    Check::claim(
        SECTION,
        Source::Toolbox,
        format!("{name}: final policy against the best of its curve"),
        format!(
            "best mean {} at trial {}, final {} ({loss:.1}% below the best, {:+.1}% from the reference)",
            number(best),
            best_at + 1,
            number(last),
            (last - result.reference) / result.reference.abs() * 100.0
        ),
        format!(
            "keeps what it learned (final within {:.0}% of its best)",
            config.within * 100.0
        ),
        last >= best - config.within * best.abs(),
    )
}

/// The two near-optimal references of the pendulum agree: fuzzy Q-iteration (Alg. 8.1) on a
/// 101 × 101 grid and optimistic planning (Alg. 3.6) holding each action for 10 steps,
/// n = 1000 expansions, both over 600 steps (3 s) from the test state. One exact check.
pub fn pendulum_references(progress: &mut dyn FnMut(&Check)) -> Result<Vec<Check>> {
    let mut report = Report::new(progress);
    pendulum_reference_check(&mut report)?;
    Ok(report.finish())
}

fn pendulum_reference_check(report: &mut Report<'_>) -> Result<()> {
    let pendulum = DiscreteActions::new(Pendulum::default(), vec![-3.0, 0.0, 3.0])?;
    let grid = TriangularGrid::uniform(&[-PI, -15.0 * PI], &[PI, 15.0 * PI], &[101, 101])?;
    let fuzzy = FuzzyQIteration {
        tolerance: 1e-8,
        max_iterations: 100_000,
        ..FuzzyQIteration::default()
    }
    .solve(&ModelBased {
        system: &pendulum,
        basis: grid,
    })?;
    let fuzzy_return = greedy_return(&pendulum, &fuzzy.q, pendulum.test_state(), 600);
    let planned = OptimisticPlanning {
        expansions: 1000,
        hold: 10,
    }
    .solve(&ClosedLoop {
        system: &pendulum,
        initial: pendulum.test_state(),
        steps: 600,
    })?;
    let end = planned.final_state;
    report.push(Check::new(
        SECTION,
        Source::Toolbox,
        "pendulum references: OP (hold 10, n = 1000) vs fuzzy QI 101x101",
        format!(
            "OP {} (ends at ({}, {})), fuzzy QI {}",
            number(planned.discounted_return),
            number(end[0]),
            number(end[1]),
            number(fuzzy_return)
        ),
        "the two near-optimal references agree within 1%, OP swings up",
        (planned.discounted_return - fuzzy_return).abs() <= 0.01 * fuzzy_return.abs()
            && end[0].abs() < FRAC_PI_2,
    ));
    Ok(())
}

/// The checks of chapter 9, reported to `progress` one by one.
pub fn checks(report: &mut Report<'_>) -> Result<()> {
    pendulum_reference_check(report)?;
    // The learners of a system share its fuzzy-Q-iteration reference: computed once per
    // (system, actions, reference, horizon), the result is that of `config.run`.
    let mut references: Vec<(String, f64)> = Vec::new();
    for &(file, text) in FILES {
        let Experiment::Control(config) = experiment((file, text))? else {
            return Err(wrong_kind(file, "an online experiment"));
        };
        let pendulum = config.system.starts_with("pendulum");
        let key = format!(
            "{} {:?} {:?} {}",
            config.system, config.actions, config.reference, config.evaluation_steps
        );
        let reference = match references.iter().find(|(k, _)| *k == key) {
            Some(&(_, value)) => value,
            None => {
                let value = config.run_block(0..0, None)?.1;
                references.push((key, value));
                value
            }
        };
        let (runs, _) = config.run_block(0..config.runs, Some(reference))?;
        let result = config.assemble(reference, runs);
        let name = file.trim_end_matches(".toml").trim_start_matches("online_");
        report.push(return_check(&config, &result, name));
        if pendulum {
            let sampling_time = Pendulum::default().sampling_time;
            report.push(swing_up_check(&result, name, sampling_time));
        }
        report.push(degradation_check(&config, &result, name));
        if report.wants_figures() {
            figures(report, &config, &result, name, pendulum);
        }
    }
    Ok(())
}

/// The learning curve of the greedy return with its band and the reference, and run 0's
/// final greedy trajectory from the test state.
fn figures(
    report: &mut Report<'_>,
    config: &ControlExperiment,
    result: &ControlResult,
    name: &str,
    pendulum: bool,
) {
    let id = name.replace('_', "-");
    let curve = Curve::learning(config.title(), &result.greedy_return);
    let level = Curve::level("reference (fuzzy Q-iteration)", &curve.x, result.reference);
    // The notes have no experiments in chapters 9-10: the reference line and the bands are
    // the toolbox's own.
    let task = "Not a figure of the notes: chapters 9-10 give the online algorithms without \
                an experiment. The reference line is the greedy return of the toolbox's \
                fuzzy-Q-iteration policy from the same state, the band its own margin.";
    report.figure(Figure::curves(
        format!("online-{id}-curve"),
        format!("{}: greedy return from [-π, 0] per trial", config.title()),
        format!(
            "{task} Mean over {} runs with its 95% interval; the greedy policy is evaluated \
             from the test state after every trial.",
            config.runs
        ),
        "greedy return",
        vec![curve, level],
    ));
    let Some(run) = result.runs.first() else {
        return;
    };
    let record = &run.trajectory;
    let sampling_time = if pendulum {
        Pendulum::default().sampling_time
    } else {
        crate::systems::DcMotor::default().sampling_time
    };
    let steps = record.actions.len();
    let d = record.dimension.max(1);
    let state = |k: usize| -> Vec<f64> {
        (0..steps)
            .map(|t| record.states[t * d + k.min(d - 1)])
            .collect()
    };
    let up = match stays_up(record, sampling_time) {
        Some(t) if pendulum => format!("up from {t:.2} s to the end"),
        None if pendulum => format!(
            "not up at the end (alpha = {} rad)",
            number(record.final_state()[0])
        ),
        _ => format!(
            "ends at ({}, {})",
            number(record.final_state()[0]),
            number(record.final_state()[d.min(2) - 1])
        ),
    };
    report.figure(Figure {
        id: format!("online-{id}-trajectory"),
        title: format!(
            "{}: {} of run 0's final policy",
            config.title(),
            if pendulum { "swing-up" } else { "trajectory" }
        ),
        caption: format!(
            "The greedy policy after the last trial from [-π, 0]: {up}. {}",
            if pendulum {
                "The motor is too weak to lift the pendulum directly: it swings it back and \
                 forth first (alpha = 0 is upright)."
            } else {
                ""
            }
        ),
        content: Content::Trajectory {
            time_label: "t (s)".into(),
            time: (0..steps).map(|t| t as f64 * sampling_time).collect(),
            panels: vec![
                ("α (rad)".into(), state(0)),
                ("α̇ (rad/s)".into(), state(1)),
                ("u (V)".into(), record.actions.clone()),
                ("r".into(), record.rewards.clone()),
            ],
        },
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn swinging_up_means_up_to_the_end() {
        let record = |angles: &[f64]| TrajectoryRecord {
            dimension: 2,
            states: angles.iter().flat_map(|&a| [a, 0.0]).collect(),
            actions: vec![0.0; angles.len() - 1],
            action_dimension: 1,
            rewards: vec![0.0; angles.len() - 1],
        };
        // Up from step 2 (0.01 s) on.
        assert_eq!(
            stays_up(&record(&[-3.1, -1.0, 0.1, -0.05, 0.0]), 0.005),
            Some(0.01)
        );
        // Held at -2.35 rad: never up.
        assert_eq!(stays_up(&record(&[-3.1, -2.35, -2.35]), 0.005), None);
        // Up, then falls again at the end: not up.
        assert_eq!(stays_up(&record(&[0.0, 0.1, 0.5]), 0.005), None);
        assert_eq!(stays_up(&record(&[0.0, 0.1]), 0.005), Some(0.0));
    }

    #[test]
    fn the_built_in_files_are_online_experiments() {
        assert_eq!(FILES.len(), 12);
        for &file in FILES {
            let Experiment::Control(config) = experiment(file).unwrap() else {
                panic!("{} is not an online experiment", file.0);
            };
            let pendulum = file.0.contains("pendulum");
            assert_eq!(
                config.system.starts_with("pendulum"),
                pendulum,
                "{}",
                file.0
            );
        }
    }
}
