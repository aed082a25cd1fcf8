//! Chapters 5–6: Q-learning (Ex. 5.1), Q(λ) (Ex. 6.2) and experience replay (Ex. 6.4) on the
//! cleaning robot, compared with the notes by the statistic the notes quote: the trial at
//! which the *mean curve* of the number of non-optimal greedy actions reaches 0 with its 95%
//! interval collapsed — the greedy policy optimal in all 30 runs at once. The notes' figure is
//! one draw of that statistic, so each experiment is replicated 1000 times (each replication
//! the notes' 30 runs) and the checks locate the notes' number in the toolbox's distribution
//! (`reference::distribution`), with the ratios where the notes make a relative claim: Q(λ)
//! against Q-learning (Ex. 6.2: 22 against 42 trials) and replay against Q(λ) (Ex. 6.4:
//! slightly better, not by much). Ex. 6.4 in both readings: 10 whole trials replayed backward
//! at each trial's end (the file's) and Alg. 6.3's `N = 10` samples after every step. Also the
//! learning curves of Fig. 5.1, 6.2 and 6.5 (from the files' seeds), and the notes' cost of a
//! step of Q-learning and SARSA in Q-function evaluations.

use std::ops::ControlFlow;

use super::{Q_LAMBDA_FILE, Q_LEARNING_FILE, QL, QLAMBDA, REPLAY, REPLAY_FILE, tabular};
use crate::error::{Error, Result};
use crate::experiment::{Metric, TabularAlgorithm, TabularExperiment, TabularResult};
use crate::explore::{Exploration, Schedule};
use crate::learning::{Agent, run_trials};
use crate::mdp::Environment;
use crate::numeric::compact as number;
use crate::observe::NoObserver;
use crate::random::derive_seed;
use crate::reference::distribution::{replicate, replications};
use crate::reference::{Check, Curve, Distribution, Figure, Report, Source};
use crate::solver::Solver;
use crate::systems::{cleaning_robot, random_mdp};
use crate::td::{ExperienceReplay, QLearning, ReplayOrder, ReplayUnit, ReplayWhen, Sarsa};

/// Replications of each experiment: each is the notes' experiment of 30 runs, from the seed
/// `derive_seed(file seed, i)` — the same seeds for every learner, so ratios pair
/// replications that share a seed. Seconds in all in an optimized build (a tenth of them in
/// a debug one).
const REPLICATIONS: usize = replications(1000);

/// The notes' places of each experiment.
const QL_NOTES: Source = Source::notes("Ex. 5.1, Fig. 5.1");
const QLAMBDA_NOTES: Source = Source::notes("Ex. 6.2, Fig. 6.2");
const REPLAY_NOTES: Source = Source::notes("Ex. 6.4, Fig. 6.5");

/// One experiment, from the file's own seed (for the figures) and replicated.
struct Replicated {
    config: TabularExperiment,
    /// The result of the file's own seed.
    first: TabularResult,
    /// Per replication: the first trial at which every run's greedy policy is optimal (the
    /// mean curve of wrong actions is 0 and its interval a line); a replication whose runs
    /// are never all optimal counts as the trial after the last.
    reached: Vec<f64>,
}

impl Replicated {
    /// Runs `config` from its seed and [`REPLICATIONS`] times from derived seeds.
    fn run(config: TabularExperiment) -> Result<Self> {
        let robot = cleaning_robot();
        let first = config.solve(&robot)?;
        let never = (config.trials + 1) as f64;
        let reached = replicate(REPLICATIONS, config.seed, |_, seed| {
            let replication = TabularExperiment {
                seed,
                ..config.clone()
            };
            let result = replication.solve(&robot)?;
            Ok(result
                .optimality
                .mean_curve_optimal_at
                .map_or(never, |t| t as f64))
        })?;
        Ok(Replicated {
            config,
            first,
            reached,
        })
    }

    /// The experiment of `file`, replicated.
    fn of_file(file: (&str, &str)) -> Result<Self> {
        Replicated::run(tabular(file)?)
    }

    /// The replications that are never all optimal, counted as the trial after the last.
    fn never(&self) -> String {
        let never = (self.config.trials + 1) as f64;
        let count = self.reached.iter().filter(|&&t| t == never).count();
        format!(
            "{count} of {} replications never all optimal (counted as {never})",
            self.reached.len()
        )
    }

    /// Per replication, this experiment's trial over `other`'s (the same seed).
    fn ratios(&self, other: &Replicated) -> Vec<f64> {
        self.reached
            .iter()
            .zip(&other.reached)
            .map(|(a, b)| a / b)
            .collect()
    }

