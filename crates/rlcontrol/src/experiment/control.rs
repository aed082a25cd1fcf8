//! Online learning experiments on continuous systems (SPEC §9–§10): `runs` seeded runs of an
//! online learner in parallel; after every trial the learned policy is evaluated greedily
//! (without exploration) by its discounted return from the system's test state. The curves get
//! a mean and 95% confidence interval across runs, and each run reports the first trial (and
//! environment step) at which its greedy return is within a given fraction of a reference
//! return — by default that of fuzzy Q-iteration on a fine grid.
//!
//! ```toml
//! name = "Approximate Q-learning, DC motor"
//! system = "dc-motor"
//! actions = [-10, -5, 0, 5, 10]
//! runs = 10
//! trials = 100
//! max_steps = 200
//! seed = 1
//! [algorithm]
//! kind = "approx-q-learning"
//! alpha = { kind = "constant", value = 0.1 }
//! exploration = { kind = "epsilon-greedy", epsilon = { kind = "constant", value = 0.1 } }
//! [approximator]
//! kind = "triangular"
//! centres = [15, 15]
//! ```

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::parse_toml;
use crate::approx::{AnyFeatures, ApproximatorSpec, Features};
use crate::error::{Error, Result};
use crate::eval::{MeanInterval, greedy_return, mean_interval, rollout};
use crate::explore::{Exploration, Schedule};
use crate::learning::{Flow, TrialSummary, run_trials};
use crate::mdp::{DiscreteActions, Environment, System};
use crate::observe::NoObserver;
use crate::offline::{FuzzyQIteration, VectorState, state_box};
use crate::online::actor_critic::{ActorCritic, ActorCriticAgent};
use crate::online::{ApproximateRule, ApproximateTd, OnlineLspi};
use crate::random::{derive_seed, seeded};

/// The online learner and its settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum OnlineAlgorithm {
    /// Approximate Q-learning (Alg. 9.1).
    ApproxQLearning {
        /// Learning rate.
        alpha: Schedule,
        /// Exploration.
        exploration: Exploration,
    },
    /// Approximate SARSA (Alg. 9.2).
    ApproxSarsa {
        /// Learning rate.
        alpha: Schedule,
        /// Exploration.
        exploration: Exploration,
    },
    /// Approximate Q(λ) (Alg. 10.1).
    ApproxQLambda {
        /// Learning rate.
        alpha: Schedule,
        /// Exploration.
        exploration: Exploration,
        /// Trace decay.
        lambda: f64,
        /// Watkins' reset after exploratory actions.
        #[serde(default = "yes")]
        watkins_reset: bool,
    },
    /// Approximate experience-replay Q-learning (Alg. 10.2).
    ApproxReplay {
        /// Learning rate.
        alpha: Schedule,
        /// Exploration.
        exploration: Exploration,
        /// Samples replayed per step.
        replays: usize,
        /// Replay order.
        #[serde(default)]
        order: crate::td::ReplayOrder,
        /// Buffer size.
        #[serde(default = "capacity")]
        capacity: usize,
    },
    /// Online LSPI.
    OnlineLspi(OnlineLspi),
    /// Actor-critic (Alg. 9.3) with continuous actions.
    ActorCritic(ActorCritic),
}

fn yes() -> bool {
    true
}

fn capacity() -> usize {
    100_000
}

impl OnlineAlgorithm {
    /// The algorithm's name.
    pub fn name(&self) -> &'static str {
        match self {
            OnlineAlgorithm::ApproxQLearning { .. } => "approx-q-learning",
            OnlineAlgorithm::ApproxSarsa { .. } => "approx-sarsa",
            OnlineAlgorithm::ApproxQLambda { .. } => "approx-q-lambda",
            OnlineAlgorithm::ApproxReplay { .. } => "approx-replay",
            OnlineAlgorithm::OnlineLspi(_) => "online-lspi",
            OnlineAlgorithm::ActorCritic(_) => "actor-critic",
        }
    }

    /// The TD settings of the Q-based methods.
    fn td(&self) -> Option<ApproximateTd> {
        let (alpha, exploration, rule) = match *self {
            OnlineAlgorithm::ApproxQLearning { alpha, exploration } => {
                (alpha, exploration, ApproximateRule::QLearning)
            }
            OnlineAlgorithm::ApproxSarsa { alpha, exploration } => {
                (alpha, exploration, ApproximateRule::Sarsa)
            }
            OnlineAlgorithm::ApproxQLambda {
                alpha,
                exploration,
                lambda,
                watkins_reset,
            } => (
                alpha,
                exploration,
                ApproximateRule::QLambda {
                    lambda,
                    watkins_reset,
                },
            ),
            OnlineAlgorithm::ApproxReplay {
                alpha,
                exploration,
                replays,
                order,
                capacity,
            } => (
                alpha,
                exploration,
                ApproximateRule::Replay {
                    replays,
                    order,
                    capacity,
                },
            ),
            _ => return None,
        };
        Some(ApproximateTd {
            alpha,
            exploration,
            rule,
        })
    }
}

