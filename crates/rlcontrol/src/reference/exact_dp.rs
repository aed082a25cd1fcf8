//! Chapters 1 and 3: the horizon and discount formulas, and exact dynamic programming on the
//! cleaning robot (γ = 0.5) — the Q-iteration table of Alg. 3.1, policy iteration (Alg. 3.3
//! with the sweeps of Alg. 3.4), exhaustive policy search, the stochastic robot (Alg. 3.2),
//! optimistic planning (Alg. 3.6) and stochastic optimistic planning — plus MDPToolbox's forest example as a cross-check of the
//! solvers against another toolbox. Every check is exact, and the section runs in well under a
//! second.

use super::{Check, Figure, Report, Source, numbers, q_cell};
use crate::dp::{
    EvaluationMethod, Lookahead, OptimisticPlanning, PolicyIteration, PolicySearch, QIteration,
    StochasticPlanning,
};
use crate::error::Result;
use crate::eval::{gamma_for_settling, horizon};
use crate::mdp::FiniteMdp;
use crate::solver::{Solver, Termination};
use crate::systems::{cleaning_robot, forest, stochastic_cleaning_robot};
use crate::tabular::QTable;

const QI: &str = "§3 Q-iteration";
const PI: &str = "§3 policy iteration";
const PS: &str = "§3 policy search";
const STOCHASTIC: &str = "§3 stochastic robot";
const OP: &str = "§3 optimistic planning";
const HORIZON: &str = "§1 horizon and gamma";
const MDPTOOLBOX: &str = "cross-check MDPToolbox";

/// The Q-iteration iterates `Q_1 … Q_5` of the cleaning robot as the notes tabulate them:
/// `Q(x,−1);Q(x,+1)` for `x = 0 … 5`.
const Q_ITERATES: [&str; 5] = [
    "0;0 1;0 0;0 0;0 0;5 0;0",
    "0;0 1;0 0.5;0 0;2.5 0;5 0;0",
    "0;0 1;0.25 0.5;1.25 0.25;2.5 1.25;5 0;0",
    "0;0 1;0.625 0.5;1.25 0.625;2.5 1.25;5 0;0",
    "0;0 1;0.625 0.5;1.25 0.625;2.5 1.25;5 0;0",
];

