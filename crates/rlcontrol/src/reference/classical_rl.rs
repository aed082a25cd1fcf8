//! Chapters 4–6: the Monte Carlo and temporal-difference experiments on the cleaning robot —
//! MC policy iteration (Alg. 4.1, Table 4.1), Q-learning (Alg. 5.1, Ex. 5.1), Q(λ)
//! (Alg. 6.1, Ex. 6.2) and experience replay (Alg. 6.3, Ex. 6.4) — run as
//! [`TabularExperiment`]s from the same files as `experiments/` and compared with the figures
//! the notes report. Every check is statistical: the notes' numbers come from their own random
//! runs. The four experiments of 30 runs take a few seconds in an optimized build.

use super::{Check, Report, experiment, wrong_kind};
use crate::error::Result;
use crate::experiment::{Experiment, TabularAlgorithm, TabularExperiment, TabularResult};
use crate::solver::Solver;
use crate::systems::cleaning_robot;

const MC: &str = "§4 MC policy iteration";
const QL: &str = "§5 Q-learning (Ex. 5.1)";
const QLAMBDA: &str = "§6 Q(lambda) (Ex. 6.2)";
const REPLAY: &str = "§6 replay (Ex. 6.4)";

/// MC policy iteration, `N_MC = 10` trials per evaluation, 10 improvements (Table 4.1).
const MC_FILE: (&str, &str) = experiment_file!("mc_policy_iteration_cleaning_robot.toml");
/// Q-learning with `α = ε = 1` decaying by 0.99 per trial (Ex. 5.1).
const Q_LEARNING_FILE: (&str, &str) = experiment_file!("q_learning_cleaning_robot.toml");
/// Q(λ) with `λ = 0.5` (Ex. 6.2).
const Q_LAMBDA_FILE: (&str, &str) = experiment_file!("q_lambda_cleaning_robot.toml");
/// Experience replay, `N = 10` backward trials (Ex. 6.4).
const REPLAY_FILE: (&str, &str) = experiment_file!("replay_cleaning_robot.toml");

/// Runs the tabular experiment of `file` on the cleaning robot.
fn run(file: (&str, &str)) -> Result<(TabularExperiment, TabularResult)> {
    let Experiment::Tabular(experiment) = experiment(file)? else {
        return Err(wrong_kind(file.0, "a tabular experiment"));
    };
    let result = experiment.solve(&cleaning_robot())?;
    Ok((experiment, result))
}

/// When the runs' policies became optimal, in words.
fn described(result: &TabularResult, runs: usize) -> String {
    let o = &result.optimality;
    format!(
        "{} of {runs} runs optimal at the end; stay optimal from trial {} on average; all by trial {}",
        o.runs_optimal_at_end,
        o.mean_optimal_from
            .map_or("-".into(), |m| format!("{m:.1}")),
        o.max_first_optimal
            .map_or("never".into(), |t| t.to_string()),
    )
}

/// The checks of chapters 4–6, reported to `progress` one by one.
pub fn checks(progress: &mut dyn FnMut(&Check)) -> Result<Vec<Check>> {
    let mut report = Report::new(progress);

    // Table 4.1: MC policy iteration, 10 trials per evaluation, 10 improvements.
    let (config, mc) = run(MC_FILE)?;
    let per_evaluation = match &config.algorithm {
        TabularAlgorithm::McPolicyIteration(s) => s.trials_per_evaluation,
        _ => 10,
    };
    let improvements: Vec<f64> = mc
        .optimality
        .first_optimal
        .iter()
        .flatten()
        .map(|&t| (t as f64 / per_evaluation as f64).ceil())
        .collect();
    let mean = improvements.iter().sum::<f64>() / improvements.len().max(1) as f64;
    let left = mc
        .runs
        .iter()
        .filter(|r| r.first_optimal().is_some() && r.optimal_from().is_none())
        .count();
    report.push(Check::statistical(
        MC,
        "improvement at which h* first appears",
        format!(
            "{mean:.1} on average ({} of {} runs find it, {left} leave it again)",
            improvements.len(),
            config.runs
        ),
        "around 7, may then oscillate",
        (5.0..=9.0).contains(&mean),
    ));

    // Ex. 5.1: Q-learning, alpha = epsilon = 1 decaying by 0.99 per trial.
    let (config, q_learning) = run(Q_LEARNING_FILE)?;
    let from = q_learning
        .optimality
        .mean_optimal_from
        .unwrap_or(f64::INFINITY);
    report.push(Check::statistical(
        QL,
        "trial from which the policy is optimal",
        described(&q_learning, config.runs),
        "about 42 on average",
        (34.0..=50.0).contains(&from),
    ));

    // Ex. 6.2: Q(lambda), lambda = 0.5.
    let (config, q_lambda) = run(Q_LAMBDA_FILE)?;
    let o = &q_lambda.optimality;
    report.push(Check::statistical(
        QLAMBDA,
        "trials until a fully optimal policy",
        described(&q_lambda, config.runs),
        "within 22 trials in all 30 runs",
        o.max_first_optimal.is_some_and(|t| t <= 22) && o.runs_optimal_at_end == config.runs,
    ));

    // Ex. 6.4: experience replay, N = 10 backward trials, against Q(lambda).
    let (config, replay) = run(REPLAY_FILE)?;
    let better = match (replay.optimality.mean_optimal_from, o.mean_optimal_from) {
        (Some(r), Some(l)) => r <= l,
        _ => false,
    };
    report.push(Check::statistical(
        REPLAY,
        "trials until a fully optimal policy",
        described(&replay, config.runs),
        "a little better than Q(lambda)",
        better,
    ));
    Ok(report.finish())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_built_in_files_are_tabular_experiments_on_the_cleaning_robot() {
        for file in [MC_FILE, Q_LEARNING_FILE, Q_LAMBDA_FILE, REPLAY_FILE] {
            let Experiment::Tabular(experiment) = experiment(file).unwrap() else {
                panic!("{} is not tabular", file.0);
            };
            assert_eq!(experiment.system, "cleaning-robot", "{}", file.0);
        }
    }
}
