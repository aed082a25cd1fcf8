//! Chapters 5–6: Q-learning (Ex. 5.1), Q(λ) (Ex. 6.2) and experience replay (Ex. 6.4) on the
//! cleaning robot, compared with the notes by the statistic the notes quote: the trial at
//! which the *mean curve* of the number of non-optimal greedy actions reaches 0 with its 95%
//! interval collapsed — the greedy policy optimal in all 30 runs at once. Thirty runs are
//! few, so each experiment runs from five master seeds (the file's seed and the next four)
//! and the checks give the statistic of every seed and their median. Also the learning curves
//! of Fig. 5.1, 6.2 and 6.5 (from the file's seed), and the notes' cost of a step of
//! Q-learning and SARSA in Q-function evaluations.

use std::ops::ControlFlow;

use super::{Q_LAMBDA_FILE, Q_LEARNING_FILE, QL, QLAMBDA, REPLAY, REPLAY_FILE, tabular};
use crate::error::Result;
use crate::experiment::{Metric, TabularAlgorithm, TabularExperiment, TabularResult};
use crate::explore::{Exploration, Schedule};
use crate::learning::{Agent, run_trials};
use crate::mdp::Environment;
use crate::numeric::compact as number;
use crate::observe::NoObserver;
use crate::random::derive_seed;
use crate::reference::{Check, Curve, Figure, Report};
use crate::solver::Solver;
use crate::systems::{cleaning_robot, random_mdp};
use crate::td::{QLearning, Sarsa};

/// Master seeds: the experiment file's and this many more after it.
const SEEDS: u64 = 5;

/// When the policy was optimal in every run of one experiment.
#[derive(Debug, Clone, Copy, PartialEq)]
struct AllRuns {
    /// The first trial at which every run's greedy policy is optimal (the mean curve of
    /// wrong actions is 0 and its interval a line).
    reached: Option<usize>,
    /// The trial from which every run stays optimal to the end.
    stays: Option<usize>,
}

impl AllRuns {
    fn of(result: &TabularResult) -> Self {
        let o = &result.optimality;
        AllRuns {
            reached: o.mean_curve_optimal_at,
            stays: o
                .optimal_from
                .iter()
                .copied()
                .collect::<Option<Vec<usize>>>()
                .and_then(|from| from.into_iter().max()),
        }
    }
}

/// One experiment run from every master seed.
struct Seeded {
    config: TabularExperiment,
    /// The result of the file's own seed.
    first: TabularResult,
    /// The statistic of every seed, in seed order.
    all_runs: Vec<AllRuns>,
}

impl Seeded {
    fn run(file: (&str, &str)) -> Result<Self> {
        let config = tabular(file)?;
        let robot = cleaning_robot();
        let mut first = None;
        let mut all_runs = Vec::new();
        for k in 0..SEEDS {
            let seeded = TabularExperiment {
                seed: config.seed + k,
                ..config.clone()
            };
            let result = seeded.solve(&robot)?;
            all_runs.push(AllRuns::of(&result));
            first.get_or_insert(result);
        }
        Ok(Seeded {
            first: first.expect("at least one seed"),
            config,
            all_runs,
        })
    }

    /// The median over the seeds of the trial at which all runs are optimal (a seed whose
    /// runs never are all optimal counts as after the last trial); `None` when that median is
    /// such a seed.
    fn median_reached(&self) -> Option<usize> {
        let mut values: Vec<usize> = self
            .all_runs
            .iter()
            .map(|a| a.reached.unwrap_or(usize::MAX))
            .collect();
        values.sort_unstable();
        let median = values[values.len() / 2];
        (median != usize::MAX).then_some(median)
    }

    /// `trial 23, 31, 19, 40, 28 (seeds 1-5), median 28; stays from 23, ...`.
    fn describe(&self) -> String {
        let list = |pick: fn(&AllRuns) -> Option<usize>| {
            self.all_runs
                .iter()
                .map(|a| pick(a).map_or("never".to_string(), |t| t.to_string()))
                .collect::<Vec<_>>()
                .join(", ")
        };
        format!(
            "all {} runs optimal at trial {} (seeds {}-{}; median {}); staying so from {}",
            self.config.runs,
            list(|a| a.reached),
            self.config.seed,
            self.config.seed + SEEDS - 1,
            self.median_reached()
                .map_or("never".to_string(), |t| t.to_string()),
            list(|a| a.stays),
        )
    }

