//! `rlcontrol solve`: exact dynamic programming on a finite MDP.

use std::process::ExitCode;
use std::time::Instant;

use anyhow::Result;
use clap::{Args, ValueEnum};
use rlcontrol::Solver;
use rlcontrol::dp::{
    EvaluationMethod, FiniteHorizon, FixedPolicy, ModifiedPolicyIteration, PolicyEvaluation,
    PolicyIteration, PolicySearch, QIteration, RelativeValueIteration, StoppingRule, Sweep,
    ValueIteration, ValueStopping,
};
use rlcontrol::mdp::FiniteMdp;
use rlcontrol::tabular::QTable;
use rlcontrol_plot::{HeatMap, LineChart, Series, write_heat_map, write_line_chart};
use serde_json::{Map, Value, json};

use crate::Algorithm;
use crate::format::{
    LONG_ROWS, Table, WIDE_STATES, action_json, greedy_cell, number, q_cell, state_header,
};
use crate::progress::Spinner;
use crate::target::{FiniteTarget, finite_target};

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
    #[arg(long, allow_negative_numbers = true)]
    pub tolerance: Option<f64>,
    /// Iteration limit (Q-iteration and value-iteration iterations, policy-iteration
    /// improvements).
    #[arg(long)]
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
    #[arg(long, value_delimiter = ',', value_name = "U,U,...")]
    pub initial_policy: Option<Vec<usize>>,
    /// Start each iterative policy evaluation from the previous Q^h instead of 0 (fewer sweeps
    /// on large problems; the notes' sweep counts assume a start from 0).
    #[arg(long)]
    pub warm_start: bool,
    /// Horizon K of policy search (default: from the accuracy by the horizon formula, which
    /// needs γ < 1), or the number of stages N of finite-horizon (required).
    #[arg(long)]
    pub horizon: Option<usize>,
    /// Modified policy iteration: the most evaluation sweeps after each improvement (default
    /// 10).
    #[arg(long, value_name = "M")]
    pub evaluation_sweeps: Option<usize>,
    /// Relative value iteration: the state whose value is the gain subtracted at every
    /// iteration (default: the last state).
    #[arg(long, value_name = "X")]
    pub reference_state: Option<usize>,
    /// Print every iterate (Q-iteration) or every evaluated policy (policy iteration).
    #[arg(long)]
    pub trace: bool,
    /// Also plot V: a heat map over the cells for gridworlds, V(x) against x otherwise. A
    /// .svg or .png file, or a directory that receives value.svg and value.png.
    #[arg(long, value_name = "DIR|FILE")]
    pub plot: Option<std::path::PathBuf>,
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
        Some(path) => crate::format::plot_files(path, "value")?,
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
        let values: Vec<f64> = serde_json::from_value(report.json["v"].clone())?;
        for file in &plots {
            write_value_plot(&target, &values, file)?;
        }
    }
    if args.json {
        println!("{}", serde_json::to_string(&Value::Object(report.json))?);
    } else {
        print!("{}", report.text);
    }
    Ok(ExitCode::SUCCESS)
}

/// Grid coordinates `(row, column)` of every state when all state names have that form.
fn grid_cells(mdp: &FiniteMdp) -> Option<Vec<(usize, usize)>> {
    let names = mdp.state_names()?;
    names
        .iter()
        .map(|name| {
            let inner = name.strip_prefix('(')?.strip_suffix(')')?;
            let (row, column) = inner.split_once(',')?;
            Some((row.trim().parse().ok()?, column.trim().parse().ok()?))
        })
        .collect()
}

/// Plots V: on the grid for mazes (cells without a state are left empty), else against x.
fn write_value_plot(target: &FiniteTarget, values: &[f64], path: &std::path::Path) -> Result<()> {
    let mdp = &target.mdp;
    let title = format!("V of {}", target.name);
    if let Some(cells) = grid_cells(mdp) {
        let rows = cells.iter().map(|c| c.0).max().unwrap_or(0) + 1;
        let columns = cells.iter().map(|c| c.1).max().unwrap_or(0) + 1;
        let mut grid = vec![vec![f64::NAN; columns]; rows];
        for (&(r, c), &v) in cells.iter().zip(values) {
            grid[rows - 1 - r][c] = v;
        }
        write_heat_map(
            &HeatMap {
                title,
                x_label: "column".into(),
                y_label: "row (from the bottom)".into(),
                x: (0..columns).map(|c| c as f64).collect(),
                y: (0..rows).map(|r| r as f64).collect(),
                values: grid,
                colorbar_label: "V(x)".into(),
            },
            path,
        )?;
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
            }],
            log_y: false,
        },
        path,
    )?;
    Ok(())
}

