//! `learn` on a continuous system: one run of an online approximate learner.

use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Result, bail};
use rlcontrol::approx::ApproximatorSpec;
use rlcontrol::experiment::{
    ControlExperiment, ONLINE_ALGORITHMS, OnlineAlgorithm, OutputConfig, ReferenceSpec,
};
use rlcontrol::explore::Schedule;
use rlcontrol::online::{ActorCritic, OnlineLspi};
use rlcontrol::systems::ContinuousPreset;
use rlcontrol::td::{
    ApproxDyna, ExperienceReplay, LearnedModel, QLambda, QLearning, Sarsa, SarsaLambda,
};
use serde_json::json;

use super::{LearnArgs, exploration, refuse, schedule};
use crate::format::number;
use crate::progress::Bar;

/// The online learner the flags describe, for a continuous system with `preset`.
fn online_algorithm(args: &LearnArgs, bound: f64) -> Result<OnlineAlgorithm> {
    let kind = args.algorithm();
    if !ONLINE_ALGORITHMS.contains(&kind) {
        bail!(
            "unknown algorithm '{kind}' for a continuous system (known: {})",
            ONLINE_ALGORITHMS.join(", ")
        );
    }
    let actor_critic = kind == "actor-critic";
    refuse(
        &[
            (
                !kind.ends_with("-lambda") && !actor_critic && args.lambda.is_some(),
                "--lambda",
            ),
            (
                kind != "approx-replay" && kind != "approx-dyna" && args.replays.is_some(),
                "--replays",
            ),
            (kind != "approx-dyna" && args.model.is_some(), "--model"),
            (
                (kind != "approx-dyna" || args.model.as_deref() == Some("linear"))
                    && args.neighbours.is_some(),
                "--neighbours",
            ),
            (!actor_critic && args.sigma.is_some(), "--sigma"),
            (
                (actor_critic || kind == "online-lspi") && args.temperature.is_some(),
                "--temperature",
            ),
            (kind == "online-lspi" && args.alpha.is_some(), "--alpha"),
            (
                kind == "online-lspi" && args.alpha_decay.is_some(),
                "--alpha-decay",
            ),
            (actor_critic && args.epsilon.is_some(), "--epsilon"),
            (
                actor_critic && args.epsilon_decay.is_some(),
                "--epsilon-decay",
            ),
            (actor_critic && args.random_ties, "--random-ties"),
            (
                actor_critic && args.action_values.is_some(),
                "--action-values",
            ),
            (
                args.trials_per_evaluation.is_some(),
                "--trials-per-evaluation",
            ),
        ],
        kind,
    )?;
    let alpha = schedule(
        args.alpha.unwrap_or(0.2),
        Some(args.alpha_decay.unwrap_or(0.995)),
    );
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
        "approx-sarsa-lambda" => OnlineAlgorithm::ApproxSarsaLambda(SarsaLambda {
            alpha,
            exploration,
            lambda: args.lambda.unwrap_or(0.5),
            ..SarsaLambda::default()
        }),
        "approx-replay" => OnlineAlgorithm::ApproxReplay(ExperienceReplay {
            alpha,
            exploration,
            replays: args.replays.unwrap_or(10),
            ..ExperienceReplay::default()
        }),
        "approx-dyna" => OnlineAlgorithm::ApproxDyna(ApproxDyna {
            alpha,
            exploration,
            planning_steps: args.replays.unwrap_or(10),
            model: match args.model.as_deref() {
                None | Some("llr") => LearnedModel::Llr,
                Some("linear") => LearnedModel::Linear,
                Some(other) => bail!("unknown --model '{other}' (known: llr, linear)"),
            },
            neighbours: args.neighbours.unwrap_or(5),
            ..ApproxDyna::default()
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
            lambda: args.lambda,
        }),
        _ => unreachable!("checked against ONLINE_ALGORITHMS"),
    })
}

/// The linear basis of the online learners from `--approximator` and `--centres`.
fn online_basis(args: &LearnArgs, preset: &ContinuousPreset) -> Result<ApproximatorSpec> {
    let rbf_default = args.algorithm() == "online-lspi" || args.algorithm() == "actor-critic";
    let kind = args
        .approximator
        .clone()
        .unwrap_or_else(|| if rbf_default { "rbf" } else { "triangular" }.into());
    let centres = |default: &[usize]| args.centres.clone().unwrap_or_else(|| default.to_vec());
    let no_centres = |name: &str| -> Result<()> {
        refuse(
            &[(args.centres.is_some(), "--centres")],
            &format!("the {name} basis"),
        )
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

/// The reference return of a learning run: fuzzy Q-iteration on the 101 × 101 grid for a
/// 2-D state, on the preset's triangular grid for more dimensions (`101^4` centres would not
/// fit in memory).
fn default_reference(preset: &ContinuousPreset) -> ReferenceSpec {
    if preset.state_labels.len() == 2 {
        ReferenceSpec::default()
    } else {
        ReferenceSpec::FuzzyQIteration {
            centres: preset.triangular_centres.clone(),
        }
    }
}

/// One online learning run on a continuous system (an online experiment with one run).
pub(super) fn run(args: &LearnArgs, system: &str, preset: &ContinuousPreset) -> Result<ExitCode> {
    refuse(
        &[
            (args.save.is_some(), "--save"),
            (args.load.is_some(), "--load"),
            (
                args.gamma.is_some(),
                "--gamma (give it with the system, e.g. dc-motor:gamma=0.9)",
            ),
        ],
        "a continuous system",
    )?;
    let bound = preset.actions.largest_magnitude();
    let actions = match &args.action_values {
        Some(given) => crate::actions::action_list(given)?,
        None => preset.actions.clone(),
    };
    if preset.actions.dimension() == 1 {
        if let Some(bad) = actions
            .values()
            .iter()
            .find(|a| !a.is_finite() || a.abs() > bound)
        {
            bail!(
                "--action-values: {} is outside the system's range [-{bound}, {bound}]",
                rlcontrol::validate::number_text(*bad)
            );
        }
    }
    let experiment = ControlExperiment {
        name: None,
        system: system.to_string(),
        actions,
        runs: 1,
        trials: args.trials(),
        max_steps: args.max_steps.unwrap_or(preset.trial_steps),
        seed: args.seed(),
        algorithm: online_algorithm(args, bound)?,
        approximator: online_basis(args, preset)?,
        evaluation_steps: preset.evaluation_steps,
        reference: default_reference(preset),
        within: 0.05,
        output: OutputConfig::default(),
    };
    let start = Instant::now();
    let mut bar = Bar::trials(args.trials() as u64, "trials")
        .with_hint("fewer --trials or a smaller --max-steps make it shorter");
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
            "seed": args.seed(),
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
            args.seed()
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
