//! `rlcontrol learn`: one seeded learning run on a built-in system (finite, or continuous with
//! an approximate learner), or learning from a file of logged transitions. Flags become the
//! library's typed settings; a flag that does not apply to the chosen learner or system is an
//! error.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, Result, anyhow, bail};
use clap::Args;
use rlcontrol::approx::ApproximatorSpec;
use rlcontrol::experiment::{
    ControlExperiment, ONLINE_ALGORITHMS, OnlineAlgorithm, OutputConfig, ReferenceSpec,
    TABULAR_ALGORITHMS, TabularAlgorithm, TabularExperiment,
};
use rlcontrol::explore::{Counter, Exploration, Schedule};
use rlcontrol::files::{read_transitions, write_q_table};
use rlcontrol::mc::{McPolicyIteration, OptimisticMc};
use rlcontrol::mdp::FiniteMdp;
use rlcontrol::online::{ActorCritic, OnlineLspi};
use rlcontrol::systems::{ContinuousPreset, build_system};
use rlcontrol::tabular::QTable;
use rlcontrol::td::{
    DynaQ, ExpectedSarsa, ExperienceReplay, LoggedLearning, LoggedRule, QLambda, QLearning, Sarsa,
    SarsaLambda,
};
use serde_json::json;

use crate::format::{Table, WIDE_STATES, number, q_cell, state_header};
use crate::progress::Bar;
use crate::target::finite_target;

