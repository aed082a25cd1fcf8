//! `rlcontrol fit`: offline approximate DP/RL on a continuous system (fuzzy Q-iteration,
//! fitted Q-iteration, LSPI), evaluated by greedy rollouts, with heat maps and trajectories.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, Result, anyhow, bail};
use clap::Args;
use rlcontrol::approx::QApproximator;
use rlcontrol::eval::{greedy_return, greedy_trajectory, mean_greedy_return};
use rlcontrol::mdp::{DiscreteActions, System};
use rlcontrol::offline::{FitConfig, FitOutcome, FittedQ, fit};
use rlcontrol::systems::{BuiltSystem, DcMotor, Pendulum, build_system};
use rlcontrol_plot::{HeatMap, TimeSeries, write_heat_map, write_time_series};
use serde_json::{Map, Value, json};

use crate::format::number;

/// Options of `fit`.
#[derive(Debug, Args)]
pub struct FitArgs {
    /// A continuous system (`dc-motor`, `pendulum`, with `:key=value` parameters), or a fit
    /// file (.toml) such as experiments/dc_motor_lspi.toml.
    pub target: String,
    /// fuzzy-q-iteration, fitted-q-iteration or lspi (default lspi).
    #[arg(long)]
    pub algorithm: Option<String>,
    /// triangular, rbf, tiles, polynomial, fourier, llr or extra-trees (default: triangular for
    /// fuzzy Q-iteration, rbf for LSPI, llr for fitted Q-iteration).
    #[arg(long)]
    pub approximator: Option<String>,
    /// Grid centres per dimension (triangular, rbf), e.g. 15,9.
    #[arg(long, value_delimiter = ',')]
    pub centres: Option<Vec<usize>>,
    /// RBF width as a multiple of the grid step.
    #[arg(long)]
    pub width_factor: Option<f64>,
    /// Tiles per dimension (tiles).
    #[arg(long, value_delimiter = ',')]
    pub tiles: Option<Vec<usize>>,
    /// Number of tilings (tiles).
    #[arg(long)]
    pub tilings: Option<usize>,
    /// Degree (polynomial) or order (fourier).
    #[arg(long)]
    pub degree: Option<usize>,
    /// Neighbours K (llr).
    #[arg(long)]
    pub neighbours: Option<usize>,
    /// Trees per ensemble (extra-trees).
    #[arg(long)]
    pub trees: Option<usize>,
    /// Number of uniform random samples, or a .csv/.npz file of samples.
    #[arg(long)]
    pub samples: Option<String>,
    /// Seed of the sampling.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Discrete actions (default: -10,-5,0,5,10 V for the DC motor, -3,0,3 V for the pendulum).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub actions: Option<Vec<f64>>,
    /// Ridge term of LSTD-Q (lspi).
    #[arg(long)]
    pub ridge: Option<f64>,
    /// Stopping tolerance of the algorithm.
    #[arg(long)]
    pub tolerance: Option<f64>,
    /// Iteration limit.
    #[arg(long)]
    pub max_iterations: Option<usize>,
    /// Write heat maps of the greedy policy and of a Q slice, and the trajectory from the test
    /// state, into this directory (SVG and PNG).
    #[arg(long, value_name = "DIR")]
    pub plot: Option<PathBuf>,
    /// Write the samples used to this .csv or .npz (never overwrites).
    #[arg(long, value_name = "FILE")]
    pub save_samples: Option<PathBuf>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// The fit configuration from a file or from the flags.
fn config(args: &FitArgs) -> Result<FitConfig> {
    if args.target.to_ascii_lowercase().ends_with(".toml") {
        return Ok(FitConfig::from_file(&args.target)?);
    }
    let name = args.target.split(':').next().unwrap_or_default();
    let actions = args.actions.clone().unwrap_or_else(|| match name {
        "pendulum" => vec![-3.0, 0.0, 3.0],
        _ => vec![-10.0, -5.0, 0.0, 5.0, 10.0],
    });
    let algorithm = args.algorithm.clone().unwrap_or_else(|| "lspi".into());
    let mut settings = Map::new();
    settings.insert("kind".into(), json!(algorithm));
    for (key, value) in [
        ("tolerance", args.tolerance.map(|v| json!(v))),
        ("max_iterations", args.max_iterations.map(|v| json!(v))),
        ("ridge", args.ridge.map(|v| json!(v))),
    ] {
        if let Some(value) = value {
            settings.insert(key.into(), value);
        }
    }
    let approximator = args.approximator.clone().unwrap_or_else(|| {
        match algorithm.as_str() {
            "fuzzy-q-iteration" => "triangular",
            "fitted-q-iteration" => "llr",
            _ => "rbf",
        }
        .into()
    });
    let mut spec = Map::new();
    spec.insert("kind".into(), json!(approximator));
    let centres = args
        .centres
        .clone()
        .unwrap_or_else(|| match approximator.as_str() {
            "triangular" => vec![41, 21],
            _ => vec![15, 9],
        });
    match approximator.as_str() {
        "triangular" => {
            spec.insert("centres".into(), json!(centres));
        }
        "rbf" => {
            spec.insert("centres".into(), json!(centres));
            if let Some(w) = args.width_factor {
                spec.insert("width_factor".into(), json!(w));
            }
        }
        "tiles" => {
            spec.insert(
                "tiles".into(),
                json!(args.tiles.clone().unwrap_or_else(|| vec![10, 10])),
            );
            spec.insert("tilings".into(), json!(args.tilings.unwrap_or(8)));
        }
        "polynomial" => {
            spec.insert("degree".into(), json!(args.degree.unwrap_or(4)));
        }
        "fourier" => {
            spec.insert("order".into(), json!(args.degree.unwrap_or(5)));
        }
        "llr" => {
            if let Some(k) = args.neighbours {
                spec.insert("neighbours".into(), json!(k));
            }
        }
        "extra-trees" => {
            if let Some(m) = args.trees {
                spec.insert("trees".into(), json!(m));
            }
        }
        other => bail!(
            "unknown approximator '{other}' (known: triangular, rbf, tiles, polynomial, fourier, llr, extra-trees)"
        ),
    }
    let samples = match &args.samples {
        None => json!({"kind": "uniform", "count": 15000, "seed": args.seed}),
        Some(text) => match text.parse::<usize>() {
            Ok(count) => json!({"kind": "uniform", "count": count, "seed": args.seed}),
            Err(_) => json!({"kind": "file", "path": text}),
        },
    };
    let config = json!({
        "system": args.target,
        "actions": actions,
        "algorithm": Value::Object(settings),
        "approximator": Value::Object(spec),
        "samples": samples,
    });
    serde_json::from_value(config).map_err(|e| anyhow!("{e}"))
}

pub fn run(args: &FitArgs) -> Result<ExitCode> {
    let config = config(args)?;
    if let Some(path) = &args.save_samples {
        if path.exists() {
            bail!("{} exists; it is not overwritten", path.display());
        }
    }
    match build_system(&config.system)? {
        BuiltSystem::DcMotor(motor) => {
            let plot_steps = DcMotor::TEST_STEPS;
            let evaluation = DcMotor::evaluation_states();
            let system = DiscreteActions::new(motor, config.actions.clone())?;
            run_on(args, &config, &system, &evaluation, plot_steps)
        }
        BuiltSystem::Pendulum(pendulum) => {
            let evaluation = Pendulum::evaluation_states();
            let system = DiscreteActions::new(pendulum, config.actions.clone())?;
            run_on(args, &config, &system, &evaluation, 600)
        }
        BuiltSystem::Finite(name, _) => bail!(
            "{name} is a finite MDP; fit works on continuous systems (dc-motor, pendulum); use solve for finite MDPs"
        ),
    }
}

fn run_on<S>(
    args: &FitArgs,
    config: &FitConfig,
    system: &DiscreteActions<S>,
    evaluation: &[[f64; 2]],
    plot_steps: usize,
) -> Result<ExitCode>
where
    S: System<State = [f64; 2], Action = f64>,
{
    let start = Instant::now();
    let outcome = fit(config, system)?;
    let fit_seconds = start.elapsed().as_secs_f64();
    let x0 = system.test_state();
    let steps = config.evaluation_steps;
    let return_from_x0 = greedy_return(system, &outcome.q, x0, steps);
    let mean_return = mean_greedy_return(system, &outcome.q, evaluation, steps);
    let trajectory = greedy_trajectory(system, &outcome.q, x0, plot_steps);
    let seconds = start.elapsed().as_secs_f64();
    if let Some(path) = &args.save_samples {
        let samples =
            rlcontrol::offline::collect_samples(&config.samples, system, &config.actions)?;
        rlcontrol::files::write_samples(path, &samples, &config.actions)?;
    }
    if let Some(dir) = &args.plot {
        write_plots(dir, config, system, &outcome.q, &trajectory)?;
    }
    let final_state = trajectory.states.last().copied().unwrap_or(x0);
    let summary = summary(
        config,
        &outcome,
        return_from_x0,
        mean_return,
        fit_seconds,
        seconds,
        x0,
        final_state,
        steps,
    );
    if args.json {
        println!("{}", serde_json::to_string(&summary)?);
    } else {
        let ending = match outcome.period {
            Some(p) => format!(
                "{} (period {p}{})",
                outcome.termination,
                outcome
                    .amplitude
                    .map_or(String::new(), |a| format!(", amplitude {}", number(a)))
            ),
            None => outcome.termination.to_string(),
        };
        println!(
            "{}: {ending} after {} iterations in {fit_seconds:.3} s",
            config.title(),
            outcome.iterations
        );
        if outcome.samples > 0 {
            println!("samples: {}", outcome.samples);
        }
        if let Some(p) = outcome.parameters {
            println!("parameters: {p}");
        }
        println!(
            "greedy policy: return {} from x0 = ({}, {}) over {steps} steps; mean return {} over {} evaluation states",
            number(return_from_x0),
            number(x0[0]),
            number(x0[1]),
            number(mean_return),
            evaluation.len()
        );
        println!(
            "state after {} steps from x0: ({}, {})",
            plot_steps,
            number(final_state[0]),
            number(final_state[1])
        );
        if let Some(dir) = &args.plot {
            println!("plots in {}", dir.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

#[allow(clippy::too_many_arguments)]
fn summary(
    config: &FitConfig,
    outcome: &FitOutcome,
    return_from_x0: f64,
    mean_return: f64,
    fit_seconds: f64,
    seconds: f64,
    x0: [f64; 2],
    final_state: [f64; 2],
    steps: usize,
) -> Value {
    json!({
        "name": config.title(),
        "system": config.system,
        "actions": config.actions,
        "algorithm": config.algorithm,
        "approximator": config.approximator,
        "samples": outcome.samples,
        "parameters": outcome.parameters,
        "iterations": outcome.iterations,
        "termination": outcome.termination,
        "period": outcome.period,
        "amplitude": outcome.amplitude,
        "ridge": outcome.ridge,
        "residuals": outcome.residuals,
        "x0": x0,
        "evaluation_steps": steps,
        "return_from_x0": return_from_x0,
        "mean_return": mean_return,
        "test_final_state": final_state,
        "fit_seconds": fit_seconds,
        "seconds": seconds,
    })
}

/// Heat maps of the greedy policy and of `Q(α, α̇, u ≈ 0)`, and the trajectory from x0.
fn write_plots<S>(
    dir: &Path,
    config: &FitConfig,
    system: &DiscreteActions<S>,
    q: &FittedQ,
    trajectory: &rlcontrol::eval::Trajectory<[f64; 2], usize>,
) -> Result<()>
where
    S: System<State = [f64; 2], Action = f64>,
{
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let (low, high) = rlcontrol::offline::state_box(system)?;
    let points = 101;
    let axis = |d: usize| -> Vec<f64> {
        (0..points)
            .map(|k| low[d] + (high[d] - low[d]) * k as f64 / (points - 1) as f64)
            .collect()
    };
    let (alpha, velocity) = (axis(0), axis(1));
    let zero_action = config
        .actions
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
        .map_or(0, |(j, _)| j);
    let mut scratch = Default::default();
    let mut values = vec![0.0; q.num_actions()];
    let mut policy = vec![vec![0.0; points]; points];
    let mut q_slice = vec![vec![0.0; points]; points];
    for (r, &v) in velocity.iter().enumerate() {
        for (c, &a) in alpha.iter().enumerate() {
            q.q_values(&[a, v], &mut scratch, &mut values);
            let best = rlcontrol::tabular::first_argmax(&values);
            policy[r][c] = config.actions[best];
            q_slice[r][c] = values[zero_action];
        }
    }
    let title = config.title();
    let heat = |name: &str, values: Vec<Vec<f64>>, label: &str| HeatMap {
        title: format!("{title}: {name}"),
        x_label: "α (rad)".into(),
        y_label: "α̇ (rad/s)".into(),
        x: alpha.clone(),
        y: velocity.clone(),
        values,
        colorbar_label: label.into(),
    };
    let ts = sampling_time(&config.system);
    let time: Vec<f64> = (0..trajectory.actions.len())
        .map(|k| k as f64 * ts)
        .collect();
    let states = &trajectory.states[..trajectory.actions.len()];
    let series = TimeSeries {
        title: format!("{title}: greedy trajectory from x0"),
        time,
        time_label: "t (s)".into(),
        panels: vec![
            ("α (rad)".into(), states.iter().map(|x| x[0]).collect()),
            ("α̇ (rad/s)".into(), states.iter().map(|x| x[1]).collect()),
            (
                "u (V)".into(),
                trajectory
                    .actions
                    .iter()
                    .map(|&u| config.actions[u])
                    .collect(),
            ),
            ("r".into(), trajectory.rewards.clone()),
        ],
    };
    for extension in ["svg", "png"] {
        write_heat_map(
            &heat("greedy policy h(α, α̇)", policy.clone(), "u (V)"),
            &dir.join(format!("policy.{extension}")),
        )?;
        let u0 = number(config.actions[zero_action]);
        write_heat_map(
            &heat(&format!("Q(α, α̇, {u0})"), q_slice.clone(), "Q"),
            &dir.join(format!("q.{extension}")),
        )?;
        write_time_series(&series, &dir.join(format!("trajectory.{extension}")))?;
    }
    Ok(())
}

/// The sampling time of the named system (both built-in continuous systems use 5 ms).
fn sampling_time(system: &str) -> f64 {
    match system.split(':').next() {
        Some("pendulum") => Pendulum::default().sampling_time,
        _ => DcMotor::default().sampling_time,
    }
}
