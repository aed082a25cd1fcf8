//! Tabular learning experiments: `runs` seeded runs of a learner on a finite MDP; after every
//! trial, the distance to `Q*` (by Q-iteration), the number of states with a non-optimal
//! greedy action, the return and the steps, with the mean and 95% confidence interval across
//! runs.
//!
//! ```toml
//! name = "Q-learning on the cleaning robot (Ex. 5.1)"
//! system = "cleaning-robot"
//! runs = 30
//! trials = 50
//! seed = 1
//! max_steps = 100
//!
//! [algorithm]
//! kind = "q-learning"
//! alpha = { kind = "exponential", initial = 1.0, decay = 0.99, per = "trial" }
//! exploration = { kind = "epsilon-greedy", epsilon = { kind = "exponential", initial = 1.0, decay = 0.99, per = "trial" } }
//!
//! [output]
//! plots = ["svg", "png"]
//! ```
//!
//! Run `i` gets the seed `derive_seed(master, i)`; its environment and its agent get
//! `derive_seed(run_seed, 0)` and `derive_seed(run_seed, 1)`.

use serde::{Deserialize, Serialize};

use super::parallel::parallel_runs;
use super::{Metric, OutputConfig, load_finite_system};
use crate::dp::QIteration;
use crate::error::{Error, Result};
use crate::eval::{MeanInterval, mean_interval, q_error, wrong_actions};
use crate::learning::{TabularAgent, run_trials};
use crate::mc::{McPolicyIteration, OptimisticMc};
use crate::mdp::{Environment, FiniteMdp};
use crate::memory::Size;
use crate::observe::{NoObserver, Observer};
use crate::random::derive_seed;
use crate::solver::{Solver, Termination};
use crate::tabular::QTable;
use crate::td::{DynaQ, ExpectedSarsa, ExperienceReplay, QLambda, QLearning, Sarsa, SarsaLambda};
use crate::validate::{self, Settings};

/// A tabular learner with its settings, selected by `kind` in an experiment file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum TabularAlgorithm {
    /// Q-learning (Alg. 5.1).
    QLearning(QLearning),
    /// SARSA (Alg. 5.2).
    Sarsa(Sarsa),
    /// Expected SARSA.
    ExpectedSarsa(ExpectedSarsa),
    /// Watkins' Q(λ) (Alg. 6.1).
    QLambda(QLambda),
    /// SARSA(λ) (Alg. 6.2).
    SarsaLambda(SarsaLambda),
    /// Experience-replay Q-learning or SARSA (Alg. 6.3).
    Replay(ExperienceReplay),
    /// Dyna-Q (Alg. 6.4).
    DynaQ(DynaQ),
    /// Monte Carlo policy iteration (Alg. 4.1).
    McPolicyIteration(McPolicyIteration),
    /// Optimistic Monte Carlo (Alg. 4.2).
    OptimisticMc(OptimisticMc),
}

/// The names of the tabular algorithms, as written in experiment files and on the command line.
pub const TABULAR_ALGORITHMS: &[&str] = &[
    "q-learning",
    "sarsa",
    "expected-sarsa",
    "q-lambda",
    "sarsa-lambda",
    "replay",
    "dyna-q",
    "mc-policy-iteration",
    "optimistic-mc",
];

