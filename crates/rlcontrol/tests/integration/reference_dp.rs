//! SPEC §3's reference results on the cleaning robot (γ = 0.5), reproduced exactly.

use rlcontrol::dp::{
    ClosedLoop, EvaluationMethod, FixedPolicy, OptimisticPlanning, PolicyEvaluation,
    PolicyIteration, PolicySearch, QIteration,
};
use rlcontrol::solver::{Solver, Termination};
use rlcontrol::systems::{cleaning_robot, stochastic_cleaning_robot};
use rlcontrol::tabular::QTable;

/// `Q(x,−1); Q(x,+1)` for x = 0..5, as printed in the literature.
fn table(rows: [[f64; 2]; 6]) -> QTable {
    QTable::from_rows(&rows)
}

const LEFT: usize = 0;
const RIGHT: usize = 1;

#[test]
fn q_iteration_iterates_match_the_table() {
    let expected = [
        table([
            [0.0, 0.0],
            [1.0, 0.0],
            [0.0, 0.0],
            [0.0, 0.0],
            [0.0, 5.0],
            [0.0, 0.0],
        ]),
        table([
            [0.0, 0.0],
            [1.0, 0.0],
            [0.5, 0.0],
            [0.0, 2.5],
            [0.0, 5.0],
            [0.0, 0.0],
        ]),
        table([
            [0.0, 0.0],
            [1.0, 0.25],
            [0.5, 1.25],
            [0.25, 2.5],
            [1.25, 5.0],
            [0.0, 0.0],
        ]),
        table([
            [0.0, 0.0],
            [1.0, 0.625],
            [0.5, 1.25],
            [0.625, 2.5],
            [1.25, 5.0],
            [0.0, 0.0],
        ]),
        table([
            [0.0, 0.0],
            [1.0, 0.625],
            [0.5, 1.25],
            [0.625, 2.5],
            [1.25, 5.0],
            [0.0, 0.0],
        ]),
    ];
    let solver = QIteration {
        tolerance: 0.0,
        record_iterates: true,
        ..QIteration::default()
    };
    let result = solver.solve(&cleaning_robot()).unwrap();
    assert_eq!(result.iterations, 5);
    assert_eq!(result.evaluations, 240);
    assert_eq!(result.termination, Termination::Converged);
    assert_eq!(result.iterates, expected);
    assert_eq!(result.residuals, vec![5.0, 2.5, 1.25, 0.375, 0.0]);
    assert_eq!(result.q.state_values(), vec![0.0, 1.0, 1.25, 2.5, 5.0, 0.0]);
    assert_eq!(
        &result.q.greedy_policy()[1..5],
        &[LEFT, RIGHT, RIGHT, RIGHT]
    );
    // h* is arbitrary ("any") exactly in the terminal states.
    let tied: Vec<bool> = (0..6).map(|x| result.q.all_tied(x)).collect();
    assert_eq!(tied, vec![true, false, false, false, false, true]);
}

#[test]
fn q_iteration_with_the_default_tolerance_also_takes_five_iterations() {
    let result = QIteration::default().solve(&cleaning_robot()).unwrap();
    assert_eq!((result.iterations, result.evaluations), (5, 240));
}

#[test]
fn policy_iteration_sequence_matches_the_notes() {
    let solver = PolicyIteration {
        evaluation: EvaluationMethod::Iterative {
            tolerance: 0.0,
            max_sweeps: 1000,
        },
        initial_policy: Some(vec![LEFT; 6]),
        record_q: true,
        ..PolicyIteration::default()
    };
    let result = solver.solve(&cleaning_robot()).unwrap();
    assert_eq!(result.evaluation_sweeps, vec![6, 5, 4, 5]);
    assert_eq!(result.evaluations, 1008);
    assert_eq!(result.iterations, 4);
    assert_eq!(result.termination, Termination::Converged);
    let on_states_1_to_4: Vec<&[usize]> = result.policies.iter().map(|h| &h[1..5]).collect();
    assert_eq!(
        on_states_1_to_4,
        vec![
            &[LEFT, LEFT, LEFT, LEFT][..],
            &[LEFT, LEFT, LEFT, RIGHT],
            &[LEFT, LEFT, RIGHT, RIGHT],
            &[LEFT, RIGHT, RIGHT, RIGHT],
        ]
    );
    assert_eq!(&result.policy[1..5], &[LEFT, RIGHT, RIGHT, RIGHT]);
    assert_eq!(
        result.q_history[0],
        table([
            [0.0, 0.0],
            [1.0, 0.25],
            [0.5, 0.125],
            [0.25, 0.0625],
            [0.125, 5.0],
            [0.0, 0.0]
        ])
    );
    let q_star = QIteration::default().solve(&cleaning_robot()).unwrap().q;
    assert_eq!(result.q, q_star);
}

#[test]
fn exact_policy_evaluation_gives_q_of_always_left() {
    let exact = PolicyEvaluation {
        method: EvaluationMethod::Exact,
        ..PolicyEvaluation::default()
    };
    let q = exact
        .solve(&FixedPolicy {
            mdp: &cleaning_robot(),
            policy: &[LEFT; 6],
        })
        .unwrap()
        .q;
    let expected = table([
        [0.0, 0.0],
        [1.0, 0.25],
        [0.5, 0.125],
        [0.25, 0.0625],
        [0.125, 5.0],
        [0.0, 0.0],
    ]);
    assert!(q.max_distance(&expected) < 1e-14, "{q:?}");
}

