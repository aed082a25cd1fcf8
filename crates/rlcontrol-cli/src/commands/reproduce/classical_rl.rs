//! SPEC §4–§6: the Monte Carlo and TD experiments on the cleaning robot, run from the same
//! files as `experiments/`, compared with the figures the literature reports. These are
//! statistical: the literature's numbers come from its own random runs.

use anyhow::Result;
use rlcontrol::experiment::{ExperimentConfig, ExperimentResult, run_experiment};
use rlcontrol::systems::cleaning_robot;

use super::Check;

const MC: &str = "§4 MC policy iteration";
const QL: &str = "§5 Q-learning (Ex. 5.1)";
const QLAMBDA: &str = "§6 Q(lambda) (Ex. 6.2)";
const REPLAY: &str = "§6 replay (Ex. 6.4)";

const Q_LEARNING_FILE: &str =
    include_str!("../../../../../experiments/q_learning_cleaning_robot.toml");
const Q_LAMBDA_FILE: &str = include_str!("../../../../../experiments/q_lambda_cleaning_robot.toml");
const REPLAY_FILE: &str = include_str!("../../../../../experiments/replay_cleaning_robot.toml");
const MC_FILE: &str =
    include_str!("../../../../../experiments/mc_policy_iteration_cleaning_robot.toml");

fn run(text: &str) -> Result<(ExperimentConfig, ExperimentResult)> {
    let config = ExperimentConfig::from_toml(text)?;
    let result = run_experiment(&config, &cleaning_robot(), &|| {})?;
    Ok((config, result))
}

fn described(result: &ExperimentResult, runs: usize) -> String {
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

pub fn checks() -> Result<Vec<Check>> {
    let mut checks = Vec::new();

    // §4: MC policy iteration, 10 trials per evaluation, 10 improvements.
    let (config, mc) = run(MC_FILE)?;
    let per_evaluation = match &config.algorithm {
        rlcontrol::experiment::TabularAlgorithm::McPolicyIteration(s) => s.trials_per_evaluation,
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
    checks.push(Check::statistical(
        MC,
        "improvement at which h* first appears",
        format!(
            "{mean:.1} on average ({} of {} runs find it, {left} leave it again)",
            improvements.len(),
            config.runs
        ),
        "around 7, may then oscillate".into(),
        (5.0..=9.0).contains(&mean),
    ));

    // §5: Q-learning, alpha = epsilon = 1 decaying by 0.99 per trial.
    let (config, q_learning) = run(Q_LEARNING_FILE)?;
    let from = q_learning
        .optimality
        .mean_optimal_from
        .unwrap_or(f64::INFINITY);
    checks.push(Check::statistical(
        QL,
        "trial from which the policy is optimal",
        described(&q_learning, config.runs),
        "about 42 on average".into(),
        (34.0..=50.0).contains(&from),
    ));

    // §6: Q(lambda), lambda = 0.5.
    let (config, q_lambda) = run(Q_LAMBDA_FILE)?;
    let o = &q_lambda.optimality;
    checks.push(Check::statistical(
        QLAMBDA,
        "trials until a fully optimal policy",
        described(&q_lambda, config.runs),
        "within 22 trials in all 30 runs".into(),
        o.max_first_optimal.is_some_and(|t| t <= 22) && o.runs_optimal_at_end == config.runs,
    ));

    // §6: experience replay, N = 10 backward trials.
    let (config, replay) = run(REPLAY_FILE)?;
    let better = match (replay.optimality.mean_optimal_from, o.mean_optimal_from) {
        (Some(r), Some(l)) => r <= l,
        _ => false,
    };
    checks.push(Check::statistical(
        REPLAY,
        "trials until a fully optimal policy",
        described(&replay, config.runs),
        "a little better than Q(lambda)".into(),
        better,
    ));
    Ok(checks)
}