/// The reference the learned policies are measured against.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum ReferenceSpec {
    /// Fuzzy Q-iteration with the experiment's discrete actions on a triangular grid.
    FuzzyQIteration {
        /// Centres per dimension.
        centres: Vec<usize>,
    },
    /// A known return from the test state.
    Return {
        /// The value.
        value: f64,
    },
}

impl Default for ReferenceSpec {
    fn default() -> Self {
        ReferenceSpec::FuzzyQIteration {
            centres: vec![101, 101],
        }
    }
}

fn runs() -> usize {
    10
}
fn evaluation_steps() -> usize {
    300
}
fn within() -> f64 {
    0.05
}

/// An online-learning experiment on a continuous system.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlExperimentConfig {
    /// A title.
    #[serde(default)]
    pub name: Option<String>,
    /// The continuous system (`dc-motor`, `pendulum`, with parameters).
    pub system: String,
    /// Discrete actions of the Q-based learners (actor-critic uses the continuous range).
    #[serde(default)]
    pub actions: Vec<f64>,
    /// Independent runs.
    #[serde(default = "runs")]
    pub runs: usize,
    /// Trials per run.
    pub trials: usize,
    /// Steps per trial (trials are truncated there).
    pub max_steps: usize,
    /// Master seed.
    #[serde(default)]
    pub seed: u64,
    /// The learner.
    pub algorithm: OnlineAlgorithm,
    /// The linear basis of the Q-function (or of actor and critic).
    pub approximator: ApproximatorSpec,
    /// Steps of the greedy evaluation rollout after each trial.
    #[serde(default = "evaluation_steps")]
    pub evaluation_steps: usize,
    /// The reference return.
    #[serde(default)]
    pub reference: ReferenceSpec,
    /// A run has "reached the reference" when its greedy return is within this fraction of it.
    #[serde(default = "within")]
    pub within: f64,
    /// What to write.
    #[serde(default)]
    pub output: super::OutputConfig,
}

impl ControlExperimentConfig {
    /// Parses an experiment from TOML text.
    pub fn from_toml(text: &str) -> Result<Self> {
        let config: ControlExperimentConfig = parse_toml(text)?;
        config.check()?;
        Ok(config)
    }

    /// Reads and parses an experiment file.
    pub fn from_file(path: impl AsRef<std::path::Path>) -> Result<Self> {
        let path = path.as_ref();
        let config: Self = super::config::read_toml(path)?;
        config.check().map_err(|e| e.in_file(path))?;
        Ok(config)
    }

    /// Checks the counts and the action list.
    pub fn check(&self) -> Result<()> {
        for (name, value) in [
            ("runs", self.runs),
            ("trials", self.trials),
            ("max_steps", self.max_steps),
            ("evaluation_steps", self.evaluation_steps),
        ] {
            if value == 0 {
                return Err(Error::setting(name, 0, "at least 1"));
            }
        }
        if !matches!(self.algorithm, OnlineAlgorithm::ActorCritic(_))
            && (self.actions.is_empty() || self.actions.iter().any(|a| !a.is_finite()))
        {
            return Err(Error::setting(
                "actions",
                format!("{:?}", self.actions),
                "finite discrete action values, at least one",
            ));
        }
        if !(self.within.is_finite() && self.within >= 0.0) {
            return Err(Error::setting("within", self.within, "a fraction ≥ 0"));
        }
        if !self.approximator.is_linear() {
            return Err(Error::Unsupported(format!(
                "the online learners need a linear basis, not {}",
                self.approximator.name()
            )));
        }
        Ok(())
    }

