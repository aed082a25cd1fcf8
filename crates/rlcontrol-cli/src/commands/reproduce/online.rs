//! SPEC §9: every online approximate learner on the DC motor and on the pendulum swing-up,
//! from the files of `experiments/`, against the fuzzy-Q-iteration reference. Statistical:
//! the outcome depends on the runs' random numbers.

use anyhow::Result;
use rlcontrol::experiment::{ControlExperimentConfig, ControlResult, run_control_experiment};
use rlcontrol::systems::{DcMotor, Pendulum};

use super::Check;
use crate::format::number;

const SECTION: &str = "§9 online approximate RL";

macro_rules! experiment {
    ($file:literal) => {
        (
            $file,
            include_str!(concat!("../../../../../experiments/", $file)),
        )
    };
}

const FILES: &[(&str, &str)] = &[
    experiment!("online_dc_motor_approx_q_learning.toml"),
    experiment!("online_dc_motor_approx_sarsa.toml"),
    experiment!("online_dc_motor_approx_q_lambda.toml"),
    experiment!("online_dc_motor_approx_replay.toml"),
    experiment!("online_dc_motor_online_lspi.toml"),
    experiment!("online_dc_motor_actor_critic.toml"),
    experiment!("online_pendulum_approx_q_learning.toml"),
    experiment!("online_pendulum_approx_sarsa.toml"),
    experiment!("online_pendulum_approx_q_lambda.toml"),
    experiment!("online_pendulum_approx_replay.toml"),
    experiment!("online_pendulum_online_lspi.toml"),
    experiment!("online_pendulum_actor_critic.toml"),
];

fn describe(
    config: &ControlExperimentConfig,
    result: &ControlResult,
    pendulum: bool,
) -> (String, bool) {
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
        .filter(|r| r.trajectory.final_state()[0].abs() < std::f64::consts::FRAC_PI_2)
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

/// The two near-optimal references of the pendulum agree: fuzzy Q-iteration on a 101 × 101 grid
/// and optimistic planning holding each action for 10 steps, n = 1000 expansions.
fn pendulum_references(checks: &mut Vec<Check>) -> Result<()> {
    use rlcontrol::approx::Features;
    use rlcontrol::approx::basis::TriangularGrid;
    use rlcontrol::dp::OptimisticPlanning;
    use rlcontrol::mdp::{DiscreteActions, System};
    use rlcontrol::offline::FuzzyQIteration;
    let pendulum = DiscreteActions::new(Pendulum::default(), vec![-3.0, 0.0, 3.0])?;
    let pi = std::f64::consts::PI;
    let grid = TriangularGrid::uniform(&[-pi, -15.0 * pi], &[pi, 15.0 * pi], &[101, 101])?;
    let centres: Vec<f64> = (0..grid.len()).flat_map(|i| grid.centre(i)).collect();
    let fuzzy = FuzzyQIteration {
        tolerance: 1e-8,
        max_iterations: 100_000,
    }
    .solve(&pendulum, grid, &centres)?;
    let fuzzy_return =
        rlcontrol::eval::greedy_return(&pendulum, &fuzzy.q, pendulum.test_state(), 600);
    let planned = OptimisticPlanning {
        expansions: 1000,
        hold: 10,
    }
    .control(&pendulum, pendulum.test_state(), 600)?;
    let end = planned.final_state;
    checks.push(Check::new(
        SECTION,
        "pendulum references: OP (hold 10, n = 1000) vs fuzzy QI 101x101",
        format!(
            "OP {} (ends at ({}, {})), fuzzy QI {}",
            number(planned.discounted_return),
            number(end[0]),
            number(end[1]),
            number(fuzzy_return)
        ),
        "the two near-optimal references agree within 1%, OP swings up".into(),
        (planned.discounted_return - fuzzy_return).abs() <= 0.01 * fuzzy_return.abs()
            && end[0].abs() < std::f64::consts::FRAC_PI_2,
    ));
    Ok(())
}

pub fn checks() -> Result<Vec<Check>> {
    let mut checks = Vec::new();
    pendulum_references(&mut checks)?;
    for (file, text) in FILES {
        let config = ControlExperimentConfig::from_toml(text)?;
        let pendulum = config.system.starts_with("pendulum");
        let result = if pendulum {
            run_control_experiment(
                &config,
                &Pendulum::default(),
                &Pendulum::evaluation_states(),
                &|| {},
            )?
        } else {
            run_control_experiment(
                &config,
                &DcMotor::default(),
                &DcMotor::evaluation_states(),
                &|| {},
            )?
        };
        let (computed, matches) = describe(&config, &result, pendulum);
        let reference = if pendulum {
            format!(
                "near the reference {}, swings up and stabilizes",
                number(result.reference)
            )
        } else {
            format!("near the reference {}", number(result.reference))
        };
        checks.push(Check::statistical(
            SECTION,
            file.trim_end_matches(".toml").to_string(),
            computed,
            reference,
            matches,
        ));
    }
    Ok(checks)
}