/// Options of `learn`.
#[derive(Debug, Args)]
pub struct LearnArgs {
    /// A built-in system — finite (`cleaning-robot`, `gridworld`, ...) or continuous
    /// (`dc-motor`, `pendulum`) — or a .npz/.json model (omit with --transitions).
    pub system: Option<String>,
    /// The learner. Finite systems: q-learning, sarsa, expected-sarsa, q-lambda, sarsa-lambda,
    /// replay, dyna-q, mc-policy-iteration, optimistic-mc (with --transitions: the first five).
    /// Continuous systems: approx-q-learning, approx-sarsa, approx-q-lambda, approx-replay,
    /// online-lspi, actor-critic.
    #[arg(long)]
    pub algorithm: String,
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
    /// Trace decay λ (q-lambda, sarsa-lambda).
    #[arg(long, allow_negative_numbers = true)]
    pub lambda: Option<f64>,
    /// Replays N per replay (replay) or planning steps per real step (dyna-q).
    #[arg(long)]
    pub replays: Option<usize>,
    /// Trials per evaluation N_MC (mc-policy-iteration).
    #[arg(long)]
    pub trials_per_evaluation: Option<usize>,
    /// Number of trials.
    #[arg(long, default_value_t = 100)]
    pub trials: usize,
    /// Step limit of a trial (default: 1000; 300 for the DC motor, 600 for the pendulum).
    #[arg(long)]
    pub max_steps: Option<usize>,
    /// Basis of the approximate learners on continuous systems: triangular (default), rbf,
    /// tiles, polynomial, fourier.
    #[arg(long)]
    pub approximator: Option<String>,
    /// Grid centres per dimension of the basis (default 15,15; 21,21 for the pendulum).
    #[arg(long, value_delimiter = ',')]
    pub centres: Option<Vec<usize>>,
    /// Discrete action values of the approximate learners on continuous systems (default
    /// -10,-5,0,5,10 V for the DC motor, -3,0,3 V for the pendulum).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub action_values: Option<Vec<f64>>,
    /// Exploration σ of actor-critic (default 1).
    #[arg(long, allow_negative_numbers = true)]
    pub sigma: Option<f64>,
    /// Seed of the run.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Discount factor, overriding the system's (required with --transitions).
    #[arg(long, allow_negative_numbers = true)]
    pub gamma: Option<f64>,
    /// Learn from logged transitions (CSV or .npz) instead of interacting with a system.
    #[arg(long)]
    pub transitions: Option<PathBuf>,
    /// Number of states of the logged data.
    #[arg(long)]
    pub states: Option<usize>,
    /// Number of actions of the logged data.
    #[arg(long)]
    pub actions: Option<usize>,
    /// Save the learned Q-table (.json or .npz; never overwrites).
    #[arg(long)]
    pub save: Option<PathBuf>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// `value`, multiplied by `decay` at the end of every trial when a decay is given.
fn schedule(value: f64, decay: Option<f64>) -> Schedule {
    match decay {
        Some(decay) => Schedule::Exponential {
            initial: value,
            decay,
            minimum: 0.0,
            per: Counter::Trial,
        },
        None => Schedule::constant(value),
    }
}

/// The first of the given flags that are set, for "does not apply" errors.
fn given(flags: &[(bool, &str)]) -> Option<String> {
    flags.iter().find(|(set, _)| *set).map(|(_, f)| f.to_string())
}

/// Refuses the flags in `flags` that are set: they do not apply to `what`.
fn refuse(flags: &[(bool, &str)], what: &str) -> Result<()> {
    match given(flags) {
        Some(flag) => bail!("{flag} does not apply to {what}"),
        None => Ok(()),
    }
}

/// ε-greedy (or Boltzmann with --temperature) from the flags.
fn exploration(args: &LearnArgs, epsilon: f64, decay: Option<f64>) -> Exploration {
    match args.temperature {
        Some(tau) => Exploration::Boltzmann {
            temperature: schedule(tau, args.epsilon_decay),
        },
        None => Exploration::EpsilonGreedy {
            epsilon: schedule(args.epsilon.unwrap_or(epsilon), args.epsilon_decay.or(decay)),
            random_ties: args.random_ties,
        },
    }
}

/// The tabular learner the flags describe.
fn tabular_algorithm(args: &LearnArgs) -> Result<TabularAlgorithm> {
    let kind = args.algorithm.as_str();
    if !TABULAR_ALGORITHMS.contains(&kind) {
        bail!(
            "unknown algorithm '{kind}' for a finite system (known: {})",
            TABULAR_ALGORITHMS.join(", ")
        );
    }
    let monte_carlo_pi = kind == "mc-policy-iteration";
    let monte_carlo = monte_carlo_pi || kind == "optimistic-mc";
    let traces = kind.ends_with("-lambda");
    let uses_replays = kind == "replay" || kind == "dyna-q";
    refuse(
        &[
            (monte_carlo && args.alpha.is_some(), "--alpha"),
            (monte_carlo && args.alpha_decay.is_some(), "--alpha-decay"),
            (monte_carlo_pi && args.epsilon.is_some(), "--epsilon"),
            (monte_carlo_pi && args.epsilon_decay.is_some(), "--epsilon-decay"),
            (monte_carlo_pi && args.temperature.is_some(), "--temperature"),
            (monte_carlo_pi && args.random_ties, "--random-ties"),
            (!traces && args.lambda.is_some(), "--lambda"),
            (!uses_replays && args.replays.is_some(), "--replays"),
            (
                !monte_carlo_pi && args.trials_per_evaluation.is_some(),
                "--trials-per-evaluation",
            ),
        ],
        kind,
    )?;
    let alpha = schedule(args.alpha.unwrap_or(0.1), args.alpha_decay);
    let exploration = exploration(args, 0.1, None);
    let lambda = args.lambda.unwrap_or(0.9);
    let replays = args.replays.unwrap_or(10);
    Ok(match kind {
        "q-learning" => TabularAlgorithm::QLearning(QLearning {
            alpha,
            exploration,
            initial_q: 0.0,
        }),
        "sarsa" => TabularAlgorithm::Sarsa(Sarsa {
            alpha,
            exploration,
            initial_q: 0.0,
        }),
        "expected-sarsa" => TabularAlgorithm::ExpectedSarsa(ExpectedSarsa {
            alpha,
            exploration,
            initial_q: 0.0,
        }),
        "q-lambda" => TabularAlgorithm::QLambda(QLambda {
            alpha,
            exploration,
            lambda,
            ..QLambda::default()
        }),
        "sarsa-lambda" => TabularAlgorithm::SarsaLambda(SarsaLambda {
            alpha,
            exploration,
            lambda,
            ..SarsaLambda::default()
        }),
        "replay" => TabularAlgorithm::Replay(ExperienceReplay {
            alpha,
            exploration,
            replays,
            ..ExperienceReplay::default()
        }),
        "dyna-q" => TabularAlgorithm::DynaQ(DynaQ {
            alpha,
            exploration,
            planning_steps: replays,
            ..DynaQ::default()
        }),
        "mc-policy-iteration" => TabularAlgorithm::McPolicyIteration(McPolicyIteration {
            trials_per_evaluation: args.trials_per_evaluation.unwrap_or(10),
            ..McPolicyIteration::default()
        }),
        "optimistic-mc" => TabularAlgorithm::OptimisticMc(OptimisticMc {
            exploration,
            ..OptimisticMc::default()
        }),
        _ => unreachable!("checked against TABULAR_ALGORITHMS"),
    })
}

pub fn run(args: &LearnArgs) -> Result<ExitCode> {
    if let Some(path) = &args.transitions {
        return from_transitions(args, path);
    }
    let Some(system) = &args.system else {
        bail!("give a system to learn on, or --transitions FILE with --states and --actions");
    };
    refuse(
        &[
            (args.states.is_some(), "--states"),
            (args.actions.is_some(), "--actions"),
        ],
        "learning on a system (they describe a --transitions log)",
    )?;
    // The output file is checked before any work.
    refuse_existing(args.save.as_ref())?;
    if !rlcontrol::files::is_mdp_file(system) {
        if let Ok(built) = build_system(system) {
            if let Some(preset) = built.preset() {
                return continuous(args, system, &preset);
            }
        }
    }
    refuse(
        &[
            (args.approximator.is_some(), "--approximator"),
            (args.centres.is_some(), "--centres"),
            (args.action_values.is_some(), "--action-values"),
            (args.sigma.is_some(), "--sigma"),
        ],
        "a finite system (they set the basis and actions of continuous systems)",
    )?;
    let target = finite_target(system, args.gamma, "learn")?;
    let experiment = TabularExperiment {
        name: None,
        system: system.clone(),
        gamma: args.gamma,
        runs: 1,
        trials: args.trials,
        seed: args.seed,
        max_steps: args.max_steps.unwrap_or(1000),
        algorithm: tabular_algorithm(args)?,
        output: OutputConfig::default(),
    };
    let start = Instant::now();
    let mut bar = Bar::trials(args.trials as u64, "trials");
    let result = rlcontrol::Solver::solve_observed(&experiment, &target.mdp, &mut bar)?;
    bar.finish();
    let seconds = start.elapsed().as_secs_f64();
    let run = &result.runs[0];
    let q = &run.final_q;
    let policy = q.greedy_policy();
    if let Some(path) = &args.save {
        write_q_table(q, path)?;
    }
    if args.json {
        let out = json!({
            "system": system,
            "algorithm": experiment.algorithm,
            "gamma": target.mdp.gamma(),
            "seed": args.seed,
            "q": q.to_rows(),
            "v": q.state_values(),
            "policy": policy.iter().map(|&u| crate::format::action_json(&target.mdp, u)).collect::<Vec<_>>(),
            "policy_indices": policy,
            "trials": run.trials(),
            "steps": result.total_steps,
            "termination": result.termination,
            "q_error": run.q_error,
            "wrong_actions": run.wrong_actions,
            "returns": run.returns,
            "trial_steps": run.steps,
            "seconds": seconds,
        });
        println!("{}", serde_json::to_string(&out)?);
        return Ok(ExitCode::SUCCESS);
    }
    println!(
        "{} on {system}: {} trials, {} steps in {seconds:.3} s (seed {}){}",
        experiment.algorithm.name(),
        run.trials(),
        result.total_steps,
        args.seed,
        if result.termination == rlcontrol::Termination::Stopped {
            ", stopped"
        } else {
            ""
        }
    );
    println!(
        "after the last trial: ‖Q − Q*‖∞ = {}, {} states with a non-optimal greedy action",
        number(*run.q_error.last().unwrap_or(&f64::NAN)),
        run.wrong_actions.last().copied().unwrap_or(f64::NAN)
    );
    print!("{}", q_text(&target.mdp, q, &policy));
    if let Some(path) = &args.save {
        println!("saved Q to {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// Fails before any work if the file to save to exists (it is never overwritten).
fn refuse_existing(path: Option<&PathBuf>) -> Result<()> {
    match path {
        Some(p) if p.exists() => bail!("{} exists; it is not overwritten", p.display()),
        _ => Ok(()),
    }
}

/// The learned Q-table, greedy policy and V as a table.
fn q_text(mdp: &FiniteMdp, q: &QTable, policy: &[usize]) -> String {
    if mdp.num_states() <= WIDE_STATES {
        let mut table = Table::new(state_header(mdp, ""));
        let mut cells = vec!["Q".to_string()];
        cells.extend((0..mdp.num_states()).map(|x| q_cell(q, x)));
        table.row(cells);
        let mut h = vec!["h".to_string()];
        h.extend((0..mdp.num_states()).map(|x| crate::format::greedy_cell(mdp, q, x, policy[x])));
        table.row(h);
        let mut v = vec!["V".to_string()];
        v.extend(q.state_values().iter().map(|v| number(*v)));
        table.row(v);
        table.render()
    } else {
        let mut header = vec!["state".to_string()];
        header.extend((0..mdp.num_actions()).map(|u| format!("Q(x,{})", mdp.action_label(u))));
        header.push("h(x)".into());
        let mut table = Table::new(header);
        for (x, &u) in policy.iter().enumerate().take(crate::format::LONG_ROWS) {
            let mut cells = vec![mdp.state_name(x)];
            cells.extend(q.row(x).iter().map(|v| number(*v)));
            cells.push(crate::format::greedy_cell(mdp, q, x, u));
            table.row(cells);
        }
        table.render()
    }
}

fn from_transitions(args: &LearnArgs, path: &PathBuf) -> Result<ExitCode> {
    if args.system.is_some() {
        bail!("give either a system or --transitions, not both");
    }
    let (Some(states), Some(actions)) = (args.states, args.actions) else {
        bail!("--transitions needs --states S and --actions A");
    };
    let gamma = args
        .gamma
        .ok_or_else(|| anyhow!("--transitions needs the discount factor --gamma"))?;
    let rule = match args.algorithm.as_str() {
        "q-learning" => LoggedRule::QLearning,
        "sarsa" => LoggedRule::Sarsa,
        "expected-sarsa" => LoggedRule::ExpectedSarsa,
        "q-lambda" => LoggedRule::QLambda,
        "sarsa-lambda" => LoggedRule::SarsaLambda,
        other => bail!(
            "--transitions learns with q-learning, sarsa, expected-sarsa, q-lambda or sarsa-lambda, not '{other}'"
        ),
    };
    refuse(
        &[
            (args.alpha_decay.is_some(), "--alpha-decay"),
            (args.epsilon_decay.is_some(), "--epsilon-decay"),
            (args.temperature.is_some(), "--temperature"),
            (args.random_ties, "--random-ties"),
            (args.replays.is_some(), "--replays"),
            (args.trials_per_evaluation.is_some(), "--trials-per-evaluation"),
            (args.max_steps.is_some(), "--max-steps"),
            (args.approximator.is_some(), "--approximator"),
            (args.centres.is_some(), "--centres"),
            (args.action_values.is_some(), "--action-values"),
            (args.sigma.is_some(), "--sigma"),
            (
                args.lambda.is_some() && !matches!(rule, LoggedRule::QLambda | LoggedRule::SarsaLambda),
                "--lambda",
            ),
            (
                args.epsilon.is_some() && rule != LoggedRule::ExpectedSarsa,
                "--epsilon",
            ),
        ],
        "learning from logged transitions",
    )?;
    let alpha = args
        .alpha
        .ok_or_else(|| anyhow!("--transitions needs the learning rate --alpha"))?;
    refuse_existing(args.save.as_ref())?;
    let log = read_transitions(path, states, actions)?;
    if log.is_empty() {
        bail!("{}: the log holds no transitions", path.display());
    }
    let start = Instant::now();
    let q = LoggedLearning {
        rule,
        alpha,
        gamma,
        lambda: args.lambda.unwrap_or(0.0),
        epsilon: args.epsilon.unwrap_or(0.0),
    }
    .learn(&log, states, actions)
    .with_context(|| path.display().to_string())?;
    let seconds = start.elapsed().as_secs_f64();
    if let Some(save) = &args.save {
        write_q_table(&q, save)?;
    }
    let policy = q.greedy_policy();
    if args.json {
        let out = json!({
            "transitions": path.display().to_string(),
            "algorithm": args.algorithm,
            "alpha": alpha,
            "gamma": gamma,
            "lambda": args.lambda.unwrap_or(0.0),
            "rows": log.len(),
            "q": q.to_rows(),
            "v": q.state_values(),
            "policy": policy,
            "seconds": seconds,
        });
        println!("{}", serde_json::to_string(&out)?);
    } else {
        println!(
            "{}: {} transitions fed once through {} (alpha {alpha}, gamma {gamma})",
            path.display(),
            log.len(),
            args.algorithm
        );
        let mut table = Table::new(
            std::iter::once("state".to_string())
                .chain((0..actions).map(|u| format!("Q(x,{u})")))
                .chain(std::iter::once("h(x)".to_string()))
                .collect(),
        );
        for (x, &u) in policy.iter().enumerate().take(crate::format::LONG_ROWS) {
            let mut cells = vec![x.to_string()];
            cells.extend(q.row(x).iter().map(|v| number(*v)));
            cells.push(u.to_string());
            table.row(cells);
        }
        print!("{}", table.render());
        if let Some(save) = &args.save {
            println!("saved Q to {}", save.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// The online learner the flags describe, for a continuous system with `preset`.
fn online_algorithm(args: &LearnArgs, bound: f64) -> Result<OnlineAlgorithm> {
    let kind = args.algorithm.as_str();
    if !ONLINE_ALGORITHMS.contains(&kind) {
        bail!(
            "unknown algorithm '{kind}' for a continuous system (known: {})",
            ONLINE_ALGORITHMS.join(", ")
        );
    }
    let actor_critic = kind == "actor-critic";
    refuse(
        &[
            (kind != "approx-q-lambda" && args.lambda.is_some(), "--lambda"),
            (kind != "approx-replay" && args.replays.is_some(), "--replays"),
            (!actor_critic && args.sigma.is_some(), "--sigma"),
            (
                (actor_critic || kind == "online-lspi") && args.temperature.is_some(),
                "--temperature",
            ),
            (kind == "online-lspi" && args.alpha.is_some(), "--alpha"),
            (kind == "online-lspi" && args.alpha_decay.is_some(), "--alpha-decay"),
            (actor_critic && args.epsilon.is_some(), "--epsilon"),
            (actor_critic && args.epsilon_decay.is_some(), "--epsilon-decay"),
            (actor_critic && args.random_ties, "--random-ties"),
            (actor_critic && args.action_values.is_some(), "--action-values"),
            (args.trials_per_evaluation.is_some(), "--trials-per-evaluation"),
        ],
        kind,
    )?;
    let alpha = schedule(args.alpha.unwrap_or(0.2), Some(args.alpha_decay.unwrap_or(0.995)));
    let exploration = exploration(args, 1.0, Some(0.995));
    Ok(match kind {
        "approx-q-learning" => OnlineAlgorithm::ApproxQLearning(QLearning {
            alpha,
            exploration,
            initial_q: 0.0,
        }),
        "approx-sarsa" => OnlineAlgorithm::ApproxSarsa(Sarsa {
            alpha,
            exploration,
            initial_q: 0.0,
        }),
        "approx-q-lambda" => OnlineAlgorithm::ApproxQLambda(QLambda {
            alpha,
            exploration,
            lambda: args.lambda.unwrap_or(0.5),
            ..QLambda::default()
        }),
        "approx-replay" => OnlineAlgorithm::ApproxReplay(ExperienceReplay {
            alpha,
            exploration,
            replays: args.replays.unwrap_or(10),
            ..ExperienceReplay::default()
        }),
        "online-lspi" => OnlineAlgorithm::OnlineLspi(OnlineLspi {
            exploration,
            ..OnlineLspi::default()
        }),
        "actor-critic" => OnlineAlgorithm::ActorCritic(ActorCritic {
            alpha_actor: schedule(args.alpha.unwrap_or(0.01), args.alpha_decay),
            alpha_critic: Schedule::constant(0.2),
            sigma: Schedule::constant(args.sigma.unwrap_or(1.0)),
            action_low: -bound,
            action_high: bound,
            clip_actor_output: true,
            initial_actor: None,
            initial_critic: None,
        }),
        _ => unreachable!("checked against ONLINE_ALGORITHMS"),
    })
}

/// The linear basis of the online learners from `--approximator` and `--centres`.
fn online_basis(args: &LearnArgs, preset: &ContinuousPreset) -> Result<ApproximatorSpec> {
    let rbf_default = args.algorithm == "online-lspi" || args.algorithm == "actor-critic";
    let kind = args
        .approximator
        .clone()
        .unwrap_or_else(|| if rbf_default { "rbf" } else { "triangular" }.into());
    let centres = |default: &[usize]| args.centres.clone().unwrap_or_else(|| default.to_vec());
    let no_centres = |name: &str| -> Result<()> {
        refuse(&[(args.centres.is_some(), "--centres")], &format!("the {name} basis"))
    };
    Ok(match kind.as_str() {
        "triangular" => ApproximatorSpec::Triangular {
            centres: centres(&preset.triangular_centres),
        },
        "rbf" => ApproximatorSpec::Rbf {
            centres: centres(&preset.rbf_centres),
            width_factor: 1.0,
        },
        "tiles" => ApproximatorSpec::Tiles {
            tiles: centres(&[10, 10]),
            tilings: 8,
        },
        "polynomial" => {
            no_centres("polynomial")?;
            ApproximatorSpec::Polynomial { degree: 4 }
        }
        "fourier" => {
            no_centres("fourier")?;
            ApproximatorSpec::Fourier { order: 5 }
        }
        "llr" | "extra-trees" => bail!(
            "the online learners need a linear basis (triangular, rbf, tiles, polynomial, fourier), not {kind}"
        ),
        other => bail!(
            "unknown approximator '{other}' (known: triangular, rbf, tiles, polynomial, fourier)"
        ),
    })
}

/// One online learning run on a continuous system (an online experiment with one run).
fn continuous(args: &LearnArgs, system: &str, preset: &ContinuousPreset) -> Result<ExitCode> {
    refuse(
        &[
            (args.save.is_some(), "--save"),
            (
                args.gamma.is_some(),
                "--gamma (give it with the system, e.g. dc-motor:gamma=0.9)",
            ),
        ],
        "a continuous system",
    )?;
    let bound = preset
        .actions
        .iter()
        .fold(0.0f64, |m, a| m.max(a.abs()));
    let actions = args.action_values.clone().unwrap_or_else(|| preset.actions.clone());
    if let Some(bad) = actions.iter().find(|a| !a.is_finite() || a.abs() > bound) {
        bail!("--action-values: {bad} is outside the system's range [-{bound}, {bound}]");
    }
    let experiment = ControlExperiment {
        name: None,
        system: system.to_string(),
        actions,
        runs: 1,
        trials: args.trials,
        max_steps: args.max_steps.unwrap_or(preset.trial_steps),
        seed: args.seed,
        algorithm: online_algorithm(args, bound)?,
        approximator: online_basis(args, preset)?,
        evaluation_steps: preset.evaluation_steps,
        reference: ReferenceSpec::default(),
        within: 0.05,
        output: OutputConfig::default(),
    };
    let start = Instant::now();
    let mut bar = Bar::trials(args.trials as u64, "trials");
    let result = experiment.run(&mut bar)?;
    bar.finish();
    let seconds = start.elapsed().as_secs_f64();
    let run = &result.runs[0];
    let final_return = run.greedy_return.last().copied().unwrap_or(f64::NAN);
    let algorithm = experiment.algorithm.name();
    if args.json {
        let out = json!({
            "system": system,
            "algorithm": experiment.algorithm,
            "approximator": experiment.approximator,
            "actions": experiment.actions,
            "seed": args.seed,
            "trials": run.steps.len(),
            "steps": result.total_steps,
            "termination": result.termination,
            "return_from_x0": final_return,
            "mean_return": run.mean_return,
            "reference": result.reference,
            "reached_at_trial": run.reached_at_trial,
            "greedy_returns": run.greedy_return,
            "final_state": run.trajectory.final_state(),
            "seconds": seconds,
        });
        println!("{}", serde_json::to_string(&out)?);
    } else {
        println!(
            "{algorithm} on {system}: {} trials, {} steps in {seconds:.2} s (seed {})",
            run.steps.len(),
            result.total_steps,
            args.seed
        );
        println!(
            "greedy return from x0 {} (reference {}); mean return over the evaluation set {}",
            number(final_return),
            number(result.reference),
            number(run.mean_return)
        );
        let end = run.trajectory.final_state();
        println!(
            "state after the evaluation rollout from x0: ({}, {})",
            number(end[0]),
            number(end[1])
        );
        match run.reached_at_trial {
            Some(t) => println!("first within 5% of the reference at trial {t}"),
            None => println!("not within 5% of the reference in any trial"),
        }
    }
    Ok(ExitCode::SUCCESS)
}
