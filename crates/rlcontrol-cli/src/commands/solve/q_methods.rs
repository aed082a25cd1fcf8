//! `solve` with the Q-based methods: Q-iteration, policy iteration, policy search.

use super::*;

pub(super) fn q_iteration(args: &SolveArgs, target: &FiniteTarget) -> Result<Report> {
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

    let mut report = header(target, "q-iteration", args.json);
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

    report.insert_solution(mdp, &result.q, &policy);
    report
        .json
        .insert("iterations".into(), json!(result.iterations));
    report
        .json
        .insert("evaluations".into(), json!(result.evaluations));
    report
        .json
        .insert("termination".into(), json!(result.termination));
    report
        .json
        .insert("residuals".into(), json!(result.residuals));
    report
        .json
        .insert("error_bound".into(), json!(result.error_bound));
    report
        .json
        .insert("tolerance".into(), json!(solver.tolerance));
    report.json.insert("seconds".into(), json!(seconds));
    if args.trace {
        report.insert_large("iterates", || {
            json!(
                result
                    .iterates
                    .iter()
                    .map(QTable::to_rows)
                    .collect::<Vec<_>>()
            )
        });
    }
    Ok(report)
}

pub(super) fn initial_policy(args: &SolveArgs, mdp: &FiniteMdp) -> Option<Vec<usize>> {
    args.initial_policy.as_ref().map(|p| {
        if p.len() == 1 {
            vec![p[0]; mdp.num_states()]
        } else {
            p.clone()
        }
    })
}

pub(super) fn policy_iteration(args: &SolveArgs, target: &FiniteTarget) -> Result<Report> {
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

    let mut report = header(target, "policy-iteration", args.json);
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

    report.insert_solution(mdp, &result.q, &result.policy);
    report
        .json
        .insert("iterations".into(), json!(result.iterations));
    report
        .json
        .insert("evaluations".into(), json!(result.evaluations));
    report
        .json
        .insert("termination".into(), json!(result.termination));
    report
        .json
        .insert("residuals".into(), json!(result.residuals));
    report
        .json
        .insert("evaluation_sweeps".into(), json!(result.evaluation_sweeps));
    report
        .json
        .insert("policy_changes".into(), json!(result.policy_changes));
    report.insert_large("policies", || {
        let policies: Vec<Vec<Value>> = result
            .policies
            .iter()
            .map(|h| h.iter().map(|&u| action_json(mdp, u)).collect())
            .collect();
        json!(policies)
    });
    report.json.insert("seconds".into(), json!(seconds));
    if args.trace {
        report.insert_large("q_history", || {
            json!(
                result
                    .q_history
                    .iter()
                    .map(QTable::to_rows)
                    .collect::<Vec<_>>()
            )
        });
    }
    Ok(report)
}

pub(super) fn policy_search(args: &SolveArgs, target: &FiniteTarget) -> Result<Report> {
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
    // Q_K^h(x,u) = r̄(x,u) + γ Σ f̃ R^h_{K−1}(x'): Q_K^h(x, h(x)) is the K-step return the
    // search scored.
    let q = &result.q;
    let seconds = start.elapsed().as_secs_f64();

    let mut report = header(target, "policy-search", args.json);
    report.text.push_str(&format!(
        "policy search: {} policies scored by {}-step returns (accuracy {})\n",
        result.policies,
        result.horizon,
        number(solver.accuracy)
    ));
    report.text.push_str(&solution_table(
        mdp,
        &[(format!("Q_K (K={})", result.horizon), q)],
        q,
        &result.policy,
        "h",
        "R_K",
    ));
    report.text.push_str(&format!(
        "cost: {} function evaluations (3 K |U|^|X| |X|); {seconds:.3} s\n",
        result.evaluations
    ));

    report.insert_solution(mdp, q, &result.policy);
    report.insert_large("returns", || json!(result.returns));
    report.json.insert("horizon".into(), json!(result.horizon));
    report
        .json
        .insert("iterations".into(), json!(result.policies));
    report
        .json
        .insert("policies_evaluated".into(), json!(result.policies));
    report
        .json
        .insert("evaluations".into(), json!(result.evaluations));
    report
        .json
        .insert("termination".into(), json!(result.termination));
    report
        .json
        .insert("residuals".into(), json!(Vec::<f64>::new()));
    report.json.insert("seconds".into(), json!(seconds));
    Ok(report)
}