/// What a solve prints: text for people and the JSON fields.
struct Report {
    text: String,
    json: Map<String, Value>,
}

fn header(target: &FiniteTarget, algorithm: &str) -> Report {
    let mdp = &target.mdp;
    let kind = if mdp.is_deterministic() {
        "deterministic"
    } else {
        "stochastic"
    };
    let text = format!(
        "{}: {}, {}, {}, gamma = {}, {kind}\n",
        target.name,
        crate::format::plural(mdp.num_states(), "state"),
        crate::format::plural(mdp.num_actions(), "action"),
        crate::format::plural(mdp.num_entries(), "transition"),
        mdp.gamma()
    );
    let mut json = Map::new();
    json.insert("system".into(), json!(target.name));
    json.insert("algorithm".into(), json!(algorithm));
    json.insert("states".into(), json!(mdp.num_states()));
    json.insert("actions".into(), json!(mdp.num_actions()));
    json.insert("transitions".into(), json!(mdp.num_entries()));
    json.insert("gamma".into(), json!(mdp.gamma()));
    json.insert("deterministic".into(), json!(mdp.is_deterministic()));
    if target.built_in || mdp.action_labels().is_some() {
        let labels: Vec<Value> = (0..mdp.num_actions())
            .map(|u| action_json(mdp, u))
            .collect();
        json.insert("action_labels".into(), json!(labels));
    }
    Report { text, json }
}

/// Adds `q`, `v`, `policy` and `policy_indices` to the JSON fields.
fn insert_solution(json: &mut Map<String, Value>, mdp: &FiniteMdp, q: &QTable, policy: &[usize]) {
    json.insert("q".into(), json!(q.to_rows()));
    json.insert("v".into(), json!(q.policy_values(policy)));
    let labels: Vec<Value> = policy.iter().map(|&u| action_json(mdp, u)).collect();
    json.insert("policy".into(), json!(labels));
    json.insert("policy_indices".into(), json!(policy));
}

/// The table of a solution: rows of Q-tables (`label`, Q), then `h` and `V`.
fn solution_table(
    mdp: &FiniteMdp,
    rows: &[(String, &QTable)],
    final_q: &QTable,
    policy: &[usize],
    policy_label: &str,
    value_label: &str,
) -> String {
    let values = final_q.policy_values(policy);
    if mdp.num_states() <= WIDE_STATES {
        let mut table = Table::new(state_header(mdp, ""));
        for (label, q) in rows {
            let mut cells = vec![label.clone()];
            cells.extend((0..mdp.num_states()).map(|x| q_cell(q, x)));
            table.row(cells);
        }
        let mut h = vec![policy_label.to_string()];
        h.extend((0..mdp.num_states()).map(|x| greedy_cell(mdp, final_q, x, policy[x])));
        table.row(h);
        let mut v = vec![value_label.to_string()];
        v.extend(values.iter().map(|v| number(*v)));
        table.row(v);
        let actions: Vec<String> = (0..mdp.num_actions())
            .map(|u| mdp.action_label(u))
            .collect();
        format!(
            "cells are Q(x,{})\n{}",
            actions.join(");Q(x,"),
            table.render()
        )
    } else {
        let mut header = vec!["state".to_string()];
        header.extend((0..mdp.num_actions()).map(|u| format!("Q(x,{})", mdp.action_label(u))));
        header.push(format!("{policy_label}(x)"));
        header.push(format!("{value_label}(x)"));
        let mut table = Table::new(header);
        for x in 0..mdp.num_states().min(LONG_ROWS) {
            let mut cells = vec![mdp.state_name(x)];
            cells.extend(final_q.row(x).iter().map(|v| number(*v)));
            cells.push(greedy_cell(mdp, final_q, x, policy[x]));
            cells.push(number(values[x]));
            table.row(cells);
        }
        let mut text = table.render();
        if mdp.num_states() > LONG_ROWS {
            text.push_str(&format!(
                "... {} more states (--json prints all)\n",
                mdp.num_states() - LONG_ROWS
            ));
        }
        text
    }
}