impl TabularAlgorithm {
    /// The algorithm's name.
    pub fn name(&self) -> &'static str {
        match self {
            TabularAlgorithm::QLearning(_) => "q-learning",
            TabularAlgorithm::Sarsa(_) => "sarsa",
            TabularAlgorithm::ExpectedSarsa(_) => "expected-sarsa",
            TabularAlgorithm::QLambda(_) => "q-lambda",
            TabularAlgorithm::SarsaLambda(_) => "sarsa-lambda",
            TabularAlgorithm::Replay(_) => "replay",
            TabularAlgorithm::DynaQ(_) => "dyna-q",
            TabularAlgorithm::McPolicyIteration(_) => "mc-policy-iteration",
            TabularAlgorithm::OptimisticMc(_) => "optimistic-mc",
        }
    }

    /// The learner's settings, checked.
    pub fn check(&self) -> Result<()> {
        match self {
            TabularAlgorithm::QLearning(s) => s.check(),
            TabularAlgorithm::Sarsa(s) => s.check(),
            TabularAlgorithm::ExpectedSarsa(s) => s.check(),
            TabularAlgorithm::QLambda(s) => s.check(),
            TabularAlgorithm::SarsaLambda(s) => s.check(),
            TabularAlgorithm::Replay(s) => s.check(),
            TabularAlgorithm::DynaQ(s) => s.check(),
            TabularAlgorithm::McPolicyIteration(s) => s.check(),
            TabularAlgorithm::OptimisticMc(s) => s.check(),
        }
    }

    /// A running agent for `mdp` seeded by `seed`; validates the settings.
    pub fn agent(&self, mdp: &FiniteMdp, seed: u64) -> Result<Box<dyn TabularAgent + Send>> {
        Ok(match self {
            TabularAlgorithm::QLearning(s) => Box::new(s.agent(mdp, seed)?),
            TabularAlgorithm::Sarsa(s) => Box::new(s.agent(mdp, seed)?),
            TabularAlgorithm::ExpectedSarsa(s) => Box::new(s.agent(mdp, seed)?),
            TabularAlgorithm::QLambda(s) => Box::new(s.agent(mdp, seed)?),
            TabularAlgorithm::SarsaLambda(s) => Box::new(s.agent(mdp, seed)?),
            TabularAlgorithm::Replay(s) => Box::new(s.agent(mdp, seed)?),
            TabularAlgorithm::DynaQ(s) => Box::new(s.agent(mdp, seed)?),
            TabularAlgorithm::McPolicyIteration(s) => Box::new(s.agent(mdp, seed)?),
            TabularAlgorithm::OptimisticMc(s) => Box::new(s.agent(mdp, seed)?),
        })
    }

    /// A running agent over `states × actions` for an environment known only through its steps
    /// (no model: a Gymnasium environment), with discount `gamma` and its generator seeded by
    /// `seed`; validates the settings. The TD learners and Dyna-Q start from their `initial_q`
    /// in every state (no state is known to be terminal), the Monte Carlo methods from 0.
    /// `gamma = 1` is accepted (every trial of [`run_trials`] ends, terminated or at the step
    /// limit): whoever knows the task continues forever refuses it
    /// ([`validate::episodic_gamma`]).
    ///
    /// ```
    /// use rlcontrol::experiment::presets::tabular_algorithm;
    /// let learner = tabular_algorithm("dyna-q").unwrap();
    /// let agent = learner.agent_for(16, 4, 1.0, 7).unwrap();
    /// assert_eq!((agent.q().num_states(), agent.q().num_actions()), (16, 4));
    /// assert!(learner.agent_for(16, 4, 1.5, 7).is_err());
    /// ```
    pub fn agent_for(
        &self,
        states: usize,
        actions: usize,
        gamma: f64,
        seed: u64,
    ) -> Result<Box<dyn TabularAgent + Send>> {
        let table = |initial_q: f64| -> Result<QTable> {
            validate::finite("initial_q", initial_q)?;
            QTable::filled(states, actions, initial_q)
        };
        Ok(match self {
            TabularAlgorithm::QLearning(s) => {
                Box::new(s.agent_with(table(s.initial_q)?, gamma, seed)?)
            }
            TabularAlgorithm::Sarsa(s) => {
                Box::new(s.agent_with(table(s.initial_q)?, gamma, seed)?)
            }
            TabularAlgorithm::ExpectedSarsa(s) => {
                Box::new(s.agent_with(table(s.initial_q)?, gamma, seed)?)
            }
            TabularAlgorithm::QLambda(s) => {
                Box::new(s.agent_with(table(s.initial_q)?, gamma, seed)?)
            }
            TabularAlgorithm::SarsaLambda(s) => {
                Box::new(s.agent_with(table(s.initial_q)?, gamma, seed)?)
            }
            TabularAlgorithm::Replay(s) => {
                Box::new(s.agent_with(table(s.initial_q)?, gamma, seed)?)
            }
            TabularAlgorithm::DynaQ(s) => {
                Box::new(s.agent_with(table(s.initial_q)?, gamma, seed)?)
            }
            TabularAlgorithm::McPolicyIteration(s) => {
                Box::new(s.agent_for(states, actions, gamma, seed)?)
            }
            TabularAlgorithm::OptimisticMc(s) => {
                Box::new(s.agent_for(states, actions, gamma, seed)?)
            }
        })
    }

    /// A running agent for `mdp` that starts from the Q-table `q` (a saved table, to go on
    /// learning) instead of `initial_q`; the TD learners only (Dyna-Q and the Monte Carlo
    /// methods keep a model or returns besides Q, which a table does not hold).
    ///
    /// ```
    /// use rlcontrol::experiment::TabularAlgorithm;
    /// use rlcontrol::tabular::QTable;
    /// use rlcontrol::td::QLearning;
    /// let robot = rlcontrol::systems::cleaning_robot();
    /// let learner = TabularAlgorithm::QLearning(QLearning::default());
    /// let q = QTable::from_rows(&[[0.0, 1.0]; 6]);
    /// let agent = learner.agent_from(&robot, q.clone(), 7).unwrap();
    /// assert_eq!(agent.q(), &q);
    /// assert!(learner.agent_from(&robot, QTable::zeros(5, 2), 7).is_err()); // another model's
    /// ```
    pub fn agent_from(
        &self,
        mdp: &FiniteMdp,
        q: QTable,
        seed: u64,
    ) -> Result<Box<dyn TabularAgent + Send>> {
        let (states, actions) = (mdp.num_states(), mdp.num_actions());
        if (q.num_states(), q.num_actions()) != (states, actions) {
            return Err(Error::Shape(format!(
                "the Q-table has {} × {} values; the model has {states} states × {actions} actions",
                q.num_states(),
                q.num_actions()
            )));
        }
        if let Some(k) = q.values().iter().position(|v| !v.is_finite()) {
            return Err(Error::Format(format!(
                "the Q-table holds {} at state {}, action {}; a learner starts from finite values",
                q.values()[k],
                k / actions,
                k % actions
            )));
        }
        let gamma = mdp.gamma();
        validate::episodic_gamma("gamma", gamma, mdp.terminal_states().contains(&true))?;
        Ok(match self {
            TabularAlgorithm::QLearning(s) => Box::new(s.agent_with(q, gamma, seed)?),
            TabularAlgorithm::Sarsa(s) => Box::new(s.agent_with(q, gamma, seed)?),
            TabularAlgorithm::ExpectedSarsa(s) => Box::new(s.agent_with(q, gamma, seed)?),
            TabularAlgorithm::QLambda(s) => Box::new(s.agent_with(q, gamma, seed)?),
            TabularAlgorithm::SarsaLambda(s) => Box::new(s.agent_with(q, gamma, seed)?),
            TabularAlgorithm::Replay(s) => Box::new(s.agent_with(q, gamma, seed)?),
            TabularAlgorithm::DynaQ(_)
            | TabularAlgorithm::McPolicyIteration(_)
            | TabularAlgorithm::OptimisticMc(_) => {
                return Err(Error::Unsupported(format!(
                    "{} cannot start from a saved Q-table (it keeps a model or returns besides Q); \
                     the TD learners can: q-learning, sarsa, expected-sarsa, q-lambda, sarsa-lambda, replay",
                    self.name()
                )));
            }
        })
    }
}

