//! SPEC §1 and §3: the horizon formulas and exact DP on the cleaning robot, plus the
//! MDPToolbox forest example as a cross-check of the solvers against another toolbox.

use anyhow::Result;
use rlcontrol::dp::{
    EvaluationMethod, OptimisticPlanning, PolicyIteration, PolicySearch, QIteration, Termination,
};
use rlcontrol::eval::{gamma_for_settling, horizon};
use rlcontrol::mdp::FiniteMdp;
use rlcontrol::systems::{cleaning_robot, forest, stochastic_cleaning_robot};
use rlcontrol::tabular::QTable;

use super::Check;
use crate::format::{number, q_cell};

const QI: &str = "§3 Q-iteration";
const PI: &str = "§3 policy iteration";
const PS: &str = "§3 policy search";
const STOCHASTIC: &str = "§3 stochastic robot";
const OP: &str = "§3 optimistic planning";
const HORIZON: &str = "§1 horizon and gamma";
const MDPTOOLBOX: &str = "cross-check MDPToolbox";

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

fn numbers(values: &[f64]) -> String {
    values
        .iter()
        .map(|v| number(*v))
        .collect::<Vec<_>>()
        .join(" ")
}

pub fn checks() -> Result<Vec<Check>> {
    let mut checks = Vec::new();
    let robot = cleaning_robot();

    // §1: the horizon formula and the choice of gamma from a settling time.
    checks.push(Check::equal(
        HORIZON,
        "K for eps_MC = 0.01, ||rho|| = 5, gamma = 0.5",
        horizon(0.5, 0.01, 5.0)?.to_string(),
        "10",
    ));
    checks.push(Check::equal(
        HORIZON,
        "gamma for k* = 60 (15 s / 0.25 s), w = 0.05",
        format!("{:.4}", gamma_for_settling(0.05, 60)?),
        "0.9513",
    ));

    // §3 Q-iteration, every iterate.
    let qi = QIteration {
        tolerance: 0.0,
        record_iterates: true,
        ..QIteration::default()
    }
    .solve(&robot)?;
    let table = [
        "0;0 1;0 0;0 0;0 0;5 0;0",
        "0;0 1;0 0.5;0 0;2.5 0;5 0;0",
        "0;0 1;0.25 0.5;1.25 0.25;2.5 1.25;5 0;0",
        "0;0 1;0.625 0.5;1.25 0.625;2.5 1.25;5 0;0",
        "0;0 1;0.625 0.5;1.25 0.625;2.5 1.25;5 0;0",
    ];
    for (l, reference) in table.iter().enumerate() {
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
        checks.push(Check::equal(QI, name, computed, reference));
    }
    checks.push(Check::equal(
        QI,
        "iterations",
        qi.iterations.to_string(),
        "5",
    ));
    checks.push(Check::equal(QI, "cost", qi.evaluations.to_string(), "240"));
    checks.push(Check::equal(
        QI,
        "h* on states 1-4",
        robot_policy(&robot, &qi.q.greedy_policy()),
        "-1 +1 +1 +1",
    ));
    checks.push(Check::equal(
        QI,
        "V*",
        numbers(&qi.q.state_values()),
        "0 1 1.25 2.5 5 0",
    ));

    // §3 policy iteration from h0 = -1, evaluations to exact convergence.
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
    checks.push(Check::equal(
        PI,
        "evaluation sweeps",
        pi.evaluation_sweeps
            .iter()
            .map(usize::to_string)
            .collect::<Vec<_>>()
            .join(", "),
        "6, 5, 4, 5",
    ));
    checks.push(Check::equal(
        PI,
        "Q^h0",
        pi.q_history.first().map(cells).unwrap_or_default(),
        "0;0 1;0.25 0.5;0.125 0.25;0.0625 0.125;5 0;0",
    ));
    for (k, reference) in ["-1 -1 -1 +1", "-1 -1 +1 +1", "-1 +1 +1 +1"]
        .iter()
        .enumerate()
    {
        let computed = pi
            .policies
            .get(k + 1)
            .map(|h| robot_policy(&robot, h))
            .unwrap_or_else(|| "missing".into());
        checks.push(Check::equal(
            PI,
            format!("h{} on states 1-4", k + 1),
            computed,
            reference,
        ));
    }
    checks.push(Check::equal(
        PI,
        "h4 = h3 ends it",
        format!("{} after {} policies", pi.termination, pi.iterations),
        "converged after 4 policies",
    ));
    checks.push(Check::equal(PI, "cost", pi.evaluations.to_string(), "1008"));

    // §3 exhaustive policy search.
    let ps = PolicySearch::default().solve(&robot)?;
    checks.push(Check::equal(PS, "horizon K", ps.horizon.to_string(), "10"));
    checks.push(Check::equal(
        PS,
        "cost",
        ps.evaluations.to_string(),
        "11520",
    ));
    checks.push(Check::equal(
        PS,
        "best policy on states 1-4",
        robot_policy(&robot, &ps.policy),
        "-1 +1 +1 +1",
    ));

    // §3 the stochastic robot: Q-iteration and policy iteration agree.
    let stochastic = stochastic_cleaning_robot();
    let qi_s = QIteration {
        tolerance: 1e-13,
        ..QIteration::default()
    }
    .solve(&stochastic)?;
    let pi_s = PolicyIteration {
        evaluation: EvaluationMethod::Exact,
        ..PolicyIteration::default()
    }
    .solve(&stochastic)?;
    let distance = qi_s.q.max_distance(&pi_s.q);
    checks.push(Check::new(
        STOCHASTIC,
        "||Q*_QI - Q*_PI||",
        format!("{distance:.1e}"),
        "<= 1e-9".into(),
        distance <= 1e-9 && qi_s.termination == Termination::Converged,
    ));
    checks.push(Check::equal(
        STOCHASTIC,
        "h* (Q-iteration) on states 1-4",
        robot_policy(&stochastic, &qi_s.q.greedy_policy()),
        "-1 +1 +1 +1",
    ));
    checks.push(Check::equal(
        STOCHASTIC,
        "h* (policy iteration) on states 1-4",
        robot_policy(&stochastic, &pi_s.policy),
        "-1 +1 +1 +1",
    ));

    // §3 optimistic planning chooses h* in every non-terminal state.
    let planner = OptimisticPlanning {
        expansions: 10,
        hold: 1,
    };
    let actions: Vec<usize> = (0..6)
        .map(|x| planner.decide(&robot, &x).map(|d| d.action))
        .collect::<Result<_, _>>()?;
    checks.push(Check::equal(
        OP,
        "action in states 1-4, n = 10",
        robot_policy(&robot, &actions),
        "-1 +1 +1 +1",
    ));

    // MDPToolbox's documented example: PolicyIteration(forest(), 0.9).
    let forest = forest(3, 4.0, 2.0, 0.1, 0.9)?;
    let pi_f = PolicyIteration {
        evaluation: EvaluationMethod::Exact,
        ..PolicyIteration::default()
    }
    .solve(&forest)?;
    let v = pi_f.q.policy_values(&pi_f.policy);
    let expected = [26.244000000000014, 29.484000000000016, 33.484000000000016];
    let close = v.iter().zip(expected).all(|(a, b)| (a - b).abs() < 1e-9);
    checks.push(Check::new(
        MDPTOOLBOX,
        "forest() policy iteration, gamma 0.9: V",
        numbers(&v),
        "26.244 29.484 33.484".into(),
        close,
    ));
    checks.push(Check::equal(
        MDPTOOLBOX,
        "forest() policy iteration, gamma 0.9: policy",
        format!("{:?}", pi_f.policy),
        "[0, 0, 0]",
    ));
    Ok(checks)
}
