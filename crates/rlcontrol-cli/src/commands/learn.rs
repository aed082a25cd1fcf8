//! `rlcontrol learn`: one seeded learning run on a finite system, or learning from a file of
//! logged transitions.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, Result, anyhow, bail};
use clap::Args;
use rlcontrol::experiment::{
    ExperimentConfig, TABULAR_ALGORITHMS, TabularAlgorithm, run_experiment,
};
use rlcontrol::files::{read_transitions, write_q_table};
use rlcontrol::mdp::FiniteMdp;
use rlcontrol::tabular::QTable;
use rlcontrol::td::{LoggedLearning, LoggedRule};
use serde_json::{Map, Value, json};

use crate::format::{Table, WIDE_STATES, number, q_cell, state_header};
use crate::progress::step_bar;
use crate::target::finite_target;

/// Options of `learn`.
#[derive(Debug, Args)]
pub struct LearnArgs {
    /// A built-in finite system or a .npz/.json model (omit with --transitions).
    pub system: Option<String>,
    /// The learner: q-learning, sarsa, expected-sarsa, q-lambda, sarsa-lambda, replay, dyna-q,
    /// mc-policy-iteration, optimistic-mc (with --transitions: the first five).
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

fn schedule(value: f64, decay: Option<f64>) -> Value {
    match decay {
        Some(decay) => {
            json!({"kind": "exponential", "initial": value, "decay": decay, "per": "trial"})
        }
        None => json!({"kind": "constant", "value": value}),
    }
}

/// The learner's settings as the experiment-file object, from the flags that apply to it.
fn algorithm(args: &LearnArgs) -> Result<TabularAlgorithm> {
    let kind = args.algorithm.as_str();
    if !TABULAR_ALGORITHMS.contains(&kind) {
        bail!(
            "unknown algorithm '{kind}' (known: {})",
            TABULAR_ALGORITHMS.join(", ")
        );
    }
    let mut settings = Map::new();
    settings.insert("kind".into(), json!(kind));
    let monte_carlo_pi = kind == "mc-policy-iteration";
    if !monte_carlo_pi && kind != "optimistic-mc" {
        settings.insert(
            "alpha".into(),
            schedule(args.alpha.unwrap_or(0.1), args.alpha_decay),
        );
    } else if args.alpha.is_some() {
        bail!("--alpha does not apply to {kind}");
    }
    if !monte_carlo_pi {
        let exploration = match args.temperature {
            Some(tau) => {
                json!({"kind": "boltzmann", "temperature": schedule(tau, args.epsilon_decay)})
            }
            None => json!({
                "kind": "epsilon-greedy",
                "epsilon": schedule(args.epsilon.unwrap_or(0.1), args.epsilon_decay),
                "random_ties": args.random_ties,
            }),
        };
        settings.insert("exploration".into(), exploration);
    }
    // A flag's value goes into the settings only where the algorithm has that setting.
    let put = |settings: &mut Map<String, Value>,
               flag: &str,
               key: &str,
               value: Option<Value>,
               applies: bool|
     -> Result<()> {
        if let Some(value) = value {
            if !applies {
                bail!("--{flag} does not apply to {kind}");
            }
            settings.insert(key.into(), value);
        }
        Ok(())
    };
    let traces = kind.ends_with("-lambda");
    put(
        &mut settings,
        "lambda",
        "lambda",
        args.lambda.map(|l| json!(l)),
        traces,
    )?;
    if traces && args.lambda.is_none() {
        settings.insert("lambda".into(), json!(0.9));
    }
    let replays = args.replays.map(|n| json!(n));
    match kind {
        "replay" => {
            settings.insert("replays".into(), replays.unwrap_or(json!(10)));
        }
        "dyna-q" => {
            settings.insert("planning_steps".into(), replays.unwrap_or(json!(10)));
        }
        _ => put(&mut settings, "replays", "replays", replays, false)?,
    }
    put(
        &mut settings,
        "trials-per-evaluation",
        "trials_per_evaluation",
        args.trials_per_evaluation.map(|n| json!(n)),
        monte_carlo_pi,
    )?;
    serde_json::from_value(Value::Object(settings)).map_err(|e| anyhow!("{kind}: {e}"))
}

pub fn run(args: &LearnArgs) -> Result<ExitCode> {
    if let Some(path) = &args.transitions {
        return from_transitions(args, path);
    }
    let Some(system) = &args.system else {
        bail!("give a system to learn on, or --transitions FILE with --states and --actions");
    };
    let kind = system.split(':').next().unwrap_or_default();
    if kind == "dc-motor" || kind == "pendulum" {
        return continuous(args, system, kind);
    }
    let target = finite_target(system, args.gamma, "learn")?;
    refuse_existing(args.save.as_ref())?;
    let config = ExperimentConfig {
        name: None,
        system: system.clone(),
        gamma: args.gamma,
        runs: 1,
        trials: args.trials,
        seed: args.seed,
        max_steps: args.max_steps.unwrap_or(1000),
        algorithm: algorithm(args)?,
        output: Default::default(),
    };
    let start = Instant::now();
    let bar = step_bar(args.trials as u64, "trials");
    let result = run_experiment(&config, &target.mdp, &|| bar.inc(1))?;
    bar.finish_and_clear();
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
            "algorithm": config.algorithm,
            "gamma": target.mdp.gamma(),
            "seed": args.seed,
            "q": q.to_rows(),
            "v": q.state_values(),
            "policy": policy.iter().map(|&u| crate::format::action_json(&target.mdp, u)).collect::<Vec<_>>(),
            "policy_indices": policy,
            "trials": args.trials,
            "steps": result.total_steps,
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
        "{} on {system}: {} trials, {} steps in {seconds:.3} s (seed {})",
        config.algorithm.name(),
        args.trials,
        result.total_steps,
        args.seed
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
        h.extend(policy.iter().map(|&u| mdp.action_label(u)));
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
            cells.push(mdp.action_label(u));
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
    let alpha = args
        .alpha
        .ok_or_else(|| anyhow!("--transitions needs the learning rate --alpha"))?;
    refuse_existing(args.save.as_ref())?;
    let log = read_transitions(path, states, actions)?;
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

/// One online learning run on the DC motor or the pendulum (an online experiment with one run).
fn continuous(args: &LearnArgs, system: &str, kind: &str) -> Result<ExitCode> {
    let pendulum = kind == "pendulum";
    let actions = args.action_values.clone().unwrap_or_else(|| {
        if pendulum {
            vec![-3.0, 0.0, 3.0]
        } else {
            vec![-10.0, -5.0, 0.0, 5.0, 10.0]
        }
    });
    let algorithm = args.algorithm.as_str();
    let mut settings = Map::new();
    settings.insert("kind".into(), json!(algorithm));
    let epsilon = || {
        json!({
            "kind": "epsilon-greedy",
            "epsilon": schedule(args.epsilon.unwrap_or(1.0), Some(args.epsilon_decay.unwrap_or(0.995))),
            "random_ties": args.random_ties,
        })
    };
    match algorithm {
        "approx-q-learning" | "approx-sarsa" | "approx-q-lambda" | "approx-replay" => {
            settings.insert(
                "alpha".into(),
                schedule(
                    args.alpha.unwrap_or(0.2),
                    Some(args.alpha_decay.unwrap_or(0.995)),
                ),
            );
            settings.insert("exploration".into(), epsilon());
            if algorithm == "approx-q-lambda" {
                settings.insert("lambda".into(), json!(args.lambda.unwrap_or(0.5)));
            }
            if algorithm == "approx-replay" {
                settings.insert("replays".into(), json!(args.replays.unwrap_or(10)));
            }
        }
        "online-lspi" => {
            settings.insert("exploration".into(), epsilon());
        }
        "actor-critic" => {
            let bound = if pendulum { 3.0 } else { 10.0 };
            settings.insert(
                "alpha_actor".into(),
                schedule(args.alpha.unwrap_or(0.01), args.alpha_decay),
            );
            settings.insert(
                "alpha_critic".into(),
                json!({"kind": "constant", "value": 0.2}),
            );
            settings.insert("sigma".into(), schedule(args.sigma.unwrap_or(1.0), None));
            settings.insert("action_low".into(), json!(-bound));
            settings.insert("action_high".into(), json!(bound));
            settings.insert("clip_actor_output".into(), json!(true));
        }
        other => bail!(
            "unknown algorithm '{other}' for {kind} (known: approx-q-learning, approx-sarsa, approx-q-lambda, approx-replay, online-lspi, actor-critic)"
        ),
    }
    let basis = args.approximator.clone().unwrap_or_else(|| {
        if algorithm == "online-lspi" || algorithm == "actor-critic" {
            "rbf".into()
        } else {
            "triangular".into()
        }
    });
    let centres = args
        .centres
        .clone()
        .unwrap_or_else(|| match (pendulum, basis.as_str()) {
            (_, "rbf") if pendulum => vec![11, 11],
            (_, "rbf") => vec![9, 9],
            (true, _) => vec![21, 21],
            (false, _) => vec![15, 15],
        });
    let steps = args.max_steps.unwrap_or(if pendulum { 600 } else { 300 });
    let config = json!({
        "system": system,
        "actions": actions,
        "runs": 1,
        "trials": args.trials,
        "max_steps": steps,
        "seed": args.seed,
        "evaluation_steps": if pendulum { 600 } else { 300 },
        "algorithm": Value::Object(settings),
        "approximator": {"kind": basis, "centres": centres},
    });
    let config: rlcontrol::experiment::ControlExperimentConfig =
        serde_json::from_value(config).map_err(|e| anyhow!("{algorithm}: {e}"))?;
    config.check()?;
    let start = Instant::now();
    let bar = step_bar(args.trials as u64, "trials");
    let result = match rlcontrol::systems::build_system(system)? {
        rlcontrol::systems::BuiltSystem::DcMotor(motor) => {
            rlcontrol::experiment::run_control_experiment(
                &config,
                &motor,
                &rlcontrol::systems::DcMotor::evaluation_states(),
                &|| bar.inc(1),
            )
        }
        rlcontrol::systems::BuiltSystem::Pendulum(p) => {
            rlcontrol::experiment::run_control_experiment(
                &config,
                &p,
                &rlcontrol::systems::Pendulum::evaluation_states(),
                &|| bar.inc(1),
            )
        }
        rlcontrol::systems::BuiltSystem::Finite(name, _) => {
            bail!("{name} is not a continuous system")
        }
    }?;
    bar.finish_and_clear();
    let seconds = start.elapsed().as_secs_f64();
    let run = &result.runs[0];
    let final_return = run.greedy_return.last().copied().unwrap_or(f64::NAN);
    if args.json {
        let out = json!({
            "system": system,
            "algorithm": config.algorithm,
            "approximator": config.approximator,
            "actions": config.actions,
            "seed": args.seed,
            "trials": args.trials,
            "steps": result.total_steps,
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
            args.trials, result.total_steps, args.seed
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
            None => println!("never within 5% of the reference"),
        }
    }
    Ok(ExitCode::SUCCESS)
}
