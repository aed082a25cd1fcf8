//! `rlcontrol learn`: one seeded learning run on a built-in system (finite, or continuous with
//! an approximate learner), or learning from a file of logged transitions. Flags become the
//! library's typed settings; a flag that does not apply to the chosen learner or system is an
//! error.

mod continuous;
mod finite;
mod saved;

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Result, bail};
use clap::Args;
use rlcontrol::systems::build_system;

use crate::settings::Resolved;

/// Options of `learn`.
#[derive(Debug, Args)]
pub struct LearnArgs {
    /// A built-in system — finite (`cleaning-robot`, `gridworld`, ...) or continuous
    /// (`dc-motor`, `pendulum`, `car-on-hill`) — or a .npz/.json model (omit with --transitions).
    pub system: Option<String>,
    /// The learner. Finite systems: q-learning, sarsa, expected-sarsa, q-lambda, sarsa-lambda,
    /// replay, dyna-q, mc-policy-iteration, optimistic-mc (with --transitions: the first five).
    /// Continuous systems: approx-q-learning, approx-sarsa, approx-q-lambda,
    /// approx-sarsa-lambda, approx-replay, approx-dyna, online-lspi, actor-critic. Not with
    /// --evaluate.
    #[arg(long, required_unless_present = "evaluate")]
    pub algorithm: Option<String>,
    /// Learning rate α (the initial value when it decays).
    #[arg(long, allow_negative_numbers = true)]
    pub alpha: Option<f64>,
    /// Multiply α by this at the end of every trial.
    #[arg(long, allow_negative_numbers = true)]
    pub alpha_decay: Option<f64>,
    /// Exploration probability ε of ε-greedy (the initial value when it decays).
    #[arg(long, allow_negative_numbers = true)]
    pub epsilon: Option<f64>,
    /// Multiply ε by this at the end of every trial.
    #[arg(long, allow_negative_numbers = true)]
    pub epsilon_decay: Option<f64>,
    /// Boltzmann exploration with this temperature τ instead of ε-greedy.
    #[arg(long, conflicts_with = "epsilon", allow_negative_numbers = true)]
    pub temperature: Option<f64>,
    /// Break ties of the greedy action uniformly at random (default: the first action).
    #[arg(long)]
    pub random_ties: bool,
    /// Trace decay λ (q-lambda, sarsa-lambda, approx-q-lambda, approx-sarsa-lambda; for
    /// actor-critic it turns on eligibility traces of actor and critic).
    #[arg(long, allow_negative_numbers = true)]
    pub lambda: Option<f64>,
    /// Replays N per replay (replay, approx-replay); for dyna-q and approx-dyna, an alias of
    /// --planning-steps.
    #[arg(long, value_parser = crate::numbers::whole)]
    pub replays: Option<usize>,
    /// Planning steps per real step (dyna-q, approx-dyna).
    #[arg(long, value_parser = crate::numbers::whole)]
    pub planning_steps: Option<usize>,
    /// The learned model of approx-dyna: llr (default) or linear.
    #[arg(long)]
    pub model: Option<String>,
    /// Nearest neighbours K of approx-dyna's llr model (default 5).
    #[arg(long, value_parser = crate::numbers::count)]
    pub neighbours: Option<usize>,
    /// Trials per evaluation N_MC (mc-policy-iteration).
    #[arg(long, value_parser = crate::numbers::count)]
    pub trials_per_evaluation: Option<usize>,
    /// Number of trials (default 100).
    #[arg(long, value_parser = crate::numbers::count)]
    pub trials: Option<usize>,
    /// Step limit of a trial (default: 1000; 300 for the DC motor, 600 for the pendulum, 100
    /// for the car on the hill).
    #[arg(long, value_parser = crate::numbers::count)]
    pub max_steps: Option<usize>,
    /// Basis of the approximate learners on continuous systems: triangular (default), rbf,
    /// tiles, polynomial, fourier.
    #[arg(long)]
    pub approximator: Option<String>,
    /// Grid centres per dimension of the basis (default 15,15; 21,21 for the pendulum; 17,17
    /// for the car on the hill).
    #[arg(long, value_delimiter = ',', value_parser = crate::numbers::count)]
    pub centres: Option<Vec<usize>>,
    /// Discrete actions of the approximate learners on continuous systems (default: the
    /// system's, -10,-5,0,5,10 V for the DC motor, -3,0,3 V for the pendulum, -4,4 for the
    /// car); for the robot arm each action is its two torques joined by ':'
    /// (-1.5:-1,0:0,1.5:1). With --transitions, the number of actions of the log (as
    /// --num-actions). Alias: --action-values.
    #[arg(
        long,
        alias = "action-values",
        value_delimiter = ',',
        allow_hyphen_values = true,
        value_name = "U,U,..."
    )]
    pub actions: Option<Vec<crate::actions::ActionArg>>,
    /// Exploration σ of actor-critic (default 1).
    #[arg(long, allow_negative_numbers = true)]
    pub sigma: Option<f64>,
    /// Seed of the run (default 0).
    #[arg(long, value_parser = crate::numbers::seed)]
    pub seed: Option<u64>,
    /// Discount factor, overriding the system's (required with --transitions).
    #[arg(long, allow_negative_numbers = true)]
    pub gamma: Option<f64>,
    /// Learn from logged transitions (CSV or .npz) instead of interacting with a system.
    #[arg(long)]
    pub transitions: Option<PathBuf>,
    /// Number of states of the logged data (alias: --num-states).
    #[arg(long, alias = "num-states", value_parser = crate::numbers::count)]
    pub states: Option<usize>,
    /// Number of actions of the logged data.
    #[arg(long, value_parser = crate::numbers::count)]
    pub num_actions: Option<usize>,
    /// Any setting of the experiment by its path, as in experiment files:
    /// `--set algorithm.lambda=0.7`, `--set 'algorithm.alpha={ kind = "inverse", initial = 1 }'`,
    /// `--set approximator.centres=[9,9]` (repeatable; applied after the other flags).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// Print the settings the run would use (the library's presets with the flags applied) as
    /// JSON, and stop.
    #[arg(long)]
    pub show_settings: bool,
    /// Save the learned Q-table (.json or .npz; an existing file only with --overwrite).
    #[arg(long)]
    pub save: Option<PathBuf>,
    /// Replace an existing --save file (atomically, once the learning is done).
    #[arg(long, requires = "save")]
    pub overwrite: bool,
    /// Start from a saved Q-table (.json or .npz, as --save writes it) instead of 0: the TD
    /// learners go on learning from it; with --evaluate it is only evaluated.
    #[arg(long, value_name = "FILE")]
    pub load: Option<PathBuf>,
    /// With --load: learn nothing, evaluate the saved table on the system (its distance to
    /// Q*, the states where its greedy action is not optimal, the value of its greedy policy).
    #[arg(long, requires = "load")]
    pub evaluate: bool,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

