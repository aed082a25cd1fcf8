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
    let mut report = header(target, name, args.json);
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

    report.insert_values(mdp, &result.v, &result.policy);
    report
        .json
        .insert("iterations".into(), json!(result.iterations));
    report
        .json
        .insert("termination".into(), json!(result.termination));
    report
        .json
        .insert("residuals".into(), json!(result.residuals));
    report
        .json
        .insert("tolerance".into(), json!(solver.tolerance));
    report.json.insert("stopping".into(), json!(stopping));
    report.json.insert("seconds".into(), json!(seconds));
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
    let start = Instant::now();
    let mut spinner = Spinner::new("span");
    let result = solver.solve_observed(mdp, &mut spinner)?;
    spinner.finish();
    let seconds = start.elapsed().as_secs_f64();

    let mut report = header(target, "modified-policy-iteration", args.json);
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

    report.insert_values(mdp, &result.v, &result.policy);
    report
        .json
        .insert("iterations".into(), json!(result.iterations));
    report
        .json
        .insert("termination".into(), json!(result.termination));
    report
        .json
        .insert("residuals".into(), json!(result.residuals));
    report
        .json
        .insert("evaluation_sweeps".into(), json!(result.evaluation_sweeps));
    report.json.insert("tolerance".into(), json!(tolerance));
    report.json.insert("seconds".into(), json!(seconds));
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
    let start = Instant::now();
    let mut spinner = Spinner::new("span");
    let result = solver.solve_observed(mdp, &mut spinner)?;
    spinner.finish();
    let seconds = start.elapsed().as_secs_f64();
    let reference = args.reference_state.unwrap_or(mdp.num_states() - 1);

    let mut report = header(target, "relative-value-iteration", args.json);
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

    report.insert_values(mdp, &result.v, &result.policy);
    report
        .json
        .insert("average_reward".into(), json!(result.average_reward));
    report
        .json
        .insert("reference_state".into(), json!(reference));
    report
        .json
        .insert("iterations".into(), json!(result.iterations));
    report
        .json
        .insert("termination".into(), json!(result.termination));
    report
        .json
        .insert("residuals".into(), json!(result.residuals));
    report
        .json
        .insert("tolerance".into(), json!(solver.tolerance));
    report.json.insert("seconds".into(), json!(seconds));
    Ok(report)
}

pub(super) fn finite_horizon(args: &SolveArgs, target: &FiniteTarget) -> Result<Report> {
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
    report.text.push_str(&format!(
        "cost: {} function evaluations (N |X||U| (2+|U|)); {seconds:.3} s\n",
        result.evaluations
    ));

    report.insert_values(mdp, &result.v[first], &result.policy[first]);
    report.json.insert("horizon".into(), json!(n));
    report.json.insert("stages".into(), json!(result.stages));
    report.insert_large("stage_values", || json!(result.v));
    report.insert_large("stage_policies", || {
        let labels: Vec<Vec<Value>> = result
            .policy
            .iter()
            .map(|h| h.iter().map(|&u| action_json(mdp, u)).collect())
            .collect();
        json!(labels)
    });
    report.insert_large("stage_policy_indices", || json!(result.policy));
    report
        .json
        .insert("iterations".into(), json!(result.stages));
    report
        .json
        .insert("evaluations".into(), json!(result.evaluations));
    report
        .json
        .insert("termination".into(), json!(result.termination));
    report
        .json
        .insert("residuals".into(), json!(result.residuals));
    report.json.insert("seconds".into(), json!(seconds));
    Ok(report)
}
