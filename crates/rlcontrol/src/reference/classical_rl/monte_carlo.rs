//! Chapter 4: Monte Carlo policy iteration (Alg. 4.1) on the cleaning robot, compared with the
//! notes' Ex. 4.1 and Table 4.1 as distributions over many runs: the notes show one
//! representative run that finds `h*` at iteration 7 and leaves it again, so the checks locate
//! that 7 in the toolbox's distribution of the improvement first giving `h*` and the leaving
//! in the distribution of leaving — for both readings of the exploring starts (over the
//! non-terminal states, the robot's initial states, and over all states), 5000 runs each. The
//! Table 4.1 of the report is one such run, replayed with its seeds.

use std::ops::ControlFlow;

use super::{MC, MC_FILE, tabular};
use crate::error::{Error, Result};
use crate::experiment::{TabularAlgorithm, TabularExperiment, TabularResult};
use crate::learning::run_trials;
use crate::mc::McPolicyIteration;
use crate::mdp::{Environment, FiniteMdp};
use crate::observe::NoObserver;
use crate::random::derive_seed;
use crate::reference::distribution::replications;
use crate::reference::{Check, Distribution, Figure, Report, Source, q_cell};
use crate::solver::Solver;
use crate::systems::cleaning_robot;
use crate::tabular::QTable;

/// Runs of each reading: the replications of the notes' one representative run (each from
/// its own seed, `derive_seed(master, i)`; a few seconds in an optimized build, a tenth in a
/// debug one).
const REPLICATIONS: usize = replications(5000);
/// The improvement from which a first `h*` counts as late as the notes' run (found at 7), for
/// the table.
const LATE: usize = 6;
/// The notes' place of the representative run.
const NOTES: Source = Source::notes("Ex. 4.1, Table 4.1");

/// When each run first reached `h*` and whether it left it again.
struct RunsToOptimal {
    /// Per run: the improvement `ℓ` (from 1) whose policy `h_ℓ` is first optimal.
    first: Vec<Option<usize>>,
    /// Per run: whether a later improvement left `h*` again.
    left: Vec<bool>,
    /// Improvements per run.
    improvements: usize,
}

impl RunsToOptimal {
    /// Reads the policies after each improvement from the wrong-action curves: trial
    /// `ℓ · N_MC` is the first with `h_ℓ`.
    fn of(result: &TabularResult, per_evaluation: usize) -> Self {
        let improvements = result.runs.first().map_or(0, |r| r.trials()) / per_evaluation;
        let optimal = |wrong: &[f64], l: usize| wrong[l * per_evaluation - 1] == 0.0;
        let mut first = Vec::new();
        let mut left = Vec::new();
        for run in &result.runs {
            let found = (1..=improvements).find(|&l| optimal(&run.wrong_actions, l));
            left.push(
                found.is_some_and(|f| {
                    (f + 1..=improvements).any(|l| !optimal(&run.wrong_actions, l))
                }),
            );
            first.push(found);
        }
        RunsToOptimal {
            first,
            left,
            improvements,
        }
    }

    fn fraction(&self, count: usize) -> f64 {
        count as f64 / self.first.len().max(1) as f64
    }

    /// The fraction of runs whose first `h*` comes at improvement `LATE` or later.
    fn late(&self) -> f64 {
        self.fraction(self.first.iter().flatten().filter(|&&l| l >= LATE).count())
    }

    /// The fraction of runs that leave `h*` after reaching it.
    fn leaving(&self) -> f64 {
        self.fraction(self.left.iter().filter(|&&l| l).count())
    }

    /// Runs per first improvement `1 … L`, then the runs that never reach `h*`.
    fn histogram(&self) -> (Vec<usize>, usize) {
        let mut counts = vec![0; self.improvements];
        for l in self.first.iter().flatten() {
            counts[l - 1] += 1;
        }
        (counts, self.first.iter().filter(|f| f.is_none()).count())
    }

    /// The run shown as Table 4.1: the first that finds `h*` at improvement 7 as the notes'
    /// run does, else the first at the median improvement.
    fn representative(&self) -> Option<usize> {
        self.first.iter().position(|&f| f == Some(7)).or_else(|| {
            let mut found: Vec<usize> = self.first.iter().flatten().copied().collect();
            found.sort_unstable();
            let median = *found.get(found.len() / 2)?;
            self.first.iter().position(|&f| f == Some(median))
        })
    }
}