#[test]
fn policy_search_horizon_and_cost() {
    let result = PolicySearch::default().solve(&cleaning_robot()).unwrap();
    assert_eq!(result.horizon, 10);
    assert_eq!(result.policies, 64);
    assert_eq!(result.evaluations, 11520);
    assert_eq!(&result.policy[1..5], &[LEFT, RIGHT, RIGHT, RIGHT]);
    let v_star = [0.0, 1.0, 1.25, 2.5, 5.0, 0.0];
    for (r, v) in result.returns.iter().zip(v_star) {
        assert!((r - v).abs() <= 0.01, "K-step return {r} vs V* {v}");
    }
}

/// The Bellman equations of the stochastic robot written out by hand for
/// h = (−1, +1, +1, +1) on states 1–4 (0.8 intended, 0.15 stay, 0.05 reverse; reaching 5 earns
/// 5 and reaching 0 earns 1; V(0) = V(5) = 0).
fn hand_q(v: &[f64; 6], x: usize, u: usize) -> f64 {
    let (intended, reverse) = if u == RIGHT {
        (x + 1, x - 1)
    } else {
        (x - 1, x + 1)
    };
    let reward = |next: usize| match next {
        5 => 5.0,
        0 => 1.0,
        _ => 0.0,
    };
    let gamma = 0.5;
    0.8 * (reward(intended) + gamma * v[intended])
        + 0.15 * gamma * v[x]
        + (1.0 - 0.8 - 0.15) * (reward(reverse) + gamma * v[reverse])
}

#[test]
fn stochastic_robot_q_iteration_and_policy_iteration_agree() {
    let robot = stochastic_cleaning_robot();
    let qi = QIteration {
        tolerance: 1e-13,
        ..QIteration::default()
    }
    .solve(&robot)
    .unwrap();
    let pi = PolicyIteration {
        evaluation: EvaluationMethod::Exact,
        ..PolicyIteration::default()
    }
    .solve(&robot)
    .unwrap();
    assert_eq!(qi.termination, Termination::Converged);
    assert!(
        qi.q.max_distance(&pi.q) <= 1e-9,
        "{}",
        qi.q.max_distance(&pi.q)
    );
    assert_eq!(&qi.q.greedy_policy()[1..5], &[LEFT, RIGHT, RIGHT, RIGHT]);
    assert_eq!(&pi.policy[1..5], &[LEFT, RIGHT, RIGHT, RIGHT]);

    // Hand check: V* satisfies the Bellman equations of h = (−1, +1, +1, +1) and no other
    // action does better in any state.
    let v = qi.q.state_values();
    let v: [f64; 6] = v.try_into().unwrap();
    assert_eq!((v[0], v[5]), (0.0, 0.0));
    for (x, h) in [(1, LEFT), (2, RIGHT), (3, RIGHT), (4, RIGHT)] {
        assert!((hand_q(&v, x, h) - v[x]).abs() < 1e-12, "state {x}");
        assert!(
            hand_q(&v, x, 1 - h) < v[x] - 0.1,
            "state {x}: the other action is not worse"
        );
        for u in [LEFT, RIGHT] {
            assert!((hand_q(&v, x, u) - qi.q.get(x, u)).abs() < 1e-12);
        }
    }
}

#[test]
fn optimistic_planning_picks_h_star_in_every_state() {
    let robot = cleaning_robot();
    let h_star = [LEFT, RIGHT, RIGHT, RIGHT];
    for expansions in [6, 10, 20, 50] {
        let planner = OptimisticPlanning {
            expansions,
            hold: 1,
        };
        for (x, &h) in (1..5).zip(&h_star) {
            let decision = planner.decide(&robot, &x).unwrap();
            assert_eq!(
                decision.action, h,
                "n = {expansions}, state {x}: {decision:?}"
            );
        }
    }
}

#[test]
fn optimistic_planning_lower_bounds_approach_q_star() {
    // With rewards rescaled by 1/5, V-values are lower bounds of Q*/5 that become exact once
    // the optimal paths are in the tree.
    let robot = cleaning_robot();
    let q_star = QIteration::default().solve(&robot).unwrap().q;
    let decision = OptimisticPlanning {
        expansions: 50,
        hold: 1,
    }
    .decide(&robot, &2)
    .unwrap();
    for u in [LEFT, RIGHT] {
        assert!(decision.values[u] <= q_star.get(2, u) / 5.0 + 1e-15);
        assert!((decision.values[u] - q_star.get(2, u) / 5.0).abs() < 1e-12);
    }
}

#[test]
fn optimistic_planning_controls_the_robot_to_the_big_reward() {
    let trajectory = OptimisticPlanning {
        expansions: 10,
        hold: 1,
    }
    .solve(&ClosedLoop {
        system: &cleaning_robot(),
        initial: 2,
        steps: 20,
    })
    .unwrap();
    let states: Vec<usize> = trajectory.steps.iter().map(|s| s.state).collect();
    assert_eq!(states, vec![2, 3, 4]);
    assert_eq!(trajectory.final_state, 5);
    assert!(trajectory.terminated);
    assert_eq!(trajectory.discounted_return, 1.25);
}