impl LearnArgs {
    /// The learner's name (empty with --evaluate, which takes none).
    fn algorithm(&self) -> &str {
        self.algorithm.as_deref().unwrap_or("")
    }
}

/// The first of the given flags that are set, for "does not apply" errors.
fn given(flags: &[(bool, &str)]) -> Option<String> {
    flags
        .iter()
        .find(|(set, _)| *set)
        .map(|(_, f)| f.to_string())
}

/// Refuses the flags in `flags` that are set: they do not apply to `what`.
fn refuse(flags: &[(bool, &str)], what: &str) -> Result<()> {
    match given(flags) {
        Some(flag) => bail!("{flag} does not apply to {what}"),
        None => Ok(()),
    }
}

/// The learner flags (`--alpha`, `--epsilon`, `--lambda`, ...) on the resolved experiment:
/// each sets the algorithm's setting of that name, refused when the learner has none.
fn learner_flags(args: &LearnArgs, resolved: &mut Resolved, kind: &str) -> Result<()> {
    crate::settings::finite_flags(&[
        ("--alpha", args.alpha),
        ("--alpha-decay", args.alpha_decay),
        ("--epsilon", args.epsilon),
        ("--epsilon-decay", args.epsilon_decay),
        ("--temperature", args.temperature),
        ("--lambda", args.lambda),
        ("--sigma", args.sigma),
        ("--gamma", args.gamma),
    ])?;
    let alpha = resolved.first_of(&["algorithm.alpha", "algorithm.alpha_actor"]);
    resolved.schedule_flags(
        ("--alpha", args.alpha),
        ("--alpha-decay", args.alpha_decay),
        alpha,
        kind,
    )?;
    resolved.exploration_flags(
        args.epsilon,
        args.epsilon_decay,
        args.temperature,
        args.random_ties,
        kind,
    )?;
    let sigma = resolved.first_of(&["algorithm.sigma"]);
    resolved.schedule_flags(("--sigma", args.sigma), ("", None), sigma, kind)?;
    resolved.flag("--lambda", "algorithm.lambda", args.lambda, kind)?;
    // --replays is the number of replays, or Dyna's planning steps (its older name).
    let replays = resolved.first_of(&["algorithm.replays", "algorithm.planning_steps"]);
    resolved.flag(
        "--replays",
        replays.unwrap_or("algorithm.replays"),
        args.replays,
        kind,
    )?;
    resolved.flag(
        "--planning-steps",
        "algorithm.planning_steps",
        args.planning_steps,
        kind,
    )?;
    resolved.flag("--model", "algorithm.model", args.model.as_deref(), kind)?;
    // A linear model has no neighbours.
    let linear = resolved.get("algorithm.model").and_then(|m| m.as_str()) == Some("linear");
    if linear && args.neighbours.is_some() {
        bail!("--neighbours does not apply to {kind} with --model linear");
    }
    resolved.flag(
        "--neighbours",
        "algorithm.neighbours",
        args.neighbours,
        kind,
    )?;
    resolved.flag(
        "--trials-per-evaluation",
        "algorithm.trials_per_evaluation",
        args.trials_per_evaluation,
        kind,
    )?;
    Ok(())
}

pub fn run(args: &LearnArgs) -> Result<ExitCode> {
    if let Some(path) = &args.transitions {
        return finite::from_transitions(args, path);
    }
    let Some(system) = &args.system else {
        bail!("give a system to learn on, or --transitions FILE with --states and --actions");
    };
    refuse(
        &[
            (args.states.is_some(), "--states"),
            (args.num_actions.is_some(), "--num-actions"),
        ],
        "learning on a system (they describe a --transitions log)",
    )?;
    // The output file is checked before any work.
    finite::refuse_existing(args.save.as_ref(), args.overwrite)?;
    if !rlcontrol::files::is_mdp_file(system) {
        if let Ok(built) = build_system(system) {
            if let Some(preset) = built.preset() {
                return continuous::run(args, system, &preset);
            }
        }
    }
    finite::run(args, system)
}