fn default_runs() -> usize {
    super::presets::TABULAR_RUNS
}

fn default_max_steps() -> usize {
    super::presets::TABULAR_MAX_STEPS
}

/// A tabular learning experiment: `runs` independent runs of `trials` trials each.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TabularExperiment {
    /// A title for plots and summaries.
    #[serde(default)]
    pub name: Option<String>,
    /// The system: a built-in finite system (`name:key=value,...`) or a `.npz`/`.json` file.
    pub system: String,
    /// A discount factor overriding the system's.
    #[serde(default)]
    pub gamma: Option<f64>,
    /// Independent runs (≥ 1).
    #[serde(default = "default_runs")]
    pub runs: usize,
    /// Trials per run (≥ 1).
    pub trials: usize,
    /// Master seed; run `i` uses `derive_seed(seed, i)`.
    #[serde(default)]
    pub seed: u64,
    /// Step limit of a trial (≥ 1; the trial is truncated there).
    #[serde(default = "default_max_steps")]
    pub max_steps: usize,
    /// The learner and its settings.
    pub algorithm: TabularAlgorithm,
    /// What to write.
    #[serde(default)]
    pub output: OutputConfig,
}

impl Settings for TabularExperiment {
    fn check(&self) -> Result<()> {
        validate::at_least("runs", self.runs, 1)?;
        validate::at_least("trials", self.trials, 1)?;
        validate::at_least("max_steps", self.max_steps, 1)?;
        if let Some(gamma) = self.gamma {
            validate::gamma("gamma", gamma)?;
        }
        super::ensure_curves_fit(self.runs, self.trials, 4)?;
        self.algorithm.check()
    }
}

