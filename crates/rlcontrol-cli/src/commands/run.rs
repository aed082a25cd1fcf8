//! `rlcontrol run`: an experiment file → seeded parallel runs → CSV, JSON summary and plots.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use clap::Args;
use rlcontrol::experiment::{
    ExperimentConfig, ExperimentResult, METRICS, PlotFormat, run_experiment,
};
use rlcontrol_plot::{LineChart, Series, write_line_chart};
use serde_json::{Value, json};

use crate::format::{Table, number};
use crate::progress::step_bar;
use crate::target::finite_target;

/// Options of `run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Experiment files (TOML), e.g. experiments/q_learning_cleaning_robot.toml. With several,
    /// each writes into its own subdirectory and comparison plots put their curves together.
    #[arg(required = true)]
    pub experiments: Vec<PathBuf>,
    /// Number of runs, overriding the file's.
    #[arg(long)]
    pub runs: Option<usize>,
    /// Trials per run, overriding the file's.
    #[arg(long)]
    pub trials: Option<usize>,
    /// Master seed, overriding the file's.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Output directory (default: the file's `output.directory`, else out/STEM where STEM is
    /// the file name without extension; with several files, DIR/STEM for each).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Replace result files left by an earlier run in the output directory.
    #[arg(long)]
    pub overwrite: bool,
    /// Print the summary as one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Human names of the metrics, for plots.
fn metric_label(metric: &str) -> &'static str {
    match metric {
        "q_error" => "‖Q − Q*‖∞",
        "wrong_actions" => "states with a non-optimal greedy action",
        "return" => "discounted return of the trial",
        _ => "steps of the trial",
    }
}

/// One experiment file, prepared: its settings, the model and where its results go.
struct Prepared {
    path: PathBuf,
    config: ExperimentConfig,
    target: crate::target::FiniteTarget,
    directory: PathBuf,
}

fn stem(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "experiment".into())
}

fn prepare(args: &RunArgs, path: &Path, several: bool) -> Result<Prepared> {
    let mut config = ExperimentConfig::from_file(path)?;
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
    let target = finite_target(&config.system, config.gamma, "an experiment")
        .with_context(|| format!("{}: system", path.display()))?;
    let directory = match (&args.out, &config.output.directory) {
        (Some(dir), _) if several => dir.join(stem(path)),
        (Some(dir), _) => dir.clone(),
        (None, Some(dir)) => PathBuf::from(dir),
        (None, None) => PathBuf::from("out").join(stem(path)),
    };
    Ok(Prepared {
        path: path.to_path_buf(),
        config,
        target,
        directory,
    })
}