/// The table of a solution given by vectors over the states (`h`, `V`, one row each): states
/// as columns for small models, one line per state otherwise.
fn vector_table(mdp: &FiniteMdp, rows: &[(String, Vec<String>)]) -> String {
    if mdp.num_states() <= WIDE_STATES {
        let mut table = Table::new(state_header(mdp, ""));
        for (label, cells) in rows {
            let mut row = vec![label.clone()];
            row.extend(cells.iter().cloned());
            table.row(row);
        }
        return table.render();
    }
    let mut header = vec!["state".to_string()];
    header.extend(rows.iter().map(|(label, _)| format!("{label}(x)")));
    let mut table = Table::new(header);
    for x in 0..mdp.num_states().min(LONG_ROWS) {
        let mut row = vec![mdp.state_name(x)];
        row.extend(rows.iter().map(|(_, cells)| cells[x].clone()));
        table.row(row);
    }
    let mut text = table.render();
    if mdp.num_states() > LONG_ROWS {
        text.push_str(&format!(
            "... {} more states (--json prints all)\n",
            mdp.num_states() - LONG_ROWS
        ));
    }
    text
}

/// The rows `h` and `V` of [`vector_table`].
fn policy_rows(
    mdp: &FiniteMdp,
    policy: &[usize],
    values: &[f64],
    suffix: &str,
) -> Vec<(String, Vec<String>)> {
    vec![
        (
            format!("h{suffix}"),
            policy.iter().map(|&u| mdp.action_label(u)).collect(),
        ),
        (
            format!("V{suffix}"),
            values.iter().map(|&v| number(v)).collect(),
        ),
    ]
}

/// Adds `v`, `policy` and `policy_indices` to the JSON fields of a solver without a Q-table.
fn insert_values(json: &mut Map<String, Value>, mdp: &FiniteMdp, v: &[f64], policy: &[usize]) {
    json.insert("v".into(), json!(v));
    let labels: Vec<Value> = policy.iter().map(|&u| action_json(mdp, u)).collect();
    json.insert("policy".into(), json!(labels));
    json.insert("policy_indices".into(), json!(policy));
}

fn residual_lines(residuals: &[f64]) -> String {
    let mut table = Table::new(vec!["iteration".into(), "residual".into()]);
    for (i, r) in residuals.iter().enumerate() {
        table.row(vec![(i + 1).to_string(), number(*r)]);
    }
    table.render()
}

fn q_iteration(args: &SolveArgs, target: &FiniteTarget) -> Result<Report> {
    let mdp = &target.mdp;
    let defaults = QIteration::default();
    let solver = QIteration {
        tolerance: args.tolerance.unwrap_or(defaults.tolerance),
        stopping: match args.stopping {
            Some(Stopping::Distance) => StoppingRule::DistanceToOptimum,
            _ => StoppingRule::Residual,
        },
        max_iterations: args.max_iterations.unwrap_or(defaults.max_iterations),
        record_iterates: args.trace && mdp.num_states() <= WIDE_STATES,
        ..defaults
    };
    let start = Instant::now();
    let mut spinner = Spinner::new("residual");
    let result = solver.solve_observed(mdp, &mut spinner)?;
    spinner.finish();
    let seconds = start.elapsed().as_secs_f64();
    let policy = result.q.greedy_policy();

    let mut report = header(target, "q-iteration");
    let guarantee = if result.error_bound.is_finite() {
        format!("guaranteed ‖Q − Q*‖∞ ≤ {}", number(result.error_bound))
    } else {
        "no guaranteed distance to Q* at gamma = 1".to_string()
    };
    report.text.push_str(&format!(
        "Q-iteration: {} after {} iterations (last residual {}, tolerance {}, {guarantee})\n",
        result.termination,
        result.iterations,
        number(result.residuals.last().copied().unwrap_or(0.0)),
        number(solver.tolerance),
    ));
    let rows: Vec<(String, &QTable)> = if result.iterates.is_empty() {
        vec![(format!("Q{}", result.iterations), &result.q)]
    } else {
        result
            .iterates
            .iter()
            .enumerate()
            .map(|(i, q)| (format!("Q{}", i + 1), q))
            .collect()
    };
    if args.trace && result.iterates.is_empty() {
        report.text.push_str(&residual_lines(&result.residuals));
    }
    report
        .text
        .push_str(&solution_table(mdp, &rows, &result.q, &policy, "h", "V"));
    report.text.push_str(&format!(
        "cost: {} function evaluations (L |X||U| (2+|U|)); {seconds:.3} s\n",
        result.evaluations
    ));

    let json = &mut report.json;
    insert_solution(json, mdp, &result.q, &policy);
    json.insert("iterations".into(), json!(result.iterations));
    json.insert("evaluations".into(), json!(result.evaluations));
    json.insert("termination".into(), json!(result.termination));
    json.insert("residuals".into(), json!(result.residuals));
    json.insert("error_bound".into(), json!(result.error_bound));
    json.insert("tolerance".into(), json!(solver.tolerance));
    json.insert("seconds".into(), json!(seconds));
    if args.trace {
        let iterates: Vec<_> = result.iterates.iter().map(QTable::to_rows).collect();
        json.insert("iterates".into(), json!(iterates));
    }
    Ok(report)
}