/// `Q(x,−1);Q(x,+1)` cells of all six states.
fn cells(q: &QTable) -> String {
    (0..q.num_states())
        .map(|x| q_cell(q, x))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Actions of states 1–4 as `−1`/`+1`.
fn robot_policy(mdp: &FiniteMdp, policy: &[usize]) -> String {
    policy[1..5]
        .iter()
        .map(|&u| mdp.action_label(u))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The checks of chapters 1 and 3 (and the notes' Tables 3.1 and 3.2 when figures are
/// wanted), pushed into `report` one by one.
pub fn checks(report: &mut Report<'_>) -> Result<()> {
    if report.wants_figures() {
        super::notes_figures::introduction_figures(report)?;
    }
    horizon_checks(report)?;
    q_iteration_checks(report)?;
    policy_iteration_checks(report)?;
    if report.wants_figures() {
        super::notes_figures::policy_evaluation_figures(report)?;
    }
    policy_search_checks(report)?;
    stochastic_checks(report)?;
    planning_checks(report)?;
    mdptoolbox_checks(report)
}

/// The cells of states 0–5 as table cells.
fn cell_row(q: &QTable) -> Vec<String> {
    (0..q.num_states()).map(|x| q_cell(q, x)).collect()
}

/// `yes` or `NO`: whether a regenerated row equals the notes'.
fn agrees(same: bool) -> String {
    if same { "yes" } else { "NO" }.to_string()
}

/// Chapter 1: the horizon formula and the choice of γ from a settling time.
fn horizon_checks(report: &mut Report<'_>) -> Result<()> {
    report.push(Check::equal(
        HORIZON,
        Source::notes("Ex. 3.3, Eq. (3.11)"),
        "K for eps_MC = 0.01, ||rho|| = 5, gamma = 0.5",
        horizon(0.5, 0.01, 5.0)?.to_string(),
        "10",
    ));
    report.push(Check::equal(
        HORIZON,
        Source::notes("Ex. 2.2"),
        "gamma for k* = 60 (15 s / 0.25 s), w = 0.05",
        format!("{:.4}", gamma_for_settling(0.05, 60)?),
        "0.9513",
    ));
    Ok(())
}

/// Alg. 3.1 on the cleaning robot: every iterate of the notes' table, the iterations, the cost,
/// `h*` and `V*`.
fn q_iteration_checks(report: &mut Report<'_>) -> Result<()> {
    let robot = cleaning_robot();
    let qi = QIteration {
        tolerance: 0.0,
        record_iterates: true,
        ..QIteration::default()
    }
    .solve(&robot)?;
    for (l, literature) in Q_ITERATES.iter().enumerate() {
        let computed = qi
            .iterates
            .get(l)
            .map(cells)
            .unwrap_or_else(|| "missing".into());
        let name = if l == 4 {
            "Q5 = Q4 = Q*".to_string()
        } else {
            format!("Q{}", l + 1)
        };
        report.push(Check::equal(
            QI,
            Source::notes("Ex. 3.1, Table 3.1"),
            name,
            computed,
            *literature,
        ));
    }
    report.push(Check::equal(
        QI,
        Source::notes("Ex. 3.1, Table 3.1"),
        "iterations",
        qi.iterations.to_string(),
        "5",
    ));
    report.push(Check::equal(
        QI,
        Source::notes("Ex. 3.1, Table 3.1"),
        "cost",
        qi.evaluations.to_string(),
        "240",
    ));
    report.push(Check::equal(
        QI,
        Source::notes("Ex. 3.1, Table 3.1"),
        "h* on states 1-4",
        robot_policy(&robot, &qi.q.greedy_policy()),
        "-1 +1 +1 +1",
    ));
    report.push(Check::equal(
        QI,
        Source::notes("Ex. 3.1, Table 3.1"),
        "V*",
        numbers(&qi.q.state_values()),
        "0 1 1.25 2.5 5 0",
    ));
    let mut rows: Vec<Vec<String>> = qi
        .iterates
        .iter()
        .zip(Q_ITERATES.iter().chain(std::iter::repeat(&"")))
        .enumerate()
        .map(|(l, (q, notes))| {
            let mut row = vec![format!("Q{}", l + 1)];
            row.extend(cell_row(q));
            row.push(agrees(cells(q) == *notes));
            row
        })
        .collect();
    let mut last = vec!["h*".to_string()];
    last.extend(
        qi.q.greedy_policy()
            .iter()
            .enumerate()
            .map(|(x, &u)| match x {
                0 | 5 => "any".to_string(),
                _ => robot.action_label(u),
            }),
    );
    last.push(agrees(
        robot_policy(&robot, &qi.q.greedy_policy()) == "-1 +1 +1 +1",
    ));
    rows.push(last);
    report.figure(Figure::table(
        "table-3-1-q-iteration",
        "Table 3.1: Q-iteration on the cleaning robot",
        format!(
            "Each cell is Q(x,-1); Q(x,+1), gamma = 0.5, Q0 = 0. The notes: Q5 = Q4 = Q* after 5 \
             iterations, cost L|X||U|(2+|U|) = 240, h* = (-1, +1, +1, +1) on states 1-4. \
             Regenerated: {} iterations, cost {}.",
            qi.iterations, qi.evaluations
        ),
        &[
            "",
            "x=0",
            "x=1",
            "x=2",
            "x=3",
            "x=4",
            "x=5",
            "as in the notes",
        ],
        rows,
    ));
    Ok(())
}

/// Alg. 3.3 from `h_0 ≡ −1`, each evaluation (Alg. 3.4) swept to exact convergence.
fn policy_iteration_checks(report: &mut Report<'_>) -> Result<()> {
    let robot = cleaning_robot();
    let pi = PolicyIteration {
        evaluation: EvaluationMethod::Iterative {
            tolerance: 0.0,
            max_sweeps: 1000,
        },
        initial_policy: Some(vec![0; 6]),
        record_q: true,
        ..PolicyIteration::default()
    }
    .solve(&robot)?;
    report.push(Check::equal(
        PI,
        Source::notes("Ex. 3.2, Table 3.2"),
        "evaluation sweeps",
        pi.evaluation_sweeps
            .iter()
            .map(usize::to_string)
            .collect::<Vec<_>>()
            .join(", "),
        "6, 5, 4, 5",
    ));
    report.push(Check::equal(
        PI,
        Source::notes("Ex. 3.2, Table 3.2"),
        "Q^h0",
        pi.q_history.first().map(cells).unwrap_or_default(),
        "0;0 1;0.25 0.5;0.125 0.25;0.0625 0.125;5 0;0",
    ));
    for (k, literature) in ["-1 -1 -1 +1", "-1 -1 +1 +1", "-1 +1 +1 +1"]
        .iter()
        .enumerate()
    {
        let computed = pi
            .policies
            .get(k + 1)
            .map(|h| robot_policy(&robot, h))
            .unwrap_or_else(|| "missing".into());
        report.push(Check::equal(
            PI,
            Source::notes("Ex. 3.2, Table 3.2"),
            format!("h{} on states 1-4", k + 1),
            computed,
            *literature,
        ));
    }
    report.push(Check::equal(
        PI,
        Source::notes("Ex. 3.2, Table 3.2"),
        "h4 = h3 ends it",
        format!("{} after {} policies", pi.termination, pi.iterations),
        "converged after 4 policies",
    ));
    report.push(Check::equal(
        PI,
        Source::notes("Ex. 3.2, Table 3.2"),
        "cost",
        pi.evaluations.to_string(),
        "1008",
    ));
    let notes_policies = ["-1 -1 -1 -1", "-1 -1 -1 +1", "-1 -1 +1 +1", "-1 +1 +1 +1"];
    let rows: Vec<Vec<String>> = pi
        .policies
        .iter()
        .zip(&pi.q_history)
        .enumerate()
        .map(|(k, (h, q))| {
            let policy = robot_policy(&robot, h);
            let sweeps = pi
                .evaluation_sweeps
                .get(k)
                .map_or("-".to_string(), usize::to_string);
            let notes = notes_policies.get(k).copied().unwrap_or("-1 +1 +1 +1");
            let mut row = vec![format!("h{k}"), policy.clone(), sweeps];
            row.extend(cell_row(q));
            row.push(agrees(policy == notes));
            row
        })
        .collect();
    report.figure(Figure::table(
        "table-3-2-policy-iteration",
        "Table 3.2: policy iteration on the cleaning robot",
        format!(
            "From h0 = -1 everywhere, each evaluation swept to exact convergence; the Q cells are \
             Q^h(x,-1); Q^h(x,+1). The notes: evaluations of 6, 5, 4 and 5 sweeps, h3 = h* and \
             h4 = h3 ends it, cost 1008. Regenerated: {} policies, cost {}.",
            pi.iterations, pi.evaluations
        ),
        &[
            "policy",
            "h on 1-4",
            "sweeps",
            "x=0",
            "x=1",
            "x=2",
            "x=3",
            "x=4",
            "x=5",
            "as in the notes",
        ],
        rows,
    ));
    Ok(())
}

/// Exhaustive policy search with the horizon of chapter 1.
fn policy_search_checks(report: &mut Report<'_>) -> Result<()> {
    let robot = cleaning_robot();
    let ps = PolicySearch::default().solve(&robot)?;
    report.push(Check::equal(
        PS,
        Source::notes("Ex. 3.3, Eq. (3.11)"),
        "horizon K",
        ps.horizon.to_string(),
        "10",
    ));
    report.push(Check::equal(
        PS,
        Source::notes("Ex. 3.3, Eq. (3.11)"),
        "cost",
        ps.evaluations.to_string(),
        "11520",
    ));
    report.push(Check::equal(
        PS,
        Source::notes("Ex. 3.3, Eq. (3.11)"),
        "best policy on states 1-4",
        robot_policy(&robot, &ps.policy),
        "-1 +1 +1 +1",
    ));
    Ok(())
}

/// The stochastic robot: Q-iteration (Alg. 3.2) and policy iteration with exact evaluation
/// agree.
fn stochastic_checks(report: &mut Report<'_>) -> Result<()> {
    let stochastic = stochastic_cleaning_robot();
    let qi = QIteration {
        tolerance: 1e-13,
        ..QIteration::default()
    }
    .solve(&stochastic)?;
    let pi = PolicyIteration {
        evaluation: EvaluationMethod::Exact,
        ..PolicyIteration::default()
    }
    .solve(&stochastic)?;
    let distance = qi.q.max_distance(&pi.q);
    report.push(Check::new(
        STOCHASTIC,
        Source::Toolbox,
        "||Q*_QI - Q*_PI||",
        format!("{distance:.1e}"),
        "<= 1e-9",
        distance <= 1e-9 && qi.termination == Termination::Converged,
    ));
    report.push(Check::equal(
        STOCHASTIC,
        Source::Toolbox,
        "h* (Q-iteration) on states 1-4",
        robot_policy(&stochastic, &qi.q.greedy_policy()),
        "-1 +1 +1 +1",
    ));
    report.push(Check::equal(
        STOCHASTIC,
        Source::Toolbox,
        "h* (policy iteration) on states 1-4",
        robot_policy(&stochastic, &pi.policy),
        "-1 +1 +1 +1",
    ));
    Ok(())
}

/// Alg. 3.6 chooses `h*` in every non-terminal state.
fn planning_checks(report: &mut Report<'_>) -> Result<()> {
    let robot = cleaning_robot();
    let planner = OptimisticPlanning {
        expansions: 10,
        hold: 1,
    };
    let actions: Vec<usize> = (0..6)
        .map(|x| planner.decide(&robot, &x).map(|d| d.action))
        .collect::<Result<_>>()?;
    report.push(Check::equal(
        OP,
        Source::Toolbox,
        "action in states 1-4, n = 10",
        robot_policy(&robot, &actions),
        "-1 +1 +1 +1",
    ));
    // Stochastic optimistic planning on the stochastic robot: its decisions are h*, the
    // policy of Q-iteration (checked above), from 5 expansions closed-loop, 4 open-loop.
    let stochastic = stochastic_cleaning_robot();
    for (lookahead, expansions, name) in [
        (Lookahead::ClosedLoop, 5, "closed loop (OP-MDP)"),
        (Lookahead::OpenLoop, 4, "open loop"),
    ] {
        let planner = StochasticPlanning {
            expansions,
            lookahead,
            seed: 0,
        };
        let actions: Vec<usize> = (0..6)
            .map(|x| planner.decide(&stochastic, x).map(|d| d.action))
            .collect::<Result<_>>()?;
        report.push(Check::equal(
            OP,
            Source::Toolbox,
            format!("stochastic robot, {name}, n = {expansions}: action in states 1-4 (h*)"),
            robot_policy(&stochastic, &actions),
            "-1 +1 +1 +1",
        ));
    }
    Ok(())
}

/// MDPToolbox's documented example: `PolicyIteration(forest(), 0.9)`.
fn mdptoolbox_checks(report: &mut Report<'_>) -> Result<()> {
    let forest = forest(3, 4.0, 2.0, 0.1, 0.9)?;
    let pi = PolicyIteration {
        evaluation: EvaluationMethod::Exact,
        ..PolicyIteration::default()
    }
    .solve(&forest)?;
    let v = pi.q.policy_values(&pi.policy);
    let expected = [26.244000000000014, 29.484000000000016, 33.484000000000016];
    let close = v.iter().zip(expected).all(|(a, b)| (a - b).abs() < 1e-9);
    report.push(Check::new(
        MDPTOOLBOX,
        Source::Software { name: "MDPToolbox" },
        "forest() policy iteration, gamma 0.9: V",
        numbers(&v),
        "26.244 29.484 33.484",
        close,
    ));
    report.push(Check::equal(
        MDPTOOLBOX,
        Source::Software { name: "MDPToolbox" },
        "forest() policy iteration, gamma 0.9: policy",
        format!("{:?}", pi.policy),
        "[0, 0, 0]",
    ));
    Ok(())
}
