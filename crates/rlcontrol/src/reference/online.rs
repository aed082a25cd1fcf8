//! Chapter 9: every online approximate learner — approximate Q-learning (Alg. 9.1), SARSA
//! (Alg. 9.2), actor-critic (Alg. 9.3), Q(λ) (Alg. 10.1), experience replay (Alg. 10.2) and
//! online LSPI — on the DC motor and on the pendulum swing-up, run as [`ControlExperiment`]s
//! from the files of `experiments/` against the fuzzy-Q-iteration reference; and the two
//! near-optimal references of the pendulum (fuzzy Q-iteration and optimistic planning, Alg. 3.6)
//! against each other. The learners' checks are statistical (the outcome depends on the runs'
//! random numbers) and take minutes; the references' check is exact.

use std::f64::consts::{FRAC_PI_2, PI};

use super::{Check, Report, experiment, number, wrong_kind};
use crate::approx::basis::TriangularGrid;
use crate::dp::{ClosedLoop, OptimisticPlanning};
use crate::error::Result;
use crate::eval::greedy_return;
use crate::experiment::{ControlExperiment, ControlResult, Experiment};
use crate::mdp::{DiscreteActions, System};
use crate::observe::NoObserver;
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

/// The outcome of an experiment in words, and whether it matches the literature: the final
/// greedy return near the reference and, on the pendulum, every run swung up and upright.
fn describe(config: &ControlExperiment, result: &ControlResult, pendulum: bool) -> (String, bool) {
    let last = result.greedy_return.last().map_or(f64::NAN, |m| m.mean);
    let gap = (last - result.reference) / result.reference.abs() * 100.0;
    let reach = match &result.trials_to_reach {
        Some(t) => format!(
            "first within {:.0}% at trial {}",
            config.within * 100.0,
            number(t.mean)
        ),
        None => format!("never within {:.0}%", config.within * 100.0),
    };
    let near = last >= result.reference * (1.0 + config.within);
    if !pendulum {
        return (
            format!(
                "final {} ({gap:+.1}%), {reach} ({}/{} runs)",
                number(last),
                result.runs_reaching,
                config.runs
            ),
            near,
        );
    }
    let upright = result
        .runs
        .iter()
        .filter(|r| r.trajectory.final_state()[0].abs() < 0.2)
        .count();
    let swung = result
        .runs
        .iter()
        .filter(|r| r.trajectory.final_state()[0].abs() < FRAC_PI_2)
        .count();
    // How fast: the first time the evaluation trajectory comes within 0.2 rad of upright.
    let times: Vec<f64> = result
        .runs
        .iter()
        .filter_map(|r| {
            let d = r.trajectory.dimension.max(1);
            r.trajectory
                .states
                .chunks(d)
                .position(|x| x[0].abs() < 0.2)
                .map(|k| k as f64 * Pendulum::default().sampling_time)
        })
        .collect();
    let speed = if times.is_empty() {
        "never within 0.2 rad of upright".to_string()
    } else {
        format!(
            "first within 0.2 rad of upright after {:.2} s on average ({} runs)",
            times.iter().sum::<f64>() / times.len() as f64,
            times.len()
        )
    };
    (
        format!(
            "final {} ({gap:+.1}%), {reach}; swung up {swung}/{n}, {speed}, upright after 3 s {upright}/{n}",
            number(last),
            n = config.runs
        ),
        near && upright == config.runs,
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
pub fn checks(progress: &mut dyn FnMut(&Check)) -> Result<Vec<Check>> {
    let mut report = Report::new(progress);
    pendulum_reference_check(&mut report)?;
    for &(file, text) in FILES {
        let Experiment::Control(config) = experiment((file, text))? else {
            return Err(wrong_kind(file, "an online experiment"));
        };
        let pendulum = config.system.starts_with("pendulum");
        let result = config.run(&mut NoObserver)?;
        let (computed, matches) = describe(&config, &result, pendulum);
        let literature = if pendulum {
            format!(
                "near the reference {}, swings up and stabilizes",
                number(result.reference)
            )
        } else {
            format!("near the reference {}", number(result.reference))
        };
        report.push(Check::statistical(
            SECTION,
            file.trim_end_matches(".toml"),
            computed,
            literature,
            matches,
        ));
    }
    Ok(report.finish())
}

#[cfg(test)]
mod tests {
    use super::*;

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