fn initial_policy(args: &SolveArgs, mdp: &FiniteMdp) -> Option<Vec<usize>> {
    args.initial_policy.as_ref().map(|p| {
        if p.len() == 1 {
            vec![p[0]; mdp.num_states()]
        } else {
            p.clone()
        }
    })
}

fn policy_iteration(args: &SolveArgs, target: &FiniteTarget) -> Result<Report> {
    let mdp = &target.mdp;
    let tolerance = args.tolerance.unwrap_or(1e-9);
    let evaluation = match args.evaluation {
        Evaluation::Iterative => EvaluationMethod::Iterative {
            tolerance,
            max_sweeps: 1_000_000,
        },
        Evaluation::Exact => EvaluationMethod::Exact,
    };
    let solver = PolicyIteration {
        evaluation,
        max_iterations: args.max_iterations.unwrap_or(1000),
        initial_policy: initial_policy(args, mdp),
        record_q: args.trace && mdp.num_states() <= WIDE_STATES,
        warm_start: args.warm_start,
        ..PolicyIteration::default()
    };
    let start = Instant::now();
    let mut spinner = Spinner::new("changed actions");
    let result = solver.solve_observed(mdp, &mut spinner)?;
    spinner.finish();
    let seconds = start.elapsed().as_secs_f64();

    let mut report = header(target, "policy-iteration");
    let sweeps: Vec<String> = result
        .evaluation_sweeps
        .iter()
        .map(usize::to_string)
        .collect();
    let method = match args.evaluation {
        Evaluation::Iterative => format!("iterative evaluation to {}", number(tolerance)),
        Evaluation::Exact => "exact evaluation".into(),
    };
    report.text.push_str(&format!(
        "policy iteration ({method}): {} after {} policies; evaluation sweeps {}\n",
        result.termination,
        result.iterations,
        if sweeps.is_empty() {
            "-".into()
        } else {
            sweeps.join(", ")
        }
    ));
    let labels: Vec<String> = (0..result.q_history.len())
        .map(|k| format!("Q^h{k} ({} sweeps)", result.evaluation_sweeps[k]))
        .collect();
    if !result.q_history.is_empty() {
        // Each evaluated policy, then its Q-function.
        let mut table = Table::new(state_header(mdp, ""));
        for (k, (q, label)) in result.q_history.iter().zip(&labels).enumerate() {
            let mut h = vec![format!("h{k}")];
            h.extend(result.policies[k].iter().map(|&u| mdp.action_label(u)));
            table.row(h);
            let mut cells = vec![label.clone()];
            cells.extend((0..mdp.num_states()).map(|x| q_cell(q, x)));
            table.row(cells);
        }
        report.text.push_str(&table.render());
        report.text.push_str("final:\n");
    }
    report.text.push_str(&solution_table(
        mdp,
        &[("Q^h".to_string(), &result.q)],
        &result.q,
        &result.policy,
        "h",
        "V",
    ));
    report.text.push_str(&format!(
        "cost: {} function evaluations (sweeps × 4|X||U| + improvements × |X||U|); {seconds:.3} s\n",
        result.evaluations
    ));

    let json = &mut report.json;
    insert_solution(json, mdp, &result.q, &result.policy);
    json.insert("iterations".into(), json!(result.iterations));
    json.insert("evaluations".into(), json!(result.evaluations));
    json.insert("termination".into(), json!(result.termination));
    json.insert("residuals".into(), json!(result.residuals));
    json.insert("evaluation_sweeps".into(), json!(result.evaluation_sweeps));
    json.insert("policy_changes".into(), json!(result.policy_changes));
    let policies: Vec<Vec<Value>> = result
        .policies
        .iter()
        .map(|h| h.iter().map(|&u| action_json(mdp, u)).collect())
        .collect();
    json.insert("policies".into(), json!(policies));
    json.insert("seconds".into(), json!(seconds));
    if args.trace {
        let history: Vec<_> = result.q_history.iter().map(QTable::to_rows).collect();
        json.insert("q_history".into(), json!(history));
    }
    Ok(report)
}

