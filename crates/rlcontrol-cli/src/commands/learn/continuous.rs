//! `learn` on a continuous system: one run of an online approximate learner, from the
//! library's preset of the system and learner with the flags applied.

use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Result, bail};
use rlcontrol::experiment::{ControlExperiment, ONLINE_ALGORITHMS, last_tenth, presets};
use rlcontrol::systems::ContinuousPreset;
use serde_json::json;

use super::{LearnArgs, learner_flags, refuse};
use crate::format::{fit_width, number, plural};
use crate::progress::Bar;
use crate::settings::Resolved;

/// The basis flags: `--approximator NAME` (on the system's grid), `--centres` (or the tiles
/// per dimension of tile coding).
fn basis_flags(args: &LearnArgs, resolved: &mut Resolved, preset: &ContinuousPreset) -> Result<()> {
    if let Some(name) = &args.approximator {
        let grid = if name == "rbf" {
            &preset.rbf_centres
        } else {
            &preset.triangular_centres
        };
        let spec = presets::approximator(name, preset.state_labels.len(), grid)?;
        if !spec.is_linear() {
            bail!(
                "the online learners need a linear basis (triangular, rbf, tiles, polynomial, fourier), not {name}"
            );
        }
        resolved.set("approximator", spec)?;
    }
    let name = resolved
        .get("approximator.kind")
        .and_then(|k| k.as_str())
        .unwrap_or_default()
        .to_string();
    let centres = resolved
        .first_of(&["approximator.centres", "approximator.tiles"])
        .unwrap_or("approximator.centres");
    resolved.flag(
        "--centres",
        centres,
        args.centres.as_ref(),
        &format!("the {name} basis"),
    )
}

/// The experiment the flags describe: the preset of `system` and the learner, one run.
fn experiment(
    args: &LearnArgs,
    system: &str,
    preset: &ContinuousPreset,
) -> Result<ControlExperiment> {
    let kind = args.algorithm();
    if !ONLINE_ALGORITHMS.contains(&kind) {
        bail!(
            "unknown algorithm '{kind}' for a continuous system (known: {})",
            ONLINE_ALGORITHMS.join(", ")
        );
    }
    let mut resolved = Resolved::new(&ControlExperiment::for_system(system, kind)?)?;
    resolved.set("runs", 1)?;
    resolved.flag("--trials", "trials", args.trials, kind)?;
    resolved.flag("--max-steps", "max_steps", args.max_steps, kind)?;
    resolved.flag("--seed", "seed", args.seed, kind)?;
    if let Some(given) = &args.actions {
        if kind == "actor-critic" {
            bail!("--actions does not apply to actor-critic (it acts in the system's range)");
        }
        let actions = crate::actions::action_list(given)?;
        let bound = preset.actions.largest_magnitude();
        if preset.actions.dimension() == 1 {
            if let Some(bad) = actions
                .values()
                .iter()
                .find(|a| !a.is_finite() || a.abs() > bound)
            {
                bail!(
                    "--actions: {} is outside the system's range [-{bound}, {bound}]",
                    rlcontrol::validate::number_text(*bad)
                );
            }
        }
        resolved.set("actions", actions)?;
    }
    learner_flags(args, &mut resolved, kind)?;
    basis_flags(args, &mut resolved, preset)?;
    resolved.apply_sets(&args.set)?;
    resolved.into_typed()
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
    let experiment = experiment(args, system, preset)?;
    if args.show_settings {
        return crate::settings::show(&experiment);
    }
    let (trials, seed) = (experiment.trials, experiment.seed);
    let start = Instant::now();
    let mut bar = Bar::trials(trials as u64, "trials")
        .with_hint("fewer --trials or a smaller --max-steps make it shorter");
    let result = experiment.run(&mut bar)?;
    bar.finish();
    let seconds = start.elapsed().as_secs_f64();
    let run = &result.runs[0];
    let final_return = run.final_return;
    let algorithm = experiment.algorithm.name();
    let task = experiment.task()?;
    let last_trials = last_tenth(run.greedy_return.len());
    if args.json {
        let out = json!({
            "system": system,
            "algorithm": experiment.algorithm,
            "approximator": experiment.approximator,
            "actions": experiment.actions,
            "seed": seed,
            "trials": run.steps.len(),
            "steps": result.total_steps,
            "termination": result.termination,
            "return_from_x0": final_return,
            "final_return": final_return,
            "within": experiment.within,
            "within_at_end": run.within_at_end,
            "stays_within": run.stays_within,
            "last_trials": last_trials,
            "task": {
                "name": task.name,
                "thresholds": task.thresholds(),
                "met": run.task.met,
                "detail": run.task.detail,
            },
            "mean_return": run.mean_return,
            "reference": result.reference,
            "reached_at_trial": run.reached_at_trial,
            "greedy_returns": run.greedy_return,
            "final_state": run.trajectory.final_state(),
            "seconds": seconds,
        });
        println!("{}", serde_json::to_string(&out)?);
    } else {
        let margin = format!("{}%", number(experiment.within * 100.0));
        let yes = |b: bool| if b { "yes" } else { "no" };
        let gap = (final_return - result.reference) / result.reference.abs() * 100.0;
        let mut text = format!(
            "{algorithm} on {system}: {} trials, {} steps in {seconds:.2} s (seed {})\n",
            run.steps.len(),
            result.total_steps,
            seed
        );
        text += &format!(
            "final greedy return from x0 {} (reference {}, {gap:+.1}%)\n",
            number(final_return),
            number(result.reference),
        );
        text += &format!(
            "within {margin} of the reference at the end: {}; over the last {}: {}\n",
            yes(run.within_at_end),
            plural(last_trials, "trial"),
            yes(run.stays_within),
        );
        text += &format!(
            "task criterion {}/1: {}\n  criterion: {}\n  measured: {}\n",
            usize::from(run.task.met),
            task.name,
            task.thresholds(),
            run.task.detail
        );
        text += &format!(
            "mean return of the final policy over the evaluation set {}\n",
            number(run.mean_return)
        );
        text += &match run.reached_at_trial {
            Some(t) => format!(
                "secondary: first touched the {margin} band at trial {t} (not a measure of the \
                 final policy)\n"
            ),
            None => format!("secondary: never touched the {margin} band\n"),
        };
        print!("{}", fit_width(&text));
    }
    Ok(ExitCode::SUCCESS)
}