    /// The mean curve of `metric` with its band, for a figure.
    fn curve(&self, label: &str, metric: Metric) -> Curve {
        Curve::learning(label, self.first.curve(metric))
    }
}

/// The checks of Ex. 5.1, 6.2 and 6.4 and, when wanted, Fig. 5.1, 6.2 and 6.5.
pub(super) fn checks(report: &mut Report<'_>) -> Result<()> {
    let q_learning = Seeded::run(Q_LEARNING_FILE)?;
    let median = q_learning.median_reached();
    report.push(Check::statistical(
        QL,
        "trial at which the policy is optimal in all runs",
        q_learning.describe(),
        "about 42 (the mean curve of wrong actions reaches 0, its interval collapsed)",
        median.is_some_and(|t| (34..=50).contains(&t)),
    ));

    let q_lambda = Seeded::run(Q_LAMBDA_FILE)?;
    let lambda_median = q_lambda.median_reached();
    report.push(Check::statistical(
        QLAMBDA,
        "trial at which the policy is optimal in all runs",
        q_lambda.describe(),
        "at most 22 (a fully optimal policy within 22 trials in all 30 runs)",
        lambda_median.is_some_and(|t| t <= 22),
    ));

    let replay = Seeded::run(REPLAY_FILE)?;
    let replay_median = replay.median_reached();
    report.push(Check::statistical(
        REPLAY,
        "trial at which the policy is optimal in all runs",
        replay.describe(),
        "a little better than Q(lambda) (median over the seeds at most Q(lambda)'s)",
        match (replay_median, lambda_median) {
            (Some(r), Some(l)) => r <= l,
            _ => false,
        },
    ));

    cost_checks(report, &q_learning)?;
    if report.wants_figures() {
        figures(report, &q_learning, &q_lambda, &replay);
    }
    Ok(())
}

/// Steps of the trial that measures the cost per step.
const COST_STEPS: usize = 100;

/// The evaluations per step of a learner that counts them, on a random MDP with 3 actions and
/// no terminal states: one trial of [`COST_STEPS`] steps with every action chosen greedily
/// (`ε = 0`) and one with every action drawn at random (`ε = 1`); `first` is the cost of the
/// choice of the first action, which comes before the first step.
fn per_step<A: Agent<usize, usize>>(
    agent: impl Fn(f64) -> Result<A>,
    evaluations: impl Fn(&A) -> u64,
    first: impl Fn(f64) -> u64,
) -> Result<[f64; 2]> {
    let mdp = random_mdp(10, 3, 3, 1, 0.9)?;
    let mut costs = [0.0; 2];
    for (cost, epsilon) in costs.iter_mut().zip([0.0, 1.0]) {
        let mut learner = agent(epsilon)?;
        let mut env = Environment::new(mdp.clone(), COST_STEPS, 2);
        run_trials(&mut env, &mut learner, 1, &mut NoObserver, |_, _| {
            ControlFlow::Continue(())
        });
        *cost = (evaluations(&learner) - first(epsilon)) as f64 / COST_STEPS as f64;
    }
    Ok(costs)
}

/// The notes' cost model of TD (Q-function evaluations per step): Q-learning `1 + 2|U|`
/// greedy, `1 + |U|` exploring; SARSA `2 + |U|` and `2`, counted by the learners themselves.
fn cost_checks(report: &mut Report<'_>, q_learning: &Seeded) -> Result<()> {
    let actions = 3u64;
    let exploration = |epsilon| Exploration::epsilon_greedy(Schedule::constant(epsilon));
    let alpha = Schedule::constant(0.5);
    let q = per_step(
        |epsilon| {
            QLearning {
                alpha,
                exploration: exploration(epsilon),
                initial_q: 0.0,
            }
            .agent(&random_mdp(10, 3, 3, 1, 0.9)?, 3)
        },
        |a| a.evaluations(),
        |_| 0,
    )?;
    // Ex. 5.1's run 0 replayed with its seeds: its evaluations over its steps.
    let config = &q_learning.config;
    let run = match &config.algorithm {
        TabularAlgorithm::QLearning(settings) => {
            let seed = derive_seed(config.seed, 0);
            let robot = cleaning_robot();
            let mut agent = settings.agent(&robot, derive_seed(seed, 1))?;
            let mut env = Environment::new(robot, config.max_steps, derive_seed(seed, 0));
            let trials = run_trials(
                &mut env,
                &mut agent,
                config.trials,
                &mut NoObserver,
                |_, _| ControlFlow::Continue(()),
            );
            format!(
                "; Ex. 5.1 run 0: {} evaluations in {} steps",
                agent.evaluations(),
                trials.steps
            )
        }
        _ => String::new(),
    };
    let expected = [1 + 2 * actions, 1 + actions].map(|c| c as f64);
    report.push(Check::new(
        QL,
        "cost per step, |U| = 3: greedy, exploring",
        format!("{}, {}{run}", number(q[0]), number(q[1])),
        format!("1+2|U| = {}, 1+|U| = {}", expected[0], expected[1]),
        q == expected,
    ));
    let sarsa = per_step(
        |epsilon| {
            Sarsa {
                alpha,
                exploration: exploration(epsilon),
                initial_q: 0.0,
            }
            .agent(&random_mdp(10, 3, 3, 1, 0.9)?, 3)
        },
        |a| a.evaluations(),
        // The first action's choice: |U| evaluations when greedy, none when drawn.
        |epsilon| if epsilon == 0.0 { actions } else { 0 },
    )?;
    let expected = [2 + actions, 2].map(|c| c as f64);
    report.push(Check::new(
        "§5 SARSA (Alg. 5.2)",
        "cost per step, |U| = 3: greedy, exploring",
        format!("{}, {}", number(sarsa[0]), number(sarsa[1])),
        format!("2+|U| = {}, 2", expected[0]),
        sarsa == expected,
    ));
    Ok(())
}