fn policy_search(args: &SolveArgs, target: &FiniteTarget) -> Result<Report> {
    let mdp = &target.mdp;
    let defaults = PolicySearch::default();
    let solver = PolicySearch {
        accuracy: args.tolerance.unwrap_or(defaults.accuracy),
        horizon: args.horizon,
        ..defaults
    };
    let start = Instant::now();
    let mut spinner = Spinner::new("best score");
    let result = solver.solve_observed(mdp, &mut spinner)?;
    spinner.finish();
    // Q_K^h(x,u) = r̄(x,u) + γ Σ f̃ R^h_{K−1}(x'): K policy backups from 0, so that
    // Q_K^h(x, h(x)) is the K-step return the search scored.
    let q = if result.horizon == 0 {
        QTable::zeros(mdp.num_states(), mdp.num_actions())
    } else {
        PolicyEvaluation {
            method: EvaluationMethod::Iterative {
                tolerance: 0.0,
                max_sweeps: result.horizon,
            },
            ..PolicyEvaluation::default()
        }
        .solve(&FixedPolicy {
            mdp,
            policy: &result.policy,
        })?
        .q
    };
    let seconds = start.elapsed().as_secs_f64();

    let mut report = header(target, "policy-search");
    report.text.push_str(&format!(
        "policy search: {} policies scored by {}-step returns (accuracy {})\n",
        result.policies,
        result.horizon,
        number(solver.accuracy)
    ));
    report.text.push_str(&solution_table(
        mdp,
        &[(format!("Q_K (K={})", result.horizon), &q)],
        &q,
        &result.policy,
        "h",
        "R_K",
    ));
    report.text.push_str(&format!(
        "cost: {} function evaluations (3 K |U|^|X| |X|); {seconds:.3} s\n",
        result.evaluations
    ));

    let json = &mut report.json;
    insert_solution(json, mdp, &q, &result.policy);
    json.insert("returns".into(), json!(result.returns));
    json.insert("horizon".into(), json!(result.horizon));
    json.insert("iterations".into(), json!(result.policies));
    json.insert("policies_evaluated".into(), json!(result.policies));
    json.insert("evaluations".into(), json!(result.evaluations));
    json.insert("termination".into(), json!(result.termination));
    json.insert("residuals".into(), json!(Vec::<f64>::new()));
    json.insert("seconds".into(), json!(seconds));
    Ok(report)
}