/// The checks of chapter 4 and, when figures are wanted, Table 4.1 and the distribution.
///
/// Ex. 4.1 says the initial state and action of a trial "are chosen fully randomly among the
/// possible states and actions": read literally, all states 0-5; read as the robot's initial
/// states, the non-terminal states 1-4. Both readings run, each over [`REPLICATIONS`] runs.
pub(super) fn checks(report: &mut Report<'_>) -> Result<()> {
    let config = tabular(MC_FILE)?;
    let TabularAlgorithm::McPolicyIteration(settings) = &config.algorithm else {
        return Err(Error::Unsupported(format!(
            "experiments/{} is not MC policy iteration",
            MC_FILE.0
        )));
    };
    let per = settings.trials_per_evaluation;
    let robot = cleaning_robot();
    let everywhere = robot
        .clone()
        .with_initial_states((0..robot.num_states()).collect())?;
    let replicated = TabularExperiment {
        runs: REPLICATIONS,
        ..config.clone()
    };
    let mut rows = Vec::new();
    for (starts, mdp) in [
        ("reading 1, exploring starts in states 1-4", &robot),
        ("reading 2, exploring starts in all states 0-5", &everywhere),
    ] {
        let result = replicated.solve(mdp)?;
        let d = RunsToOptimal::of(&result, per);
        let (counts, never) = d.histogram();
        let histogram = counts
            .iter()
            .map(usize::to_string)
            .collect::<Vec<_>>()
            .join(" ");
        // A run that never reaches h* counts as reaching it after the last improvement.
        let first: Vec<f64> = d
            .first
            .iter()
            .map(|f| f.unwrap_or(d.improvements + 1) as f64)
            .collect();
        report.push(Check::distribution(
            MC,
            NOTES,
            format!("{starts}: improvement first giving h*"),
            format!(
                "runs first at 1..{}: {histogram}; never {never} (counted as {})",
                d.improvements,
                d.improvements + 1
            ),
            "7 in the notes' representative run",
            Distribution::of(&first, replicated.seed, 7.0),
        ));
        let left: Vec<f64> = d.left.iter().map(|&l| f64::from(u8::from(l))).collect();
        report.push(Check::distribution(
            MC,
            NOTES,
            format!("{starts}: h* left again after it was found (1 = yes)"),
            format!("{:.1}% of the runs leave it", 100.0 * d.leaving()),
            "1: the notes' run leaves h* (x = 1 turns to +1) and returns",
            Distribution::of(&left, replicated.seed, 1.0),
        ));
        let mut row = vec![starts.to_string()];
        row.extend(counts.iter().map(usize::to_string));
        row.extend([
            never.to_string(),
            format!("{:.0}%", 100.0 * d.late()),
            format!("{:.0}%", 100.0 * d.leaving()),
        ]);
        rows.push(row);
        if rows.len() == 1 {
            if let Some(run) = d.representative() {
                table_4_1(report, &config, settings, mdp, &result, run)?;
            }
        }
    }
    if report.wants_figures() {
        let mut header: Vec<String> = vec!["runs".into()];
        header.extend((1..=rows[0].len() - 4).map(|l| format!("h* first at {l}")));
        header.extend(["never".into(), format!(">= {LATE}"), "leave h*".into()]);
        let header: Vec<&str> = header.iter().map(String::as_str).collect();
        report.figure(Figure::table(
            "mc-distribution",
            "MC policy iteration: when runs first reach h*",
            format!(
                "{REPLICATIONS} runs of {} trials from the master seed {}, N_MC = {per}, h0 = -1 \
                 everywhere, first-visit, unvisited pairs at Q = 0 (Alg. 4.1), for both readings \
                 of the exploring starts. The notes (Ex. 4.1, Table 4.1) show one \
                 representative run that finds h* at iteration 7 and leaves it again.",
                config.trials, config.seed,
            ),
            &header,
            rows,
        ));
    }
    Ok(())
}

/// Replays run `run` of the experiment with its seeds, recording `Q_ℓ` and `h_{ℓ+1}` after
/// every evaluation; checks that the replay is the experiment's run (same final Q-table) and
/// draws it as Table 4.1.
fn table_4_1(
    report: &mut Report<'_>,
    config: &TabularExperiment,
    settings: &McPolicyIteration,
    mdp: &FiniteMdp,
    result: &TabularResult,
    run: usize,
) -> Result<()> {
    let seed = derive_seed(config.seed, run as u64);
    let mut agent = settings.agent(mdp, derive_seed(seed, 1))?;
    let mut env = Environment::new(mdp.clone(), config.max_steps, derive_seed(seed, 0));
    let mut estimates: Vec<QTable> = Vec::new();
    let per = settings.trials_per_evaluation;
    let mut trial = 0;
    run_trials(
        &mut env,
        &mut agent,
        config.trials,
        &mut NoObserver,
        |_, a| {
            trial += 1;
            if trial % per == 0 {
                estimates.push(crate::learning::TabularAgent::q(a).clone());
            }
            ControlFlow::Continue(())
        },
    );
    let same = estimates.last() == Some(&result.runs[run].final_q);
    report.push(Check::new(
        MC,
        Source::Toolbox,
        format!("Table 4.1 run (run {run}) replayed from its seeds"),
        if same {
            "same final Q-table".to_string()
        } else {
            "a different final Q-table".to_string()
        },
        "the experiment's run",
        same,
    ));
    if !report.wants_figures() {
        return Ok(());
    }
    let h_star = [0usize, 1, 1, 1];
    let label = |u: usize| mdp.action_label(u);
    let rows: Vec<Vec<String>> = estimates
        .iter()
        .zip(agent.policy_history())
        .enumerate()
        .map(|(l, (q, h))| {
            let mut row = vec![format!("Q{l}")];
            row.extend((1..5).map(|x| q_cell(q, x)));
            let zeros = (1..5)
                .flat_map(|x| q.row(x).iter().copied())
                .filter(|&v| v == 0.0)
                .count();
            row.push(zeros.to_string());
            row.push(
                h[1..5]
                    .iter()
                    .map(|&u| label(u))
                    .collect::<Vec<_>>()
                    .join(" "),
            );
            row.push(if h[1..5] == h_star { "h*" } else { "" }.to_string());
            row
        })
        .collect();
    report.figure(Figure::table(
        "table-4-1-mc-policy-iteration",
        format!("Table 4.1: one run of MC policy iteration (run {run})"),
        "Q_l is the estimate of the evaluation of h_l (N_MC = 10 trials with exploring starts), \
         each cell Q(x,-1); Q(x,+1); h_(l+1) is greedy in Q_l. A and C restart at zero for \
         every evaluation, so a pair not visited in it gets 0. The notes' representative run \
         finds h* at iteration 7 and may leave it again; its table shows such zeros \
         (Q_1(1,+1) = 0 although Q_0(1,+1) = 0.25), which cause the sub-optimal flips.",
        &[
            "estimate",
            "x=1",
            "x=2",
            "x=3",
            "x=4",
            "zeros on 1-4",
            "next policy on 1-4",
            "",
        ],
        rows,
    ));
    Ok(())
}