    /// The title: `name`, or the algorithm on the system.
    pub fn title(&self) -> String {
        self.name
            .clone()
            .unwrap_or_else(|| format!("{} on {}", self.algorithm.name(), self.system))
    }
}

/// One run's curves.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ControlRun {
    /// Run index.
    pub run: usize,
    /// Its seed.
    pub seed: u64,
    /// Greedy return from the test state after each trial.
    pub greedy_return: Vec<f64>,
    /// Return of each (exploring) trial from its initial state.
    pub trial_return: Vec<f64>,
    /// Steps of each trial.
    pub steps: Vec<f64>,
    /// The first trial (from 1) whose greedy return is within the margin of the reference.
    pub reached_at_trial: Option<usize>,
    /// Environment steps taken up to and including that trial.
    pub reached_at_step: Option<u64>,
    /// Mean greedy return of the final policy over the evaluation states given to the runner
    /// (NaN when none were given).
    pub mean_return: f64,
    /// The greedy trajectory of the final policy from the test state: states (row-major,
    /// one more than the actions), applied action values and rewards.
    pub trajectory: TrajectoryRecord,
}

/// A trajectory as flat numbers.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct TrajectoryRecord {
    /// State dimension.
    pub dimension: usize,
    /// `x_0 … x_K`, row-major.
    pub states: Vec<f64>,
    /// `u_0 … u_{K−1}` as action values.
    pub actions: Vec<f64>,
    /// `r_1 … r_K`.
    pub rewards: Vec<f64>,
}

impl TrajectoryRecord {
    fn of<X: VectorState>(trajectory: &crate::eval::Trajectory<X, f64>) -> Self {
        TrajectoryRecord {
            dimension: trajectory.states.first().map_or(0, |x| x.as_slice().len()),
            states: trajectory
                .states
                .iter()
                .flat_map(|x| x.as_slice().to_vec())
                .collect(),
            actions: trajectory.actions.clone(),
            rewards: trajectory.rewards.clone(),
        }
    }

    /// The last state.
    pub fn final_state(&self) -> &[f64] {
        &self.states[self.states.len() - self.dimension..]
    }
}

/// What an online experiment produced.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ControlResult {
    /// Per-run curves.
    pub runs: Vec<ControlRun>,
    /// The reference return from the test state.
    pub reference: f64,
    /// Mean and 95% interval of the greedy return per trial.
    pub greedy_return: Vec<MeanInterval>,
    /// Mean and 95% interval of the trial return per trial.
    pub trial_return: Vec<MeanInterval>,
    /// Runs whose greedy return reached the reference margin.
    pub runs_reaching: usize,
    /// Mean and interval of the trial at which the runs that reach it do.
    pub trials_to_reach: Option<MeanInterval>,
    /// Mean and interval of the environment steps until then.
    pub steps_to_reach: Option<MeanInterval>,
    /// Environment steps over all runs.
    pub total_steps: u64,
}

/// The reference return of `config` for `system` (restricted to the discrete actions).
fn reference<S>(config: &ControlExperimentConfig, system: &DiscreteActions<S>) -> Result<f64>
where
    S: System<Action = f64>,
    S::State: VectorState,
{
    match &config.reference {
        ReferenceSpec::Return { value } => Ok(*value),
        ReferenceSpec::FuzzyQIteration { centres } => {
            let (low, high) = state_box(system)?;
            let grid = crate::approx::basis::TriangularGrid::uniform(&low, &high, centres)?;
            let points: Vec<f64> = (0..grid.len()).flat_map(|i| grid.centre(i)).collect();
            let fuzzy = FuzzyQIteration {
                tolerance: 1e-8,
                max_iterations: 100_000,
            }
            .solve(system, grid, &points)?;
            Ok(greedy_return(
                system,
                &fuzzy.q,
                system.test_state(),
                config.evaluation_steps,
            ))
        }
    }
}