impl TabularExperiment {
    /// The title: `name`, or the algorithm on the system.
    pub fn title(&self) -> String {
        self.name
            .clone()
            .unwrap_or_else(|| format!("{} on {}", self.algorithm.name(), self.system))
    }

    /// The model of `system` with the experiment's discount factor.
    pub fn model(&self) -> Result<FiniteMdp> {
        load_finite_system(&self.system, self.gamma)
    }

    /// Runs the experiment on its own system.
    pub fn run(&self, observer: &mut dyn Observer) -> Result<TabularResult> {
        self.solve_observed(&self.model()?, observer)
    }
}

/// Tolerance on `Q*` values when deciding whether an action is optimal.
pub const OPTIMAL_ACTION_TOLERANCE: f64 = 1e-9;

/// The curves of one run: one value per trial and metric.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[non_exhaustive]
pub struct RunCurves {
    /// Run index.
    pub run: usize,
    /// The run's seed.
    pub seed: u64,
    /// `‖Q − Q*‖∞` after each trial.
    pub q_error: Vec<f64>,
    /// States with a non-optimal greedy action after each trial.
    pub wrong_actions: Vec<f64>,
    /// Discounted return of each trial from its initial state.
    pub returns: Vec<f64>,
    /// Steps of each trial.
    pub steps: Vec<f64>,
    /// The Q-table at the end of the run.
    pub final_q: QTable,
}

impl RunCurves {
    /// The curve of `metric`.
    pub fn metric(&self, metric: Metric) -> &[f64] {
        match metric {
            Metric::QError => &self.q_error,
            Metric::WrongActions => &self.wrong_actions,
            Metric::Return => &self.returns,
            Metric::Steps => &self.steps,
        }
    }

    /// Number of trials recorded.
    pub fn trials(&self) -> usize {
        self.steps.len()
    }

    /// The first trial (from 1) after which the greedy policy is optimal in every state.
    pub fn first_optimal(&self) -> Option<usize> {
        self.wrong_actions
            .iter()
            .position(|&w| w == 0.0)
            .map(|t| t + 1)
    }

    /// The first trial (from 1) from which the policy stays optimal to the end.
    pub fn optimal_from(&self) -> Option<usize> {
        let last_wrong = self.wrong_actions.iter().rposition(|&w| w > 0.0);
        match last_wrong {
            None => Some(1),
            Some(t) if t + 1 < self.wrong_actions.len() => Some(t + 2),
            Some(_) => None,
        }
    }

    fn truncate(&mut self, trials: usize) {
        self.q_error.truncate(trials);
        self.wrong_actions.truncate(trials);
        self.returns.truncate(trials);
        self.steps.truncate(trials);
    }
}

/// When the runs' policies became optimal.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct Optimality {
    /// Runs whose final greedy policy is optimal.
    pub runs_optimal_at_end: usize,
    /// Per run: the first trial with an optimal policy.
    pub first_optimal: Vec<Option<usize>>,
    /// Per run: the trial from which the policy stays optimal.
    pub optimal_from: Vec<Option<usize>>,
    /// Mean of `optimal_from` over the runs that end optimal.
    pub mean_optimal_from: Option<f64>,
    /// Largest `first_optimal` (when every run reaches an optimal policy).
    pub max_first_optimal: Option<usize>,
    /// The first trial at which the mean number of wrong actions across runs is 0.
    pub mean_curve_optimal_at: Option<usize>,
}

/// Everything a tabular experiment produced.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct TabularResult {
    /// Per-run curves, in run order.
    pub runs: Vec<RunCurves>,
    /// Mean and 95% interval per metric (in [`Metric::ALL`] order) and trial.
    pub aggregate: Vec<Vec<MeanInterval>>,
    /// `Q*` by Q-iteration, the reference of the metrics.
    #[serde(skip)]
    pub q_star: QTable,
    /// When policies became optimal.
    pub optimality: Optimality,
    /// Environment steps over all runs.
    pub total_steps: u64,
    /// [`Termination::IterationLimit`] when every run did all its trials,
    /// [`Termination::Stopped`] when the observer stopped them (the curves then end at the
    /// last trial every run finished).
    pub termination: Termination,
}

