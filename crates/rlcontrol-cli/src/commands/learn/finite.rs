//! `learn` on a finite MDP (a tabular learner) and from a log of transitions.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, Result, anyhow, bail};
use rlcontrol::experiment::{TABULAR_ALGORITHMS, TabularExperiment};
use rlcontrol::files::{read_transitions, write_q_table, write_replacing};
use rlcontrol::mdp::FiniteMdp;
use rlcontrol::tabular::QTable;
use rlcontrol::td::{LoggedLearning, LoggedRule};
use serde_json::json;

use super::{LearnArgs, refuse};
use crate::format::{Table, WIDE_STATES, number, q_cell, state_header};
use crate::progress::Bar;
use crate::settings::Resolved;
use crate::target::finite_target;

/// The tabular experiment the flags describe: the learner's preset, one run.
fn experiment(args: &LearnArgs, system: &str) -> Result<TabularExperiment> {
    let kind = args.algorithm();
    if !TABULAR_ALGORITHMS.contains(&kind) {
        bail!(
            "unknown algorithm '{kind}' for a finite system (known: {})",
            TABULAR_ALGORITHMS.join(", ")
        );
    }
    let mut resolved = Resolved::new(&TabularExperiment::for_system(system, kind)?)?;
    resolved.set("runs", 1)?;
    resolved.flag("--trials", "trials", args.trials, kind)?;
    resolved.flag("--max-steps", "max_steps", args.max_steps, kind)?;
    resolved.flag("--seed", "seed", args.seed, kind)?;
    resolved.set("gamma", args.gamma)?;
    super::learner_flags(args, &mut resolved, kind)?;
    resolved.apply_sets(&args.set)?;
    resolved.into_typed()
}

/// One learning run on a finite system.
pub(super) fn run(args: &LearnArgs, system: &str) -> Result<ExitCode> {
    refuse(
        &[
            (args.approximator.is_some(), "--approximator"),
            (args.centres.is_some(), "--centres"),
            (args.actions.is_some(), "--actions"),
            (args.sigma.is_some(), "--sigma"),
            (args.model.is_some(), "--model"),
            (args.neighbours.is_some(), "--neighbours"),
        ],
        "a finite system (they set the basis and actions of continuous systems)",
    )?;
    let target = finite_target(system, args.gamma, "learn")?;
    let loaded = match &args.load {
        Some(path) => Some(super::saved::load(path, &target.mdp)?),
        None => None,
    };
    if let (true, Some(q), Some(path)) = (args.evaluate, &loaded, &args.load) {
        return super::saved::evaluate(args, system, &target.mdp, q, path);
    }
    let experiment = experiment(args, system)?;
    if args.show_settings {
        return crate::settings::show(&experiment);
    }
    let (trials, seed) = (experiment.trials, experiment.seed);
    let start = Instant::now();
    let mut bar = Bar::trials(trials as u64, "trials")
        .with_hint("fewer --trials or a smaller --max-steps make it shorter");
    let result = match &loaded {
        Some(q) => experiment.run_from(&target.mdp, q, &mut bar)?,
        None => rlcontrol::Solver::solve_observed(&experiment, &target.mdp, &mut bar)?,
    };
    bar.finish();
    let seconds = start.elapsed().as_secs_f64();
    let run = &result.runs[0];
    let q = &run.final_q;
    let policy = q.greedy_policy();
    if let Some(path) = &args.save {
        write_replacing(path, args.overwrite, |p| write_q_table(q, p))?;
    }
    if args.json {
        let out = json!({
            "system": system,
            "algorithm": experiment.algorithm,
            "gamma": target.mdp.gamma(),
            "seed": seed,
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
        seed,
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

/// Fails before any work if the Q-table cannot be saved to `path`: not a .json or .npz
/// name, a file that exists (unless `overwrite`), a directory that does not exist or cannot
/// be written.
pub(super) fn refuse_existing(path: Option<&PathBuf>, overwrite: bool) -> Result<()> {
    let Some(path) = path else {
        return Ok(());
    };
    let lower = path.to_string_lossy().to_ascii_lowercase();
    if !(lower.ends_with(".json") || lower.ends_with(".npz")) {
        bail!(
            "--save {}: a Q-table is saved as .json or .npz",
            path.display()
        );
    }
    rlcontrol::files::check_output(path, overwrite)?;
    Ok(())
}

/// The learned Q-table, greedy policy and V as a table.
pub(super) fn q_text(mdp: &FiniteMdp, q: &QTable, policy: &[usize]) -> String {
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

/// The number of actions of a log: `--num-actions A`, or `--actions A` (its older name).
fn logged_actions(args: &LearnArgs) -> Result<usize> {
    let count = match &args.actions {
        Some(given) => match given.as_slice() {
            [one] if one.0.len() == 1 && one.0[0] >= 1.0 && one.0[0].fract() == 0.0 => {
                Some(one.0[0] as usize)
            }
            _ => bail!(
                "--actions with --transitions is the number of actions of the log: one integer \
                 of at least 1 (or --num-actions A)"
            ),
        },
        None => None,
    };
    match (args.num_actions, count) {
        (Some(_), Some(_)) => bail!("give --num-actions or --actions, not both"),
        (Some(n), None) | (None, Some(n)) => Ok(n),
        (None, None) => bail!("--transitions needs --states S and --num-actions A"),
    }
}

pub(super) fn from_transitions(args: &LearnArgs, path: &PathBuf) -> Result<ExitCode> {
    if args.system.is_some() {
        bail!("give either a system or --transitions, not both");
    }
    let Some(states) = args.states else {
        bail!("--transitions needs --states S and --num-actions A");
    };
    let actions = logged_actions(args)?;
    let gamma = args
        .gamma
        .ok_or_else(|| anyhow!("--transitions needs the discount factor --gamma"))?;
    let rule = match args.algorithm() {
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
            (args.planning_steps.is_some(), "--planning-steps"),
            (!args.set.is_empty(), "--set"),
            (args.show_settings, "--show-settings"),
            (
                args.trials_per_evaluation.is_some(),
                "--trials-per-evaluation",
            ),
            (args.max_steps.is_some(), "--max-steps"),
            (args.approximator.is_some(), "--approximator"),
            (args.centres.is_some(), "--centres"),
            (args.sigma.is_some(), "--sigma"),
            (args.model.is_some(), "--model"),
            (args.neighbours.is_some(), "--neighbours"),
            (
                args.lambda.is_some()
                    && !matches!(rule, LoggedRule::QLambda | LoggedRule::SarsaLambda),
                "--lambda",
            ),
            (
                args.epsilon.is_some() && rule != LoggedRule::ExpectedSarsa,
                "--epsilon",
            ),
        ],
        "learning from logged transitions",
    )?;
    refuse(
        &[
            (args.load.is_some(), "--load"),
            (args.trials.is_some(), "--trials"),
            (args.seed.is_some(), "--seed"),
        ],
        "learning from logged transitions (the log is fed once, from Q = 0)",
    )?;
    let alpha = args
        .alpha
        .ok_or_else(|| anyhow!("--transitions needs the learning rate --alpha"))?;
    refuse_existing(args.save.as_ref(), args.overwrite)?;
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
        write_replacing(save, args.overwrite, |p| write_q_table(&q, p))?;
    }
    let policy = q.greedy_policy();
    if args.json {
        let out = json!({
            "transitions": path.display().to_string(),
            "algorithm": args.algorithm(),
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
            args.algorithm()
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
