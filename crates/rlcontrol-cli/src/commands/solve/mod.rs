//! `rlcontrol solve`: exact dynamic programming on a finite MDP.

use std::process::ExitCode;
use std::time::Instant;

use anyhow::Result;
use clap::{Args, ValueEnum};
use rlcontrol::dp::{
    EvaluationMethod, FiniteHorizon, ModifiedPolicyIteration, PolicyIteration, PolicySearch,
    QIteration, RelativeValueIteration, StoppingRule, Sweep, ValueIteration, ValueStopping,
};
use rlcontrol::mdp::FiniteMdp;
use rlcontrol::tabular::QTable;
use rlcontrol::{Solver, Termination};
use rlcontrol_plot::{LineChart, Series, SeriesStyle, write_heat_map, write_line_chart};
use serde_json::{Map, Value, json};

use crate::Algorithm;
use crate::format::{
    LONG_ROWS, Table, WIDE_STATES, action_json, greedy_cell, number, q_cell, state_header,
};
use crate::progress::Spinner;
use crate::target::{FiniteTarget, finite_target};

mod maze_plot;
mod q_methods;
mod report;
mod value_methods;

use q_methods::*;
use report::*;
use value_methods::*;

/// Options of `solve`.
#[derive(Debug, Args)]
pub struct SolveArgs {
    /// A built-in finite system (`cleaning-robot`, `forest:states=1000`, ...) or a .npz/.json file.
    pub target: String,
    /// The algorithm.
    #[arg(long, value_enum, default_value = "q-iteration")]
    pub algorithm: Algorithm,
    /// Discount factor, overriding the system's or the file's.
    #[arg(long, allow_negative_numbers = true)]
    pub gamma: Option<f64>,
    /// Stopping tolerance: ε_QI for Q-iteration, ε_PE of each evaluation for policy iteration,
    /// the return accuracy ε_MC for policy search (defaults 1e-9, 1e-9, 0.01); for value
    /// iteration and relative value iteration the largest change of V that stops them, for
    /// modified policy iteration both the span that stops it and the accuracy of each
    /// evaluation (default 1e-9).
    #[arg(long, allow_negative_numbers = true, value_parser = crate::numbers::non_negative)]
    pub tolerance: Option<f64>,
    /// Iteration limit (Q-iteration and value-iteration iterations, policy-iteration
    /// improvements).
    #[arg(long, value_parser = crate::numbers::count)]
    pub max_iterations: Option<usize>,
    /// The stopping rule: for Q-iteration `residual` (default) or `distance`, the guaranteed
    /// distance to Q* (γ/(1−γ) times the residual, needs γ < 1); for value iteration and
    /// Gauss–Seidel `sup-norm` (default) or `span` of the change of V.
    #[arg(long, value_enum)]
    pub stopping: Option<Stopping>,
    /// Policy evaluation inside policy iteration.
    #[arg(long, value_enum, default_value = "iterative")]
    pub evaluation: Evaluation,
    /// Initial policy of policy iteration: one action index per state, or one index for all.
    #[arg(long, value_delimiter = ',', value_name = "U,U,...", value_parser = crate::numbers::whole)]
    pub initial_policy: Option<Vec<usize>>,
    /// Start each iterative or Krylov policy evaluation from the previous Q^h instead of 0
    /// (fewer sweeps on large problems; the notes' sweep counts assume a start from 0).
    #[arg(long)]
    pub warm_start: bool,
    /// Q-iteration: gather the successor values from an f32 copy of V in the first sweeps,
    /// until the residual is near what f32 can resolve, then in f64 (the last sweep is exact,
    /// so the tolerance and the error bound keep their meaning; Q differs from the f64-only
    /// run within that bound). Faster beyond the cache (10^6 states).
    #[arg(long)]
    pub single_precision_gather: bool,
    /// Horizon K of policy search (default: from the accuracy by the horizon formula, which
    /// needs γ < 1), or the number of stages N of finite-horizon (required).
    #[arg(long, value_parser = crate::numbers::whole)]
    pub horizon: Option<usize>,
    /// Modified policy iteration: the most evaluation sweeps after each improvement (default
    /// 10).
    #[arg(long, value_name = "M", value_parser = crate::numbers::count)]
    pub evaluation_sweeps: Option<usize>,
    /// Relative value iteration: the state whose value is the gain subtracted at every
    /// iteration (default: the last state).
    #[arg(long, value_name = "X", value_parser = crate::numbers::whole)]
    pub reference_state: Option<usize>,
    /// Print every iterate (Q-iteration) or every evaluated policy (policy iteration).
    #[arg(long)]
    pub trace: bool,
    /// Also plot V: a heat map over the cells for gridworlds, V(x) against x otherwise. A
    /// .svg or .png file, or a directory that receives value.svg and value.png.
    #[arg(long, value_name = "DIR|FILE")]
    pub plot: Option<std::path::PathBuf>,
    /// Replace plot files left by an earlier run (they are never replaced otherwise).
    #[arg(long, requires = "plot")]
    pub overwrite: bool,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Stopping rules of Q-iteration and value iteration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Stopping {
    /// Q-iteration: ‖Q_{ℓ+1} − Q_ℓ‖∞ ≤ tolerance.
    Residual,
    /// Q-iteration: γ/(1−γ) ‖Q_{ℓ+1} − Q_ℓ‖∞ ≤ tolerance, guaranteeing ‖Q − Q*‖∞ ≤ tolerance.
    Distance,
    /// Value iteration: ‖V_{k+1} − V_k‖∞ ≤ tolerance.
    SupNorm,
    /// Value iteration: max − min of V_{k+1} − V_k ≤ tolerance.
    Span,
}

/// Policy evaluation methods.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Evaluation {
    /// Sweeps until the residual is below the tolerance.
    Iterative,
    /// A sparse LU solve of (I − γ P_h) V = r_h.
    Exact,
    /// Jacobi-preconditioned BiCGSTAB on (I − γ P_h) V = r_h until ‖r_h + γ P_h V − V‖∞ is
    /// below the tolerance (warm-started from the previous V with --warm-start); the fastest
    /// on large models.
    Krylov,
}

