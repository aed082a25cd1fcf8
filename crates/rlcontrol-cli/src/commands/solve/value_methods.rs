//! `solve` with the value-based methods: value iteration (Jacobi, Gauss–Seidel), modified
//! policy iteration, relative value iteration, finite horizon.

use super::*;

pub(super) fn value_iteration(
    args: &SolveArgs,
    target: &FiniteTarget,
    sweep: Sweep,
) -> Result<Report> {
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
    let (result, seconds) = solve_timed(&solver, mdp, "residual")?;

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
    let mut report = header(target, name, args.json);
    report.text.push_str(&format!(
        "value iteration ({sweeps}): {} after {} iterations{extra} (last {stopping} of the change of V {}, tolerance {})\n",
        result.termination,
        result.iterations,
        number(last_residual(&result.residuals)),
        number(solver.tolerance),
    ));
    report.text.push_str(&value_solution_text(
        mdp,
        args.trace,
        &result.residuals,
        &result.policy,
        &result.v,
    ));
    let passes = result.iterations + usize::from(sweep == Sweep::GaussSeidel);
    report.push_cost(
        format!(
            "{passes} sweeps over the {} state-action pairs",
            mdp.num_states() * mdp.num_actions()
        ),
        seconds,
    );

    report.insert_values(mdp, &result.v, &result.policy);
    report.insert_run(
        result.iterations,
        None,
        result.termination,
        &result.residuals,
    );
    report.insert_fields([
        ("tolerance", json!(solver.tolerance)),
        ("stopping", json!(stopping)),
        ("seconds", json!(seconds)),
    ]);
    Ok(report)
}

pub(super) fn modified_policy_iteration(args: &SolveArgs, target: &FiniteTarget) -> Result<Report> {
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
    let (result, seconds) = solve_timed(&solver, mdp, "span")?;

    let mut report = header(target, "modified-policy-iteration", args.json);
    report.text.push_str(&format!(
        "modified policy iteration (at most {} evaluation sweeps, tolerance {}): {} after {} iterations (last span {}); evaluation sweeps {}\n",
        solver.evaluation_sweeps,
        number(tolerance),
        result.termination,
        result.iterations,
        number(last_residual(&result.residuals)),
        joined_counts(&result.evaluation_sweeps),
    ));
    report.text.push_str(&value_solution_text(
        mdp,
        args.trace,
        &result.residuals,
        &result.policy,
        &result.v,
    ));
    let evaluation: usize = result.evaluation_sweeps.iter().sum();
    report.push_cost(
        format!(
            "{} improvement sweeps over the {} state-action pairs and {evaluation} evaluation sweeps over the {} states",
            result.iterations,
            mdp.num_states() * mdp.num_actions(),
            mdp.num_states(),
        ),
        seconds,
    );

    report.insert_values(mdp, &result.v, &result.policy);
    report.insert_run(
        result.iterations,
        None,
        result.termination,
        &result.residuals,
    );
    report.insert_fields([
        ("evaluation_sweeps", json!(result.evaluation_sweeps)),
        ("tolerance", json!(tolerance)),
        ("seconds", json!(seconds)),
    ]);
    Ok(report)
}

pub(super) fn relative_value_iteration(args: &SolveArgs, target: &FiniteTarget) -> Result<Report> {
    let mdp = &target.mdp;
    let defaults = RelativeValueIteration::default();
    let solver = RelativeValueIteration {
        tolerance: args.tolerance.unwrap_or(defaults.tolerance),
        max_iterations: args.max_iterations.unwrap_or(defaults.max_iterations),
        reference_state: args.reference_state,
        ..defaults
    };
    let (result, seconds) = solve_timed(&solver, mdp, "span")?;
    let reference = args.reference_state.unwrap_or(mdp.num_states() - 1);

    let mut report = header(target, "relative-value-iteration", args.json);
    report.text.push_str(&format!(
        "relative value iteration (undiscounted, gamma ignored; reference state {}): {} after {} iterations (last span {}, tolerance {}); average reward {}\n",
        mdp.state_name(reference),
        result.termination,
        result.iterations,
        number(last_residual(&result.residuals)),
        number(solver.tolerance),
        number(result.average_reward),
    ));
    report.text.push_str(&value_solution_text(
        mdp,
        args.trace,
        &result.residuals,
        &result.policy,
        &result.v,
    ));
    report.push_cost(
        format!(
            "{} sweeps over the {} state-action pairs",
            result.iterations,
            mdp.num_states() * mdp.num_actions()
        ),
        seconds,
    );

    report.insert_values(mdp, &result.v, &result.policy);
    report.insert_fields([
        ("average_reward", json!(result.average_reward)),
        ("reference_state", json!(reference)),
    ]);
    report.insert_run(
        result.iterations,
        None,
        result.termination,
        &result.residuals,
    );
    report.insert_fields([
        ("tolerance", json!(solver.tolerance)),
        ("seconds", json!(seconds)),
    ]);
    Ok(report)
}

pub(super) fn finite_horizon(args: &SolveArgs, target: &FiniteTarget) -> Result<Report> {
    let mdp = &target.mdp;
    let solver = FiniteHorizon {
        horizon: args.horizon.unwrap_or_default(),
        ..FiniteHorizon::default()
    };
    let (result, seconds) = solve_timed(&solver, mdp, "change")?;
    let n = solver.horizon;
    // The first stage computed: 0 unless the run was stopped.
    let first = n - result.stages;

    let mut report = header(target, "finite-horizon", args.json);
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
    report.push_cost(
        format!(
            "{} function evaluations (N |X||U| (2+|U|))",
            result.evaluations
        ),
        seconds,
    );

    report.insert_values(mdp, &result.v[first], &result.policy[first]);
    report.insert_fields([("horizon", json!(n)), ("stages", json!(result.stages))]);
    report.insert_large("stage_values", || json!(result.v));
    report.insert_large("stage_policies", || policies_json(mdp, &result.policy));
    report.insert_large("stage_policy_indices", || json!(result.policy));
    report.insert_run(
        result.stages,
        Some(result.evaluations),
        result.termination,
        &result.residuals,
    );
    report.insert_fields([("seconds", json!(seconds))]);
    Ok(report)
}