impl TabularResult {
    /// Mean and 95% interval of `metric` per trial.
    pub fn curve(&self, metric: Metric) -> &[MeanInterval] {
        &self.aggregate[metric.index()]
    }
}

/// What every run of a tabular experiment shares: the model (with the experiment's γ) and
/// its `Q*`.
struct Prepared {
    mdp: FiniteMdp,
    q_star: QTable,
}

impl TabularExperiment {
    /// The model with the experiment's discount factor and its `Q*`; the settings are checked
    /// and one agent built, so bad settings fail before any work starts.
    fn prepare(&self, mdp: &FiniteMdp) -> Result<Prepared> {
        self.check()?;
        let mdp = match self.gamma {
            Some(gamma) => mdp.clone().with_gamma(gamma)?,
            None => mdp.clone(),
        };
        // Every run keeps its final Q-table.
        crate::memory::ensure(
            "runs",
            self.runs,
            Size::of(self.runs, mdp.num_states())
                .times(mdp.num_actions())
                .times(8),
        )?;
        self.algorithm.agent(&mdp, 0)?;
        let reference = QIteration {
            tolerance: 1e-12,
            max_iterations: 1_000_000,
            ..QIteration::default()
        }
        .solve(&mdp)?;
        if reference.termination != Termination::Converged {
            return Err(Error::Unsupported(
                "Q-iteration did not converge: no Q* to measure the runs against".into(),
            ));
        }
        Ok(Prepared {
            mdp,
            q_star: reference.q,
        })
    }

    /// Runs `runs` (run indices, each seeded from the master seed as in the whole experiment)
    /// on `mdp`, in parallel: a block of a sweep or of a distributed experiment. Assembling the
    /// blocks of every run with [`TabularExperiment::assemble`] gives the experiment's result,
    /// bit for bit.
    pub fn run_block(
        &self,
        mdp: &FiniteMdp,
        runs: std::ops::Range<usize>,
    ) -> Result<Vec<RunCurves>> {
        let prepared = self.prepare(mdp)?;
        let first = runs.start;
        let (curves, _) = parallel_runs(runs.len(), &mut NoObserver, |i, _| {
            one_run(
                self,
                &prepared.mdp,
                &prepared.q_star,
                None,
                first + i,
                &mut |_| std::ops::ControlFlow::Continue(()),
            )
        })?;
        Ok(curves)
    }

    /// The result of the experiment from the curves of all its runs (in run order).
    pub fn assemble(&self, mdp: &FiniteMdp, runs: Vec<RunCurves>) -> Result<TabularResult> {
        let prepared = self.prepare(mdp)?;
        Ok(self.result(runs, prepared.q_star, false))
    }

    fn result(&self, mut runs: Vec<RunCurves>, q_star: QTable, stopped: bool) -> TabularResult {
        let trials = runs.iter().map(RunCurves::trials).min().unwrap_or(0);
        for run in &mut runs {
            run.truncate(trials);
        }
        let aggregate = Metric::ALL
            .iter()
            .map(|&metric| {
                (0..trials)
                    .map(|t| {
                        let values: Vec<f64> = runs.iter().map(|r| r.metric(metric)[t]).collect();
                        let interval = mean_interval(&values);
                        match metric.lower_bound() {
                            Some(bound) => interval.at_least(bound),
                            None => interval,
                        }
                    })
                    .collect()
            })
            .collect::<Vec<Vec<MeanInterval>>>();
        let total_steps = runs
            .iter()
            .map(|r| r.steps.iter().sum::<f64>() as u64)
            .sum();
        let optimality = optimality(&runs, &aggregate[Metric::WrongActions.index()]);
        TabularResult {
            runs,
            aggregate,
            q_star,
            optimality,
            total_steps,
            termination: if stopped && trials < self.trials {
                Termination::Stopped
            } else {
                Termination::IterationLimit
            },
        }
    }
}