/// Refuses the flags that do not apply to the chosen algorithm, naming the ones they apply to.
fn check_flags(args: &SolveArgs) -> Result<()> {
    use Algorithm::*;
    let algorithm = args.algorithm;
    let single = [
        (
            args.initial_policy.is_some(),
            "--initial-policy",
            PolicyIteration,
        ),
        (args.warm_start, "--warm-start", PolicyIteration),
        (
            args.single_precision_gather,
            "--single-precision-gather",
            QIteration,
        ),
        (
            args.evaluation != Evaluation::Iterative,
            "--evaluation",
            PolicyIteration,
        ),
        (
            args.evaluation_sweeps.is_some(),
            "--evaluation-sweeps",
            ModifiedPolicyIteration,
        ),
        (
            args.reference_state.is_some(),
            "--reference-state",
            RelativeValueIteration,
        ),
    ];
    for (given, flag, owner) in single {
        if given && algorithm != owner {
            anyhow::bail!("{flag} applies to --algorithm {} only", name(owner));
        }
    }
    if args.horizon.is_some() && !matches!(algorithm, PolicySearch | FiniteHorizon) {
        anyhow::bail!("--horizon applies to --algorithm policy-search and finite-horizon only");
    }
    if algorithm == FiniteHorizon {
        if args.horizon.is_none() {
            anyhow::bail!("--algorithm finite-horizon needs --horizon N, the number of stages");
        }
        for (given, flag) in [
            (args.tolerance.is_some(), "--tolerance"),
            (args.max_iterations.is_some(), "--max-iterations"),
        ] {
            if given {
                anyhow::bail!(
                    "{flag} does not apply to --algorithm finite-horizon (it computes --horizon stages)"
                );
            }
        }
    }
    if let Some(stopping) = args.stopping {
        let (fits, expected) = match algorithm {
            QIteration => (
                matches!(stopping, Stopping::Residual | Stopping::Distance),
                "residual or distance",
            ),
            ValueIteration | GaussSeidel => (
                matches!(stopping, Stopping::SupNorm | Stopping::Span),
                "sup-norm or span",
            ),
            _ => anyhow::bail!(
                "--stopping applies to --algorithm q-iteration, value-iteration and gauss-seidel only"
            ),
        };
        if !fits {
            let given = stopping
                .to_possible_value()
                .map(|v| v.get_name().to_string());
            anyhow::bail!(
                "--stopping {} does not apply to --algorithm {}: it takes {expected}",
                given.unwrap_or_default(),
                name(algorithm)
            );
        }
    }
    Ok(())
}