    /// The mean curve of `metric` with its band, for a figure.
    fn curve(&self, label: &str, metric: Metric) -> Curve {
        Curve::learning(label, self.first.curve(metric))
    }
}

/// The median of `values`.
fn median(values: &[f64]) -> f64 {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    sorted.get(sorted.len() / 2).copied().unwrap_or(f64::NAN)
}

/// The experience-replay experiment in the reading of Alg. 6.3: `N = 10` samples replayed
/// after every step (the 10 most recent, newest first), instead of the file's 10 whole
/// trials at each trial's end.
fn per_step_replay(file: &TabularExperiment) -> Result<TabularExperiment> {
    let TabularAlgorithm::Replay(settings) = &file.algorithm else {
        return Err(Error::Unsupported(format!(
            "experiments/{} is not experience replay",
            REPLAY_FILE.0
        )));
    };
    Ok(TabularExperiment {
        algorithm: TabularAlgorithm::Replay(ExperienceReplay {
            unit: ReplayUnit::Samples,
            when: ReplayWhen::EveryStep,
            order: ReplayOrder::Backward,
            ..*settings
        }),
        ..file.clone()
    })
}

/// The checks of Ex. 5.1, 6.2 and 6.4 and, when wanted, Fig. 5.1, 6.2 and 6.5.
pub(super) fn checks(report: &mut Report<'_>) -> Result<()> {
    let q_learning = Replicated::of_file(Q_LEARNING_FILE)?;
    let seed = q_learning.config.seed;
    report.push(Check::distribution(
        QL,
        QL_NOTES,
        "trial at which the policy is optimal in all 30 runs",
        q_learning.never(),
        "about 42 (the mean curve of wrong actions reaches 0, its interval collapsed)",
        Distribution::of(&q_learning.reached, seed, 42.0),
    ));

    let q_lambda = Replicated::of_file(Q_LAMBDA_FILE)?;
    report.push(Check::distribution(
        QLAMBDA,
        QLAMBDA_NOTES,
        "trial at which the policy is optimal in all 30 runs",
        q_lambda.never(),
        "at most 22 (a fully optimal policy after at most 22 trials in all 30 runs)",
        Distribution::of(&q_lambda.reached, seed, 22.0),
    ));
    report.push(Check::distribution(
        QLAMBDA,
        QLAMBDA_NOTES,
        "that trial, Q(lambda) over Q-learning (same seed)",
        "",
        "22/42 = 0.52 (illustrative; the notes: not statistically significant)",
        Distribution::of(&q_lambda.ratios(&q_learning), seed, 22.0 / 42.0),
    ));

    let whole_trials = Replicated::of_file(REPLAY_FILE)?;
    let per_step = Replicated::run(per_step_replay(&whole_trials.config)?)?;
    for (reading, replay) in [
        (
            "reading 1, 10 whole trials at each trial's end",
            &whole_trials,
        ),
        (
            "reading 2 (Alg. 6.3), 10 samples after every step",
            &per_step,
        ),
    ] {
        let ratios = replay.ratios(&q_lambda);
        let middle = median(&ratios);
        report.push(Check::distribution(
            REPLAY,
            REPLAY_NOTES,
            format!("{reading}: all-runs-optimal trial, replay over Q(lambda)"),
            replay.never(),
            "not by much: no difference (ratio 1) typical",
            Distribution::of(&ratios, seed, 1.0),
        ));
        report.push(Check::claim(
            REPLAY,
            REPLAY_NOTES,
            format!("{reading}: replay better than Q(lambda)"),
            format!(
                "median ratio {} (median trial {} against {})",
                number((middle * 1000.0).round() / 1000.0),
                number(median(&replay.reached)),
                number(median(&q_lambda.reached))
            ),
            "slightly better than Q(lambda): median ratio below 1",
            middle < 1.0,
        ));
    }

    cost_checks(report, &q_learning)?;
    if report.wants_figures() {
        figures(report, &q_learning, &q_lambda, &whole_trials);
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
fn cost_checks(report: &mut Report<'_>, q_learning: &Replicated) -> Result<()> {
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
        Source::notes("§5.2"),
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
        Source::notes("§5.2"),
        "cost per step, |U| = 3: greedy, exploring",
        format!("{}, {}", number(sarsa[0]), number(sarsa[1])),
        format!("2+|U| = {}, 2", expected[0]),
        sarsa == expected,
    ));
    Ok(())
}

/// `, all runs optimal at trial t` of the file's seed, for captions.
fn regenerated(seeded: &Replicated) -> String {
    match seeded.first.optimality.mean_curve_optimal_at {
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

fn figures(
    report: &mut Report<'_>,
    q_learning: &Replicated,
    q_lambda: &Replicated,
    replay: &Replicated,
) {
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