fn value_iteration(args: &SolveArgs, target: &FiniteTarget, sweep: Sweep) -> Result<Report> {
    let mdp = &target.mdp;
    let defaults = ValueIteration::default();
    let solver = ValueIteration {
        tolerance: args.tolerance.unwrap_or(defaults.tolerance),
        stopping: match args.stopping {
            Some(Stopping::Span) => ValueStopping::Span,
            _ => ValueStopping::SupNorm,
        },
        max_iterations: args.max_iterations.unwrap_or(defaults.max_iterations),
        sweep,
        ..defaults
    };
    let start = Instant::now();
    let mut spinner = Spinner::new("residual");
    let result = solver.solve_observed(mdp, &mut spinner)?;
    spinner.finish();
    let seconds = start.elapsed().as_secs_f64();

    let (name, sweeps, extra) = match sweep {
        Sweep::Jacobi => ("value-iteration", "Jacobi sweeps", ""),
        Sweep::GaussSeidel => (
            "gauss-seidel",
            "Gauss–Seidel sweeps",
            " and a final in-place pass",
        ),
    };
    let stopping = match solver.stopping {
        ValueStopping::SupNorm => "sup-norm",
        ValueStopping::Span => "span",
    };
    let mut report = header(target, name);
    report.text.push_str(&format!(
        "value iteration ({sweeps}): {} after {} iterations{extra} (last {stopping} of the change of V {}, tolerance {})\n",
        result.termination,
        result.iterations,
        number(result.residuals.last().copied().unwrap_or(0.0)),
        number(solver.tolerance),
    ));
    if args.trace {
        report.text.push_str(&residual_lines(&result.residuals));
    }
    report.text.push_str(&vector_table(
        mdp,
        &policy_rows(mdp, &result.policy, &result.v, ""),
    ));
    let passes = result.iterations + usize::from(sweep == Sweep::GaussSeidel);
    report.text.push_str(&format!(
        "cost: {passes} sweeps over the {} state-action pairs; {seconds:.3} s\n",
        mdp.num_states() * mdp.num_actions()
    ));

    let json = &mut report.json;
    insert_values(json, mdp, &result.v, &result.policy);
    json.insert("iterations".into(), json!(result.iterations));
    json.insert("termination".into(), json!(result.termination));
    json.insert("residuals".into(), json!(result.residuals));
    json.insert("tolerance".into(), json!(solver.tolerance));
    json.insert("stopping".into(), json!(stopping));
    json.insert("seconds".into(), json!(seconds));
    Ok(report)
}

fn modified_policy_iteration(args: &SolveArgs, target: &FiniteTarget) -> Result<Report> {
    let mdp = &target.mdp;
    let defaults = ModifiedPolicyIteration::default();
    let tolerance = args.tolerance.unwrap_or(defaults.tolerance);
    let solver = ModifiedPolicyIteration {
        tolerance,
        evaluation_tolerance: tolerance,
        evaluation_sweeps: args.evaluation_sweeps.unwrap_or(defaults.evaluation_sweeps),
        max_iterations: args.max_iterations.unwrap_or(defaults.max_iterations),
        ..defaults
    };
    let start = Instant::now();
    let mut spinner = Spinner::new("span");
    let result = solver.solve_observed(mdp, &mut spinner)?;
    spinner.finish();
    let seconds = start.elapsed().as_secs_f64();

    let mut report = header(target, "modified-policy-iteration");
    let sweeps: Vec<String> = result
        .evaluation_sweeps
        .iter()
        .map(usize::to_string)
        .collect();
    report.text.push_str(&format!(
        "modified policy iteration (at most {} evaluation sweeps, tolerance {}): {} after {} iterations (last span {}); evaluation sweeps {}\n",
        solver.evaluation_sweeps,
        number(tolerance),
        result.termination,
        result.iterations,
        number(result.residuals.last().copied().unwrap_or(0.0)),
        sweeps.join(", "),
    ));
    if args.trace {
        report.text.push_str(&residual_lines(&result.residuals));
    }
    report.text.push_str(&vector_table(
        mdp,
        &policy_rows(mdp, &result.policy, &result.v, ""),
    ));
    let evaluation: usize = result.evaluation_sweeps.iter().sum();
    report.text.push_str(&format!(
        "cost: {} improvement sweeps over the {} state-action pairs and {evaluation} evaluation sweeps over the {} states; {seconds:.3} s\n",
        result.iterations,
        mdp.num_states() * mdp.num_actions(),
        mdp.num_states(),
    ));

    let json = &mut report.json;
    insert_values(json, mdp, &result.v, &result.policy);
    json.insert("iterations".into(), json!(result.iterations));
    json.insert("termination".into(), json!(result.termination));
    json.insert("residuals".into(), json!(result.residuals));
    json.insert("evaluation_sweeps".into(), json!(result.evaluation_sweeps));
    json.insert("tolerance".into(), json!(tolerance));
    json.insert("seconds".into(), json!(seconds));
    Ok(report)
}