/// Runs `config` on the continuous `system`; `on_trial` is called after every trial. The final
/// policy of each run is also evaluated from every state of `evaluation` (e.g.
/// `DcMotor::evaluation_states()`).
pub fn run_control_experiment<S>(
    config: &ControlExperimentConfig,
    system: &S,
    evaluation: &[S::State],
    on_trial: &(dyn Fn() + Sync),
) -> Result<ControlResult>
where
    S: System<Action = f64> + Clone,
    S::State: VectorState,
{
    config.check()?;
    let (low, high) = state_box(system)?;
    let features = config.approximator.build(&low, &high)?;
    let discrete = DiscreteActions::new(
        system.clone(),
        if config.actions.is_empty() {
            vec![0.0]
        } else {
            config.actions.clone()
        },
    )?;
    let reference = reference(config, &discrete)?;
    let context = RunContext {
        config,
        system,
        discrete: &discrete,
        features: &features,
        reference,
        evaluation,
    };
    // Validate the settings once before the runs.
    one_run(&context, 0, &|| {}, true)?;
    let runs: Vec<ControlRun> = (0..config.runs)
        .into_par_iter()
        .map(|run| one_run(&context, run, on_trial, false))
        .collect::<Result<_>>()?;
    let trials = config.trials;
    let curve = |pick: &dyn Fn(&ControlRun) -> &Vec<f64>| -> Vec<MeanInterval> {
        (0..trials)
            .map(|t| mean_interval(&runs.iter().map(|r| pick(r)[t]).collect::<Vec<_>>()))
            .collect()
    };
    let greedy = curve(&|r| &r.greedy_return);
    let trial_return = curve(&|r| &r.trial_return);
    let reached: Vec<f64> = runs
        .iter()
        .filter_map(|r| r.reached_at_trial)
        .map(|t| t as f64)
        .collect();
    let reached_steps: Vec<f64> = runs
        .iter()
        .filter_map(|r| r.reached_at_step)
        .map(|s| s as f64)
        .collect();
    Ok(ControlResult {
        reference,
        greedy_return: greedy,
        trial_return,
        runs_reaching: reached.len(),
        trials_to_reach: (!reached.is_empty()).then(|| mean_interval(&reached)),
        steps_to_reach: (!reached_steps.is_empty()).then(|| mean_interval(&reached_steps)),
        total_steps: runs
            .iter()
            .map(|r| r.steps.iter().sum::<f64>() as u64)
            .sum(),
        runs,
    })
}

/// What every run of an experiment shares.
struct RunContext<'a, S: System> {
    config: &'a ControlExperimentConfig,
    system: &'a S,
    discrete: &'a DiscreteActions<S>,
    features: &'a AnyFeatures,
    reference: f64,
    evaluation: &'a [S::State],
}

fn mean<T>(items: &[T], value: impl Fn(&T) -> f64) -> f64 {
    if items.is_empty() {
        return f64::NAN;
    }
    items.iter().map(value).sum::<f64>() / items.len() as f64
}