impl TabularExperiment {
    /// Runs the experiment on `mdp` as [`Solver::solve_observed`] does, every run starting
    /// from the Q-table `initial` (a saved table: the runs go on learning from it) instead of
    /// the learner's `initial_q`; see [`TabularAlgorithm::agent_from`].
    pub fn run_from(
        &self,
        mdp: &FiniteMdp,
        initial: &QTable,
        observer: &mut dyn Observer,
    ) -> Result<TabularResult> {
        let prepared = self.prepare(mdp)?;
        self.algorithm
            .agent_from(&prepared.mdp, initial.clone(), 0)?;
        let (runs, stopped) = parallel_runs(self.runs, observer, |run, reporter| {
            one_run(
                self,
                &prepared.mdp,
                &prepared.q_star,
                Some(initial),
                run,
                &mut |summary| reporter.trial_end(summary),
            )
        })?;
        Ok(self.result(runs, prepared.q_star, stopped))
    }
}

impl Solver<FiniteMdp> for TabularExperiment {
    type Output = TabularResult;

    /// Runs the experiment on `mdp` (its discount factor replaced by the experiment's, if
    /// set); the observer sees every trial of every run and may stop them all.
    fn solve_observed(
        &self,
        mdp: &FiniteMdp,
        observer: &mut dyn Observer,
    ) -> Result<TabularResult> {
        let prepared = self.prepare(mdp)?;
        let (runs, stopped) = parallel_runs(self.runs, observer, |run, reporter| {
            one_run(
                self,
                &prepared.mdp,
                &prepared.q_star,
                None,
                run,
                &mut |summary| reporter.trial_end(summary),
            )
        })?;
        Ok(self.result(runs, prepared.q_star, stopped))
    }
}

fn one_run(
    config: &TabularExperiment,
    mdp: &FiniteMdp,
    q_star: &QTable,
    initial: Option<&QTable>,
    run: usize,
    report: &mut dyn FnMut(&crate::observe::TrialSummary) -> std::ops::ControlFlow<()>,
) -> Result<RunCurves> {
    let seed = derive_seed(config.seed, run as u64);
    let mut agent = match initial {
        Some(q) => config
            .algorithm
            .agent_from(mdp, q.clone(), derive_seed(seed, 1))?,
        None => config.algorithm.agent(mdp, derive_seed(seed, 1))?,
    };
    let mut env = Environment::new(mdp.clone(), config.max_steps, derive_seed(seed, 0));
    let mut curves = RunCurves {
        run,
        seed,
        q_error: Vec::with_capacity(config.trials),
        wrong_actions: Vec::with_capacity(config.trials),
        returns: Vec::with_capacity(config.trials),
        steps: Vec::with_capacity(config.trials),
        final_q: QTable::zeros(0, 0),
    };
    run_trials(
        &mut env,
        &mut agent,
        config.trials,
        &mut NoObserver,
        |summary, agent| {
            let q = agent.q();
            curves.q_error.push(q_error(q, q_star));
            curves
                .wrong_actions
                .push(wrong_actions(q, q_star, OPTIMAL_ACTION_TOLERANCE) as f64);
            curves.returns.push(summary.discounted_return);
            curves.steps.push(summary.steps as f64);
            report(summary)
        },
    );
    curves.final_q = agent.q().clone();
    Ok(curves)
}

fn optimality(runs: &[RunCurves], wrong: &[MeanInterval]) -> Optimality {
    let first_optimal: Vec<Option<usize>> = runs.iter().map(RunCurves::first_optimal).collect();
    let optimal_from: Vec<Option<usize>> = runs.iter().map(RunCurves::optimal_from).collect();
    let ending: Vec<f64> = optimal_from.iter().flatten().map(|&t| t as f64).collect();
    Optimality {
        runs_optimal_at_end: runs
            .iter()
            .filter(|r| r.wrong_actions.last() == Some(&0.0))
            .count(),
        mean_optimal_from: (!ending.is_empty())
            .then(|| ending.iter().sum::<f64>() / ending.len() as f64),
        max_first_optimal: first_optimal
            .iter()
            .copied()
            .collect::<Option<Vec<usize>>>()
            .and_then(|v| v.into_iter().max()),
        first_optimal,
        optimal_from,
        mean_curve_optimal_at: wrong.iter().position(|m| m.mean == 0.0).map(|t| t + 1),
    }
}