pub fn run(args: &RunArgs) -> Result<ExitCode> {
    let several = args.experiments.len() > 1;
    let control: Vec<bool> = args
        .experiments
        .iter()
        .map(|p| {
            std::fs::read_to_string(p)
                .map(|t| super::run_control::is_control_experiment(&t))
                .unwrap_or(false)
        })
        .collect();
    if control.iter().any(|&c| c) {
        if !control.iter().all(|&c| c) {
            bail!(
                "give either tabular experiments or online experiments on continuous systems, not both"
            );
        }
        let mut summaries = Vec::new();
        for path in &args.experiments {
            let directory = match &args.out {
                Some(dir) if several => dir.join(stem(path)),
                Some(dir) => dir.clone(),
                None => PathBuf::from("out").join(stem(path)),
            };
            summaries.push(super::run_control::run_one(args, path, &directory)?);
        }
        if args.json {
            let out = if several {
                json!(summaries)
            } else {
                summaries.remove(0)
            };
            println!("{}", serde_json::to_string(&out)?);
        }
        return Ok(ExitCode::SUCCESS);
    }
    let prepared: Vec<Prepared> = args
        .experiments
        .iter()
        .map(|path| prepare(args, path, several))
        .collect::<Result<_>>()?;
    let comparison_dir = args.out.clone().unwrap_or_else(|| PathBuf::from("out"));
    // Every file is checked before any work starts: nothing is overwritten unasked.
    let mut files: Vec<PathBuf> = prepared
        .iter()
        .flat_map(|p| output_files(&p.config, &p.directory))
        .collect();
    if several {
        files.extend(comparison_files(&comparison_dir));
    }
    if !args.overwrite {
        if let Some(existing) = files.iter().find(|f| f.exists()) {
            bail!(
                "{} exists; pass --overwrite to replace earlier results, or choose another --out",
                existing.display()
            );
        }
    }
    let total: usize = prepared
        .iter()
        .map(|p| p.config.runs * p.config.trials)
        .sum();
    let bar = step_bar(total as u64, "trials");
    let mut outcomes = Vec::with_capacity(prepared.len());
    for p in &prepared {
        let start = Instant::now();
        let result = run_experiment(&p.config, &p.target.mdp, &|| bar.inc(1))
            .with_context(|| p.path.display().to_string())?;
        let seconds = start.elapsed().as_secs_f64();
        write_results(p, &result, seconds)?;
        outcomes.push((result, seconds));
    }
    bar.finish_and_clear();
    if several {
        write_comparison(&prepared, &outcomes, &comparison_dir)?;
    }
    if args.json {
        let summaries: Vec<Value> = prepared
            .iter()
            .zip(&outcomes)
            .map(|(p, (result, seconds))| {
                summary_json(&p.config, &p.target.mdp, result, *seconds, &p.directory)
            })
            .collect();
        let out = if several {
            json!(summaries)
        } else {
            summaries[0].clone()
        };
        println!("{}", serde_json::to_string(&out)?);
    } else {
        for (p, (result, seconds)) in prepared.iter().zip(&outcomes) {
            print!(
                "{}",
                summary_text(
                    &p.config,
                    result,
                    *seconds,
                    &output_files(&p.config, &p.directory)
                )
            );
        }
        if several {
            println!("comparison plots in {}", comparison_dir.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn write_results(p: &Prepared, result: &ExperimentResult, seconds: f64) -> Result<()> {
    let directory = &p.directory;
    std::fs::create_dir_all(directory)
        .with_context(|| format!("cannot create {}", directory.display()))?;
    write_runs_csv(result, &directory.join("runs.csv"))?;
    write_aggregate_csv(result, &directory.join("aggregate.csv"))?;
    let summary = summary_json(&p.config, &p.target.mdp, result, seconds, directory);
    let path = directory.join("summary.json");
    std::fs::write(&path, serde_json::to_string_pretty(&summary)? + "\n")
        .with_context(|| format!("cannot write {}", path.display()))?;
    for metric in METRICS {
        for format in &p.config.output.plots {
            let path = directory.join(format!("{metric}.{}", extension(*format)));
            write_line_chart(&chart(&p.config, result, metric), &path)?;
        }
    }
    Ok(())
}

fn comparison_files(directory: &Path) -> Vec<PathBuf> {
    METRICS
        .iter()
        .flat_map(|m| ["svg", "png"].map(|e| directory.join(format!("comparison-{m}.{e}"))))
        .collect()
}

/// One chart per metric with the mean curve and band of every experiment.
fn write_comparison(
    prepared: &[Prepared],
    outcomes: &[(ExperimentResult, f64)],
    directory: &Path,
) -> Result<()> {
    std::fs::create_dir_all(directory)
        .with_context(|| format!("cannot create {}", directory.display()))?;
    for metric in METRICS {
        let series = prepared
            .iter()
            .zip(outcomes)
            .map(|(p, (result, _))| {
                let mut one = chart(&p.config, result, metric).series.remove(0);
                one.label = p.config.title();
                one
            })
            .collect();
        let chart = LineChart {
            title: format!("{} (mean, 95% CI)", metric_label(metric)),
            x_label: "trial".into(),
            y_label: metric_label(metric).into(),
            series,
            log_y: false,
        };
        for path in comparison_files(directory).iter().filter(|f| {
            f.file_stem()
                .is_some_and(|s| s.to_string_lossy() == format!("comparison-{metric}"))
        }) {
            write_line_chart(&chart, path)?;
        }
    }
    Ok(())
}

fn extension(format: PlotFormat) -> &'static str {
    match format {
        PlotFormat::Svg => "svg",
        PlotFormat::Png => "png",
    }
}

/// Every file a run writes, checked before anything is computed.
fn output_files(config: &ExperimentConfig, directory: &Path) -> Vec<PathBuf> {
    let mut files = vec![
        directory.join("runs.csv"),
        directory.join("aggregate.csv"),
        directory.join("summary.json"),
    ];
    for metric in METRICS {
        for format in &config.output.plots {
            files.push(directory.join(format!("{metric}.{}", extension(*format))));
        }
    }
    files
}

fn write_runs_csv(result: &ExperimentResult, path: &Path) -> Result<()> {
    let mut writer =
        csv::Writer::from_path(path).with_context(|| format!("cannot write {}", path.display()))?;
    let mut header = vec!["run".to_string(), "seed".into(), "trial".into()];
    header.extend(METRICS.iter().map(|m| m.to_string()));
    writer.write_record(&header)?;
    for run in &result.runs {
        for t in 0..run.steps.len() {
            let mut record = vec![
                run.run.to_string(),
                run.seed.to_string(),
                (t + 1).to_string(),
            ];
            record.extend(METRICS.iter().map(|m| format!("{:?}", run.metric(m)[t])));
            writer.write_record(&record)?;
        }
    }
    writer.flush()?;
    Ok(())
}

fn write_aggregate_csv(result: &ExperimentResult, path: &Path) -> Result<()> {
    let mut writer =
        csv::Writer::from_path(path).with_context(|| format!("cannot write {}", path.display()))?;
    let mut header = vec!["trial".to_string()];
    for m in METRICS {
        header.extend([
            format!("{m}_mean"),
            format!("{m}_lower"),
            format!("{m}_upper"),
        ]);
    }
    writer.write_record(&header)?;
    let trials = result.aggregate[0].len();
    for t in 0..trials {
        let mut record = vec![(t + 1).to_string()];
        for curve in &result.aggregate {
            let m = curve[t];
            record.extend([m.mean, m.lower, m.upper].map(|v| format!("{v:?}")));
        }
        writer.write_record(&record)?;
    }
    writer.flush()?;
    Ok(())
}

fn chart(config: &ExperimentConfig, result: &ExperimentResult, metric: &str) -> LineChart {
    let index = METRICS.iter().position(|m| *m == metric).unwrap_or(0);
    let curve = &result.aggregate[index];
    let x: Vec<f64> = (1..=curve.len()).map(|t| t as f64).collect();
    LineChart {
        title: config.title(),
        x_label: "trial".into(),
        y_label: metric_label(metric).into(),
        series: vec![Series {
            label: format!("mean of {} runs, 95% CI", config.runs),
            x,
            mean: curve.iter().map(|m| m.mean).collect(),
            band: Some((
                curve.iter().map(|m| m.lower).collect(),
                curve.iter().map(|m| m.upper).collect(),
            )),
        }],
        log_y: false,
    }
}

fn summary_json(
    config: &ExperimentConfig,
    mdp: &rlcontrol::mdp::FiniteMdp,
    result: &ExperimentResult,
    seconds: f64,
    directory: &Path,
) -> Value {
    let last = |i: usize| result.aggregate[i].last().copied();
    let finals: serde_json::Map<String, Value> = METRICS
        .iter()
        .enumerate()
        .map(|(i, m)| (m.to_string(), json!(last(i))))
        .collect();
    json!({
        "experiment": config.title(),
        "system": config.system,
        "algorithm": config.algorithm,
        "gamma": mdp.gamma(),
        "runs": config.runs,
        "trials": config.trials,
        "seed": config.seed,
        "max_steps": config.max_steps,
        "final": finals,
        "optimality": result.optimality,
        "total_steps": result.total_steps,
        "seconds": seconds,
        "steps_per_second": result.total_steps as f64 / seconds.max(1e-12),
        "q_star": result.q_star.to_rows(),
        "output": directory.display().to_string(),
    })
}

fn summary_text(
    config: &ExperimentConfig,
    result: &ExperimentResult,
    seconds: f64,
    files: &[PathBuf],
) -> String {
    let mut text = format!(
        "{}: {} runs × {} trials, seed {}, {} steps in {seconds:.2} s\n",
        config.title(),
        config.runs,
        config.trials,
        config.seed,
        result.total_steps
    );
    let mut table = Table::new(vec![
        "metric after the last trial".into(),
        "mean".into(),
        "95% CI".into(),
    ]);
    for (i, metric) in METRICS.iter().enumerate() {
        if let Some(m) = result.aggregate[i].last() {
            table.row(vec![
                metric_label(metric).into(),
                number(m.mean),
                format!("[{}, {}]", number(m.lower), number(m.upper)),
            ]);
        }
    }
    text.push_str(&table.render());
    let o = &result.optimality;
    let optional = |v: Option<usize>| v.map_or("never".to_string(), |t| t.to_string());
    text.push_str(&format!(
        "optimal policy: {} of {} runs at the end; mean curve of wrong actions reaches 0 at trial {}\n",
        o.runs_optimal_at_end,
        config.runs,
        optional(o.mean_curve_optimal_at)
    ));
    text.push_str(&format!(
        "first optimal trial: max over runs {}; stays optimal from trial {} on average (runs that end optimal)\n",
        optional(o.max_first_optimal),
        o.mean_optimal_from
            .map_or("-".to_string(), |m| format!("{m:.1}"))
    ));
    text.push_str("wrote:");
    for f in files {
        text.push_str(&format!(" {}", f.display()));
    }
    text.push('\n');
    text
}
