//! `rlcontrol run` for online-learning experiments on continuous systems: curves of the greedy
//! return after each trial against the reference, trajectories of the learned policies.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use rlcontrol::experiment::{
    ControlExperimentConfig, ControlResult, PlotFormat, run_control_experiment,
};
use rlcontrol::systems::{BuiltSystem, build_system};
use rlcontrol_plot::{LineChart, Series, TimeSeries, write_line_chart, write_time_series};
use serde_json::{Value, json};

use super::run::RunArgs;
use crate::format::number;
use crate::progress::step_bar;

/// Whether the TOML text is an online-learning experiment on a continuous system.
pub fn is_control_experiment(text: &str) -> bool {
    text.parse::<toml::Table>()
        .map(|t| t.contains_key("approximator"))
        .unwrap_or(false)
}

fn extension(format: PlotFormat) -> &'static str {
    match format {
        PlotFormat::Svg => "svg",
        PlotFormat::Png => "png",
    }
}

fn files(config: &ControlExperimentConfig, dir: &Path) -> Vec<PathBuf> {
    let mut files = vec![
        dir.join("runs.csv"),
        dir.join("aggregate.csv"),
        dir.join("summary.json"),
    ];
    for format in &config.output.plots {
        for name in ["greedy_return", "trajectory"] {
            files.push(dir.join(format!("{name}.{}", extension(*format))));
        }
    }
    files
}

/// Runs one control experiment file; returns its JSON summary.
pub fn run_one(args: &RunArgs, path: &Path, directory: &Path) -> Result<Value> {
    let mut config = ControlExperimentConfig::from_file(path)?;
    if let Some(runs) = args.runs {
        config.runs = runs;
    }
    if let Some(trials) = args.trials {
        config.trials = trials;
    }
    if let Some(seed) = args.seed {
        config.seed = seed;
    }
    config.check()?;
    let outputs = files(&config, directory);
    if !args.overwrite {
        if let Some(existing) = outputs.iter().find(|f| f.exists()) {
            bail!(
                "{} exists; pass --overwrite to replace earlier results, or choose another --out",
                existing.display()
            );
        }
    }
    let start = Instant::now();
    let bar = step_bar((config.runs * config.trials) as u64, "trials");
    let (result, sampling_time) = match build_system(&config.system)? {
        BuiltSystem::DcMotor(motor) => {
            let ts = motor.sampling_time;
            let evaluation = rlcontrol::systems::DcMotor::evaluation_states();
            (
                run_control_experiment(&config, &motor, &evaluation, &|| bar.inc(1)),
                ts,
            )
        }
        BuiltSystem::Pendulum(pendulum) => {
            let ts = pendulum.sampling_time;
            let evaluation = rlcontrol::systems::Pendulum::evaluation_states();
            (
                run_control_experiment(&config, &pendulum, &evaluation, &|| bar.inc(1)),
                ts,
            )
        }
        BuiltSystem::Finite(name, _) => {
            bail!(
                "{name} is a finite MDP; online approximate experiments need dc-motor or pendulum"
            )
        }
    };
    let result = result.with_context(|| path.display().to_string())?;
    bar.finish_and_clear();
    let seconds = start.elapsed().as_secs_f64();
    std::fs::create_dir_all(directory)
        .with_context(|| format!("cannot create {}", directory.display()))?;
    write_csvs(&result, directory)?;
    let summary = summary(&config, &result, seconds, directory);
    std::fs::write(
        directory.join("summary.json"),
        serde_json::to_string_pretty(&summary)? + "\n",
    )
    .with_context(|| format!("cannot write {}", directory.join("summary.json").display()))?;
    for format in &config.output.plots {
        let ext = extension(*format);
        write_line_chart(
            &curve_chart(&config, &result),
            &directory.join(format!("greedy_return.{ext}")),
        )?;
        write_time_series(
            &trajectory(&config, &result, sampling_time),
            &directory.join(format!("trajectory.{ext}")),
        )?;
    }
    if !args.json {
        print!("{}", text(&config, &result, seconds, &outputs));
    }
    Ok(summary)
}

fn write_csvs(result: &ControlResult, dir: &Path) -> Result<()> {
    let mut runs = csv::Writer::from_path(dir.join("runs.csv"))?;
    runs.write_record([
        "run",
        "seed",
        "trial",
        "greedy_return",
        "trial_return",
        "steps",
    ])?;
    for run in &result.runs {
        for t in 0..run.steps.len() {
            runs.write_record([
                run.run.to_string(),
                run.seed.to_string(),
                (t + 1).to_string(),
                format!("{:?}", run.greedy_return[t]),
                format!("{:?}", run.trial_return[t]),
                format!("{:?}", run.steps[t]),
            ])?;
        }
    }
    runs.flush()?;
    let mut aggregate = csv::Writer::from_path(dir.join("aggregate.csv"))?;
    aggregate.write_record([
        "trial",
        "greedy_return_mean",
        "greedy_return_lower",
        "greedy_return_upper",
        "trial_return_mean",
        "trial_return_lower",
        "trial_return_upper",
    ])?;
    for (t, (g, r)) in result
        .greedy_return
        .iter()
        .zip(&result.trial_return)
        .enumerate()
    {
        aggregate.write_record(std::iter::once((t + 1).to_string()).chain(
            [g.mean, g.lower, g.upper, r.mean, r.lower, r.upper].map(|v| format!("{v:?}")),
        ))?;
    }
    aggregate.flush()?;
    Ok(())
}