/// `, all runs optimal at trial t` of the file's seed, for captions.
fn regenerated(seeded: &Seeded) -> String {
    match seeded.all_runs[0].reached {
        Some(t) => format!(
            "Regenerated (seed {}): all {} runs optimal at trial {t}.",
            seeded.config.seed, seeded.config.runs
        ),
        None => format!(
            "Regenerated (seed {}): the {} runs are never all optimal at once.",
            seeded.config.seed, seeded.config.runs
        ),
    }
}

fn figures(report: &mut Report<'_>, q_learning: &Seeded, q_lambda: &Seeded, replay: &Seeded) {
    let setup = "Cleaning robot, gamma = 0.5, alpha = epsilon = 1 at first, both multiplied by \
                 0.99 after every trial, trials from a uniformly random non-terminal state; mean \
                 over 30 runs with its 95% confidence interval.";
    let wrong = "states with a non-optimal greedy action";
    let distance = "||Q - Q*||∞";
    report.figure(Figure::curves(
        "fig-5-1-wrong-actions",
        "Fig. 5.1: Q-learning, distance to the optimal policy",
        format!(
            "{setup} The notes: Q-learning finds relatively stable Q-values and policies after \
             around 42 trials, where the mean curve reaches 0 and its interval collapses. {}",
            regenerated(q_learning)
        ),
        wrong,
        vec![q_learning.curve("Q-learning", Metric::WrongActions)],
    ));
    report.figure(Figure::curves(
        "fig-5-1-q-error",
        "Fig. 5.1: Q-learning, distance to Q*",
        format!("{setup} The notes show ||Q - Q*|| decreasing over the 50 trials."),
        distance,
        vec![q_learning.curve("Q-learning", Metric::QError)],
    ));
    for (id, metric, label) in [
        ("fig-6-2-wrong-actions", Metric::WrongActions, wrong),
        ("fig-6-2-q-error", Metric::QError, distance),
    ] {
        report.figure(Figure::curves(
            id,
            format!("Fig. 6.2: Q(lambda = 0.5) against Q-learning, {label}"),
            format!(
                "{setup} Q(lambda) with replacing traces and Watkins' reset. The notes: a fully \
                 optimal policy within 22 trials in all 30 runs. {}",
                regenerated(q_lambda)
            ),
            label,
            vec![
                q_lambda.curve("Q(lambda)", metric),
                q_learning.curve("Q-learning", metric),
            ],
        ));
    }
    for (id, metric, label) in [
        ("fig-6-5-wrong-actions", Metric::WrongActions, wrong),
        ("fig-6-5-q-error", Metric::QError, distance),
    ] {
        report.figure(Figure::curves(
            id,
            format!("Fig. 6.5: experience replay against Q(lambda) and Q-learning, {label}"),
            format!(
                "{setup} Replay: after every trial N = 10 stored trials, chosen at random, are \
                 replayed backward. The notes: a little better than Q(lambda). {}",
                regenerated(replay)
            ),
            label,
            vec![
                replay.curve("replay", metric),
                q_lambda.curve("Q(lambda)", metric),
                q_learning.curve("Q-learning", metric),
            ],
        ));
    }
}