fn one_run<S>(
    context: &RunContext<S>,
    run: usize,
    on_trial: &(dyn Fn() + Sync),
    check_only: bool,
) -> Result<ControlRun>
where
    S: System<Action = f64> + Clone,
    S::State: VectorState,
{
    let RunContext {
        config,
        system,
        features,
        reference,
        evaluation,
        ..
    } = *context;
    let seed = derive_seed(config.seed, run as u64);
    let (agent_seed, env_seed) = (derive_seed(seed, 1), derive_seed(seed, 0));
    let gamma = system.gamma();
    let actions = config.actions.len().max(1);
    let trials = if check_only { 0 } else { config.trials };
    let target = reference * (1.0 + config.within.copysign(-reference));
    let mut curves = ControlRun {
        run,
        seed,
        greedy_return: Vec::with_capacity(trials),
        trial_return: Vec::with_capacity(trials),
        steps: Vec::with_capacity(trials),
        reached_at_trial: None,
        reached_at_step: None,
        mean_return: f64::NAN,
        trajectory: TrajectoryRecord::default(),
    };
    let mut steps_so_far = 0u64;
    let mut record =
        |curves: &mut ControlRun, summary: &crate::learning::TrialSummary, value: f64| {
            steps_so_far += summary.steps as u64;
            curves.greedy_return.push(value);
            curves.trial_return.push(summary.discounted_return);
            curves.steps.push(summary.steps as f64);
            if curves.reached_at_trial.is_none() && value >= target {
                curves.reached_at_trial = Some(summary.trial + 1);
                curves.reached_at_step = Some(steps_so_far);
            }
            on_trial();
        };
    let x0 = system.test_state();
    match &config.algorithm {
        OnlineAlgorithm::ActorCritic(settings) => {
            let mut agent =
                settings.agent(features.clone(), features.clone(), gamma, agent_seed)?;
            let mut env = Environment::new(system.clone(), config.max_steps, env_seed);
            run_trials(
                &mut env,
                &mut agent,
                trials,
                &mut NoObserver,
                |summary, agent| {
                    let value = actor_return(system, agent, x0.clone(), config.evaluation_steps);
                    record(&mut curves, summary, value);
                    Flow::Continue
                },
            );
            let trajectory = rollout(
                system,
                |x: &S::State| agent.policy_action(x.as_slice()),
                x0,
                config.evaluation_steps,
                &mut seeded(0),
            );
            curves.trajectory = TrajectoryRecord::of(&trajectory);
            curves.mean_return = mean(evaluation, |x| {
                actor_return(system, &agent, x.clone(), config.evaluation_steps)
            });
        }
        OnlineAlgorithm::OnlineLspi(settings) => {
            let mut agent = settings.agent(features.clone(), actions, gamma, agent_seed)?;
            let on_trial = &mut |summary: &TrialSummary, value| record(&mut curves, summary, value);
            let (trajectory, mean_return) =
                drive_q_agent(context, &mut agent, |a| a.q(), env_seed, trials, on_trial);
            curves.trajectory = trajectory;
            curves.mean_return = mean_return;
        }
        other => {
            let td = other.td().expect("the remaining algorithms are TD methods");
            let mut agent = td.agent(features.clone(), actions, gamma, agent_seed)?;
            let on_trial = &mut |summary: &TrialSummary, value| record(&mut curves, summary, value);
            let (trajectory, mean_return) =
                drive_q_agent(context, &mut agent, |a| a.q(), env_seed, trials, on_trial);
            curves.trajectory = trajectory;
            curves.mean_return = mean_return;
        }
    }
    Ok(curves)
}

/// Runs a Q-based agent on the discrete-action system, evaluating its greedy policy after
/// every trial; returns the final greedy trajectory and mean return over the evaluation set.
fn drive_q_agent<S, A>(
    context: &RunContext<S>,
    agent: &mut A,
    q: impl Fn(&A) -> &crate::approx::LinearQ<AnyFeatures>,
    env_seed: u64,
    trials: usize,
    on_trial: &mut dyn FnMut(&TrialSummary, f64),
) -> (TrajectoryRecord, f64)
where
    S: System<Action = f64> + Clone,
    S::State: VectorState,
    A: crate::learning::Agent<S::State, usize>,
{
    let (config, discrete) = (context.config, context.discrete);
    let x0 = discrete.test_state();
    let steps = config.evaluation_steps;
    let mut env = Environment::new(discrete.clone(), config.max_steps, env_seed);
    run_trials(
        &mut env,
        agent,
        trials,
        &mut NoObserver,
        |summary, agent| {
            on_trial(
                summary,
                greedy_return(discrete, q(agent), x0.clone(), steps),
            );
            Flow::Continue
        },
    );
    let trajectory = greedy_record(discrete, q(agent), x0, steps);
    let mean_return = mean(context.evaluation, |x| {
        greedy_return(discrete, q(agent), x.clone(), steps)
    });
    (trajectory, mean_return)
}

fn greedy_record<S, Q>(
    system: &DiscreteActions<S>,
    q: &Q,
    x0: S::State,
    steps: usize,
) -> TrajectoryRecord
where
    S: System<Action = f64>,
    S::State: VectorState,
    Q: crate::approx::QApproximator,
{
    let t = crate::eval::greedy_trajectory(system, q, x0, steps);
    let values = crate::eval::Trajectory {
        states: t.states,
        actions: t.actions.iter().map(|&u| system.actions()[u]).collect(),
        rewards: t.rewards,
        terminated: t.terminated,
    };
    TrajectoryRecord::of(&values)
}

/// The discounted return of the actor's noise-free policy from `x0`.
fn actor_return<S, F, G>(
    system: &S,
    agent: &ActorCriticAgent<F, G>,
    x0: S::State,
    steps: usize,
) -> f64
where
    S: System<Action = f64>,
    S::State: VectorState,
    F: Features,
    G: Features,
{
    rollout(
        system,
        |x: &S::State| agent.policy_action(x.as_slice()),
        x0,
        steps,
        &mut seeded(0),
    )
    .discounted_return(system.gamma())
}