fn relative_value_iteration(args: &SolveArgs, target: &FiniteTarget) -> Result<Report> {
    let mdp = &target.mdp;
    let defaults = RelativeValueIteration::default();
    let solver = RelativeValueIteration {
        tolerance: args.tolerance.unwrap_or(defaults.tolerance),
        max_iterations: args.max_iterations.unwrap_or(defaults.max_iterations),
        reference_state: args.reference_state,
        ..defaults
    };
    let start = Instant::now();
    let mut spinner = Spinner::new("span");
    let result = solver.solve_observed(mdp, &mut spinner)?;
    spinner.finish();
    let seconds = start.elapsed().as_secs_f64();
    let reference = args.reference_state.unwrap_or(mdp.num_states() - 1);

    let mut report = header(target, "relative-value-iteration");
    report.text.push_str(&format!(
        "relative value iteration (undiscounted, gamma ignored; reference state {}): {} after {} iterations (last span {}, tolerance {}); average reward {}\n",
        mdp.state_name(reference),
        result.termination,
        result.iterations,
        number(result.residuals.last().copied().unwrap_or(0.0)),
        number(solver.tolerance),
        number(result.average_reward),
    ));
    if args.trace {
        report.text.push_str(&residual_lines(&result.residuals));
    }
    report.text.push_str(&vector_table(
        mdp,
        &policy_rows(mdp, &result.policy, &result.v, ""),
    ));
    report.text.push_str(&format!(
        "cost: {} sweeps over the {} state-action pairs; {seconds:.3} s\n",
        result.iterations,
        mdp.num_states() * mdp.num_actions()
    ));

    let json = &mut report.json;
    insert_values(json, mdp, &result.v, &result.policy);
    json.insert("average_reward".into(), json!(result.average_reward));
    json.insert("reference_state".into(), json!(reference));
    json.insert("iterations".into(), json!(result.iterations));
    json.insert("termination".into(), json!(result.termination));
    json.insert("residuals".into(), json!(result.residuals));
    json.insert("tolerance".into(), json!(solver.tolerance));
    json.insert("seconds".into(), json!(seconds));
    Ok(report)
}

fn finite_horizon(args: &SolveArgs, target: &FiniteTarget) -> Result<Report> {
    let mdp = &target.mdp;
    let solver = FiniteHorizon {
        horizon: args.horizon.unwrap_or_default(),
        ..FiniteHorizon::default()
    };
    let start = Instant::now();
    let mut spinner = Spinner::new("change");
    let result = solver.solve_observed(mdp, &mut spinner)?;
    spinner.finish();
    let seconds = start.elapsed().as_secs_f64();
    let n = solver.horizon;
    // The first stage computed: 0 unless the run was stopped.
    let first = n - result.stages;

    let mut report = header(target, "finite-horizon");
    report.text.push_str(&format!(
        "finite horizon: {} after {} of {n} stages (backward induction from V{n} = 0)\n",
        result.termination, result.stages,
    ));
    let mut rows = Vec::new();
    let shown: Vec<usize> = if args.trace {
        (first..n).collect()
    } else {
        vec![first]
    };
    for stage in shown {
        if stage < n {
            rows.extend(policy_rows(
                mdp,
                &result.policy[stage],
                &result.v[stage],
                &stage.to_string(),
            ));
        }
    }
    if args.trace {
        rows.push((
            format!("V{n}"),
            result.v[n].iter().map(|&v| number(v)).collect(),
        ));
    }
    report.text.push_str(&vector_table(mdp, &rows));
    report.text.push_str(&format!(
        "cost: {} function evaluations (N |X||U| (2+|U|)); {seconds:.3} s\n",
        result.evaluations
    ));

    let json = &mut report.json;
    insert_values(json, mdp, &result.v[first], &result.policy[first]);
    json.insert("horizon".into(), json!(n));
    json.insert("stages".into(), json!(result.stages));
    json.insert("stage_values".into(), json!(result.v));
    let labels: Vec<Vec<Value>> = result
        .policy
        .iter()
        .map(|h| h.iter().map(|&u| action_json(mdp, u)).collect())
        .collect();
    json.insert("stage_policies".into(), json!(labels));
    json.insert("stage_policy_indices".into(), json!(result.policy));
    json.insert("iterations".into(), json!(result.stages));
    json.insert("evaluations".into(), json!(result.evaluations));
    json.insert("termination".into(), json!(result.termination));
    json.insert("residuals".into(), json!(result.residuals));
    json.insert("seconds".into(), json!(seconds));
    Ok(report)
}
