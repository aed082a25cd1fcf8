//! Chapters 4–6: the Monte Carlo and temporal-difference experiments on the cleaning robot —
//! MC policy iteration (Alg. 4.1, Table 4.1; in `monte_carlo.rs`), Q-learning (Alg. 5.1,
//! Ex. 5.1), Q(λ) (Alg. 6.1, Ex. 6.2) and experience replay (Alg. 6.3, Ex. 6.4) — run as
//! [`TabularExperiment`]s from the same files as `experiments/` and compared with the figures
//! the notes report. The comparisons are statistical: the notes' numbers come from their own
//! random runs. The experiments take a few seconds in an optimized build.

mod monte_carlo;
mod temporal_difference;

use super::{Report, experiment, wrong_kind};
use crate::error::Result;
use crate::experiment::{Experiment, TabularExperiment};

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

/// The tabular experiment of `file`.
fn tabular(file: (&str, &str)) -> Result<TabularExperiment> {
    match experiment(file)? {
        Experiment::Tabular(experiment) => Ok(experiment),
        _ => Err(wrong_kind(file.0, "a tabular experiment")),
    }
}

/// The checks of chapters 4–6 (and, when wanted, their tables and learning curves), pushed
/// into `report` one by one.
pub fn checks(report: &mut Report<'_>) -> Result<()> {
    monte_carlo::checks(report)?;
    temporal_difference::checks(report)?;
    if report.wants_figures() {
        super::notes_figures::maze_figures(report)?;
    }
    Ok(())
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