fn summary(
    config: &ControlExperimentConfig,
    result: &ControlResult,
    seconds: f64,
    dir: &Path,
) -> Value {
    let runs = &result.runs;
    json!({
        "experiment": config.title(),
        "system": config.system,
        "algorithm": config.algorithm,
        "approximator": config.approximator,
        "actions": config.actions,
        "runs": config.runs,
        "trials": config.trials,
        "max_steps": config.max_steps,
        "seed": config.seed,
        "reference": result.reference,
        "within": config.within,
        "final_greedy_return": result.greedy_return.last(),
        "runs_reaching": result.runs_reaching,
        "trials_to_reach": result.trials_to_reach,
        "steps_to_reach": result.steps_to_reach,
        "reached_at_trial": runs.iter().map(|r| r.reached_at_trial).collect::<Vec<_>>(),
        "final_states": runs.iter().map(|r| r.trajectory.final_state().to_vec()).collect::<Vec<_>>(),
        "mean_return": runs.iter().map(|r| r.mean_return).sum::<f64>() / runs.len().max(1) as f64,
        "total_steps": result.total_steps,
        "seconds": seconds,
        "output": dir.display().to_string(),
    })
}

fn curve_chart(config: &ControlExperimentConfig, result: &ControlResult) -> LineChart {
    let x: Vec<f64> = (1..=result.greedy_return.len()).map(|t| t as f64).collect();
    LineChart {
        title: config.title(),
        x_label: "trial".into(),
        y_label: "greedy return from the test state".into(),
        series: vec![
            Series {
                label: format!("mean of {} runs, 95% CI", config.runs),
                x: x.clone(),
                mean: result.greedy_return.iter().map(|m| m.mean).collect(),
                band: Some((
                    result.greedy_return.iter().map(|m| m.lower).collect(),
                    result.greedy_return.iter().map(|m| m.upper).collect(),
                )),
            },
            Series {
                label: "reference (fuzzy Q-iteration)".into(),
                mean: vec![result.reference; x.len()],
                x,
                band: None,
            },
        ],
        log_y: false,
    }
}

fn trajectory(config: &ControlExperimentConfig, result: &ControlResult, ts: f64) -> TimeSeries {
    let record = &result.runs[0].trajectory;
    let steps = record.actions.len();
    let d = record.dimension.max(1);
    let state = |k: usize| {
        (0..steps)
            .map(|t| record.states[t * d + k])
            .collect::<Vec<f64>>()
    };
    TimeSeries {
        title: format!(
            "{}: learned policy from the test state (run 0)",
            config.title()
        ),
        time: (0..steps).map(|t| t as f64 * ts).collect(),
        time_label: "t (s)".into(),
        panels: vec![
            ("α (rad)".into(), state(0)),
            ("α̇ (rad/s)".into(), state(1.min(d - 1))),
            ("u (V)".into(), record.actions.clone()),
            ("r".into(), record.rewards.clone()),
        ],
    }
}

fn text(
    config: &ControlExperimentConfig,
    result: &ControlResult,
    seconds: f64,
    outputs: &[PathBuf],
) -> String {
    let last = result.greedy_return.last();
    let mut out = format!(
        "{}: {} runs × {} trials of {} steps, {} steps in {seconds:.2} s\n",
        config.title(),
        config.runs,
        config.trials,
        config.max_steps,
        result.total_steps
    );
    out.push_str(&format!(
        "reference return {}; greedy return after the last trial {} [{}, {}]\n",
        number(result.reference),
        last.map_or("-".into(), |m| number(m.mean)),
        last.map_or("-".into(), |m| number(m.lower)),
        last.map_or("-".into(), |m| number(m.upper)),
    ));
    let reach = match (&result.trials_to_reach, &result.steps_to_reach) {
        (Some(t), Some(s)) => format!(
            "trial {} [{}, {}] on average, {} steps",
            number(t.mean),
            number(t.lower),
            number(t.upper),
            number(s.mean)
        ),
        _ => "never".into(),
    };
    out.push_str(&format!(
        "within {}% of the reference: {} of {} runs; first reached at {reach}\n",
        config.within * 100.0,
        result.runs_reaching,
        config.runs
    ));
    out.push_str("wrote:");
    for f in outputs {
        out.push_str(&format!(" {}", f.display()));
    }
    out.push('\n');
    out
}