/// The name of an algorithm as `--algorithm` spells it.
fn name(algorithm: Algorithm) -> String {
    algorithm
        .to_possible_value()
        .map(|v| v.get_name().to_string())
        .unwrap_or_default()
}

pub fn run(args: &SolveArgs) -> Result<ExitCode> {
    check_flags(args)?;
    let target = finite_target(&args.target, args.gamma, "solve")?;
    // Output files are checked before the work starts.
    let plots = match &args.plot {
        Some(path) => crate::format::plot_files(path, "value", args.overwrite)?,
        None => Vec::new(),
    };
    let report = match args.algorithm {
        Algorithm::QIteration => q_iteration(args, &target)?,
        Algorithm::PolicyIteration => policy_iteration(args, &target)?,
        Algorithm::PolicySearch => policy_search(args, &target)?,
        Algorithm::ValueIteration => value_iteration(args, &target, Sweep::Jacobi)?,
        Algorithm::GaussSeidel => value_iteration(args, &target, Sweep::GaussSeidel)?,
        Algorithm::ModifiedPolicyIteration => modified_policy_iteration(args, &target)?,
        Algorithm::RelativeValueIteration => relative_value_iteration(args, &target)?,
        Algorithm::FiniteHorizon => finite_horizon(args, &target)?,
    };
    if !plots.is_empty() {
        for file in &plots {
            write_value_plot(&target, &report.values, file)?;
        }
    }
    if args.json {
        println!("{}", serde_json::to_string(&Value::Object(report.json))?);
    } else {
        print!("{}", crate::format::fit_width(&report.text));
    }
    Ok(ExitCode::SUCCESS)
}

/// Runs `solver` on `mdp` behind a spinner that shows `measure`, and returns its output with
/// the seconds the run took.
fn solve_timed<S: Solver<FiniteMdp>>(
    solver: &S,
    mdp: &FiniteMdp,
    measure: &'static str,
) -> Result<(S::Output, f64)> {
    let start = Instant::now();
    let mut spinner = Spinner::new(measure);
    let result = solver.solve_observed(mdp, &mut spinner)?;
    spinner.finish();
    Ok((result, start.elapsed().as_secs_f64()))
}

/// Plots V: on the map for mazes (walls grey, the greedy action as arrows), else against x.
fn write_value_plot(target: &FiniteTarget, values: &[f64], path: &std::path::Path) -> Result<()> {
    let title = format!("V of {}", target.name);
    if let Some(map) = maze_plot::maze_map(target, values) {
        write_heat_map(&map, path)?;
        return Ok(());
    }
    write_line_chart(
        &LineChart {
            title,
            x_label: "state x".into(),
            y_label: "V(x)".into(),
            series: vec![Series {
                label: "V".into(),
                x: (0..values.len()).map(|x| x as f64).collect(),
                mean: values.to_vec(),
                band: None,
                style: SeriesStyle::Line,
            }],
            log_y: false,
        },
        path,
    )?;
    Ok(())
}
