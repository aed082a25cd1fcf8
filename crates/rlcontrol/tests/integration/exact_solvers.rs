//! The exact solvers beyond the notes (value iteration, Gauss–Seidel, relative value iteration,
//! modified policy iteration, finite horizon) against the notes' Q-iteration and policy
//! iteration, MDPToolbox's documented values, undiscounted models (γ = 1), thread counts, and
//! the settings files.

use proptest::prelude::*;
use rlcontrol::dp::{
    BLOCK_STATES, EvaluationMethod, FiniteHorizon, FixedPolicy, Improvement,
    ModifiedPolicyIteration, PolicyEvaluation, PolicyIteration, PolicySearch, QIteration,
    RelativeValueIteration, ResidualOf, StoppingRule, Sweep, ValueIteration, ValueStopping,
    bellman_optimality, greedy_on_rewards,
};
use rlcontrol::mdp::FiniteMdp;
use rlcontrol::solver::{Parallelism, Solver, Termination};
use rlcontrol::systems::{cleaning_robot, forest, random_mdp, stochastic_cleaning_robot};
use rlcontrol::tabular::QTable;
use rlcontrol::{Error, numeric::max_distance};

fn q_star(mdp: &FiniteMdp) -> QTable {
    QIteration {
        tolerance: 0.0,
        max_iterations: 100_000,
        ..QIteration::default()
    }
    .solve(mdp)
    .unwrap()
    .q
}

fn value_iteration(sweep: Sweep) -> ValueIteration {
    ValueIteration {
        tolerance: 0.0,
        stopping: ValueStopping::SupNorm,
        max_iterations: 100_000,
        sweep,
        ..ValueIteration::default()
    }
}

#[test]
fn value_iteration_reaches_q_iterations_optimum_on_the_robots() {
    for robot in [cleaning_robot(), stochastic_cleaning_robot()] {
        let q = q_star(&robot);
        let jacobi = value_iteration(Sweep::Jacobi).solve(&robot).unwrap();
        assert_eq!(jacobi.termination, Termination::Converged);
        // The same sweeps: the same numbers.
        assert_eq!(jacobi.v, q.state_values());
        assert_eq!(jacobi.policy, q.greedy_policy());
        let gauss_seidel = value_iteration(Sweep::GaussSeidel).solve(&robot).unwrap();
        assert!(max_distance(&gauss_seidel.v, &q.state_values()) < 1e-9);
        assert_eq!(gauss_seidel.policy, q.greedy_policy());
        // In-place sweeps need fewer iterations on the robot.
        assert!(gauss_seidel.iterations <= jacobi.iterations);
    }
}

#[test]
fn every_jacobi_iterate_is_the_q_iterate() {
    let mdp = random_mdp(40, 3, 4, 8, 0.9).unwrap();
    for k in [1, 2, 7, 30] {
        let q = QIteration {
            tolerance: 0.0,
            max_iterations: k,
            ..QIteration::default()
        }
        .solve(&mdp)
        .unwrap();
        let vi = ValueIteration {
            tolerance: 0.0,
            max_iterations: k,
            ..ValueIteration::default()
        }
        .solve(&mdp)
        .unwrap();
        assert_eq!(vi.v, q.q.state_values(), "iteration {k}");
        assert_eq!(vi.policy, q.q.greedy_policy(), "iteration {k}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn value_iteration_agrees_with_q_iteration_on_random_models(
        states in 1usize..40,
        actions in 1usize..4,
        successors in 1usize..4,
        seed in any::<u64>(),
        gamma in 0.0f64..=0.95,
    ) {
        let mdp = random_mdp(states, actions, successors.min(states), seed, gamma).unwrap();
        let v_star = q_star(&mdp).state_values();
        let jacobi = value_iteration(Sweep::Jacobi).solve(&mdp).unwrap();
        prop_assert!(max_distance(&jacobi.v, &v_star) < 1e-9);
        let gauss_seidel = value_iteration(Sweep::GaussSeidel).solve(&mdp).unwrap();
        prop_assert!(max_distance(&gauss_seidel.v, &v_star) < 1e-9);
        // The span rule stops no later than the max-norm rule.
        let span = ValueIteration {
            tolerance: 1e-9,
            stopping: ValueStopping::Span,
            ..ValueIteration::default()
        }
        .solve(&mdp)
        .unwrap();
        let sup = ValueIteration { tolerance: 1e-9, ..ValueIteration::default() }
            .solve(&mdp)
            .unwrap();
        prop_assert!(span.iterations <= sup.iterations);
        // Modified policy iteration with one evaluation sweep is a value iteration with the
        // span rule: its V may be off V* by a constant (with one state the span is always 0),
        // its policy is optimal.
        let q = q_star(&mdp);
        let one_sweep = ModifiedPolicyIteration {
            tolerance: 0.0,
            evaluation_tolerance: 0.0,
            evaluation_sweeps: 1,
            ..ModifiedPolicyIteration::default()
        }
        .solve(&mdp)
        .unwrap();
        prop_assert_eq!(one_sweep.termination, Termination::Converged);
        prop_assert!(max_distance(&q.policy_values(&one_sweep.policy), &v_star) < 1e-8);
        let offset: Vec<f64> = one_sweep.v.iter().zip(&v_star).map(|(v, s)| s - v).collect();
        prop_assert!(max_distance(&offset, &vec![offset[0]; states]) < 1e-8);
        // So does value iteration with the span rule.
        prop_assert!(max_distance(&q.policy_values(&span.policy), &v_star) < 1e-6);
    }

    #[test]
    fn finite_horizon_is_n_q_iteration_sweeps(
        states in 1usize..20,
        actions in 1usize..4,
        seed in any::<u64>(),
        gamma in 0.0f64..=1.0,
        horizon in 1usize..12,
        terminal in prop::collection::vec(-5.0f64..5.0, 20),
    ) {
        let mdp = random_mdp(states, actions, 2.min(states), seed, gamma).unwrap();
        let terminal = terminal[..states].to_vec();
        let result = FiniteHorizon {
            horizon,
            terminal_values: Some(terminal.clone()),
            ..FiniteHorizon::default()
        }
        .solve(&mdp)
        .unwrap();
        // Q with max_u Q(x,u) = V_N, then N sweeps of T: every stage on the way.
        let mut q = QTable::from_values(
            states,
            actions,
            terminal.iter().flat_map(|&v| vec![v; actions]).collect(),
        )
        .unwrap();
        for stage in (0..horizon).rev() {
            q = bellman_optimality(&mdp, &q).unwrap();
            prop_assert_eq!(&result.v[stage], &q.state_values());
            prop_assert_eq!(&result.policy[stage], &q.greedy_policy());
        }
        prop_assert_eq!(&result.v[horizon], &terminal);
        prop_assert_eq!(result.termination, Termination::Converged);
    }
}

#[test]
fn finite_horizon_from_zero_is_q_iteration() {
    let mdp = random_mdp(30, 3, 3, 5, 0.8).unwrap();
    for horizon in [1, 4, 9] {
        let fh = FiniteHorizon {
            horizon,
            ..FiniteHorizon::default()
        }
        .solve(&mdp)
        .unwrap();
        let q = QIteration {
            tolerance: 0.0,
            max_iterations: horizon,
            ..QIteration::default()
        }
        .solve(&mdp)
        .unwrap();
        assert_eq!(fh.v[0], q.q.state_values());
        assert_eq!(fh.evaluations, q.evaluations);
    }
}

#[test]
fn modified_policy_iteration_with_many_sweeps_is_policy_iteration() {
    let models = [
        stochastic_cleaning_robot(),
        forest(10, 4.0, 2.0, 0.1, 0.9).unwrap(),
        random_mdp(50, 3, 4, 1, 0.9).unwrap(),
        random_mdp(80, 4, 2, 2, 0.95).unwrap(),
    ];
    for mdp in &models {
        let pi = PolicyIteration {
            evaluation: EvaluationMethod::Exact,
            ..PolicyIteration::default()
        }
        .solve(mdp)
        .unwrap();
        let mpi = ModifiedPolicyIteration {
            tolerance: 1e-10,
            evaluation_tolerance: 1e-12,
            evaluation_sweeps: 100_000,
            ..ModifiedPolicyIteration::default()
        }
        .solve(mdp)
        .unwrap();
        assert_eq!(mpi.termination, Termination::Converged);
        assert_eq!(mpi.policy, pi.policy);
        assert!(max_distance(&mpi.v, &pi.q.policy_values(&pi.policy)) < 1e-9);
    }
}

#[test]
fn mdptoolbox_policy_iteration_on_forest() {
    // PolicyIteration(P, R, 0.9) of MDPToolbox's docstring: the first best action, from the
    // policy greedy on the rewards, exact evaluation.
    let forest = forest(3, 4.0, 2.0, 0.1, 0.9).unwrap();
    let mdptoolbox = PolicyIteration {
        evaluation: EvaluationMethod::Exact,
        improvement: Improvement::FirstBest,
        initial_policy: Some(greedy_on_rewards(&forest)),
        ..PolicyIteration::default()
    };
    let result = mdptoolbox.solve(&forest).unwrap();
    let v = result.q.policy_values(&result.policy);
    for (v, e) in v
        .iter()
        .zip([26.244000000000014, 29.484000000000016, 33.484000000000016])
    {
        assert!((v - e).abs() < 1e-12, "{v}");
    }
    assert_eq!(result.policy, vec![0, 0, 0]);
    assert_eq!(result.policies[0], vec![0, 1, 0]);
    assert_eq!(result.iterations, 2);
    // Its iterative evaluation: sweeps of V from 0 until ‖V_{τ+1} − V_τ‖∞ < (1−γ)/γ · 1e-4.
    let iterative = PolicyIteration {
        evaluation: EvaluationMethod::Iterative {
            tolerance: f64::from_bits(((1.0 - 0.9) / 0.9 * 1e-4f64).to_bits() - 1),
            max_sweeps: 10_000,
        },
        evaluation_residual: ResidualOf::V,
        ..mdptoolbox
    }
    .solve(&forest)
    .unwrap();
    let v = iterative.q.policy_values(&iterative.policy);
    for (v, e) in v
        .iter()
        .zip([26.243905835186155, 29.483905835186157, 33.48390583518616])
    {
        assert!((v - e).abs() < 1e-9, "{v}");
    }
    assert_eq!((iterative.policy, iterative.iterations), (vec![0, 0, 0], 2));
}

#[test]
fn first_best_and_keep_ties_differ_only_on_ties() {
    // The cleaning robot's terminal states tie; from "always right", keeping ties leaves them
    // right, the first best action turns them left.
    let robot = cleaning_robot();
    let from_right = |improvement| {
        PolicyIteration {
            evaluation: EvaluationMethod::Exact,
            improvement,
            initial_policy: Some(vec![1; 6]),
            ..PolicyIteration::default()
        }
        .solve(&robot)
        .unwrap()
    };
    let keep = from_right(Improvement::KeepTies);
    let first = from_right(Improvement::FirstBest);
    assert_eq!(keep.policy, vec![1, 0, 1, 1, 1, 1]);
    assert_eq!(first.policy, vec![0, 0, 1, 1, 1, 0]);
    assert!(max_distance(keep.q.values(), first.q.values()) < 1e-12);
}

#[test]
fn the_v_residual_of_policy_evaluation() {
    let robot = stochastic_cleaning_robot();
    let policy = vec![1; 6];
    let evaluate = |residual| {
        PolicyEvaluation {
            method: EvaluationMethod::Iterative {
                tolerance: 1e-10,
                max_sweeps: 10_000,
            },
            residual,
            ..PolicyEvaluation::default()
        }
        .solve(&FixedPolicy {
            mdp: &robot,
            policy: &policy,
        })
        .unwrap()
    };
    let (of_q, of_v) = (evaluate(ResidualOf::Q), evaluate(ResidualOf::V));
    // V(x) = Q(x, h(x)) changes no more than Q does: the V rule stops no later.
    assert!(of_v.sweeps <= of_q.sweeps);
    for (v, q) in of_v.residuals.iter().zip(&of_q.residuals) {
        assert!(v <= q);
    }
    assert!(max_distance(of_v.q.values(), of_q.q.values()) < 1e-8);
}

#[test]
fn undiscounted_models_where_the_solvers_allow_them() {
    let robot = cleaning_robot().with_gamma(1.0).unwrap();
    // Q-iteration converges (every policy that keeps moving ends in a terminal state), but
    // guarantees nothing.
    let q = QIteration::default().solve(&robot).unwrap();
    assert_eq!(q.q.state_values(), vec![0.0, 5.0, 5.0, 5.0, 5.0, 0.0]);
    assert_eq!(q.error_bound, f64::INFINITY);
    let distance = QIteration {
        stopping: StoppingRule::DistanceToOptimum,
        ..QIteration::default()
    }
    .solve(&robot)
    .unwrap_err();
    assert!(matches!(distance, Error::InvalidSetting { ref name, .. } if name == "stopping"));
    assert!(
        distance.to_string().contains("distance-to-optimum"),
        "{distance}"
    );

    // Policy search needs a horizon.
    let search = PolicySearch::default()
        .solve(&robot)
        .unwrap_err()
        .to_string();
    assert!(
        search.contains("horizon") && search.contains("gamma = 1"),
        "{search}"
    );
    let with_horizon = PolicySearch {
        horizon: Some(6),
        ..PolicySearch::default()
    }
    .solve(&robot)
    .unwrap();
    assert_eq!(&with_horizon.policy[1..5], &[1, 1, 1, 1]);
    assert_eq!(with_horizon.returns, vec![0.0, 5.0, 5.0, 5.0, 5.0, 0.0]);

    // Exact evaluation: a policy that reaches a terminal state from every state...
    let exact = PolicyEvaluation {
        method: EvaluationMethod::Exact,
        ..PolicyEvaluation::default()
    };
    let right = vec![1; 6];
    let q = exact
        .solve(&FixedPolicy {
            mdp: &robot,
            policy: &right,
        })
        .unwrap()
        .q;
    assert_eq!(q.policy_values(&right), vec![0.0, 5.0, 5.0, 5.0, 5.0, 0.0]);
    assert_eq!(q.row(1), &[1.0, 5.0]);
    // ... and one that cycles between 1 and 2 forever.
    let cycle = vec![0, 1, 0, 1, 1, 0];
    let singular = exact
        .solve(&FixedPolicy {
            mdp: &robot,
            policy: &cycle,
        })
        .unwrap_err();
    assert!(matches!(singular, Error::Singular(_)));
    let message = singular.to_string();
    assert!(
        message.contains("gamma = 1") && message.contains("terminal state"),
        "{message}"
    );
    // The stochastic robot leaves every state both ways: every policy terminates.
    let stochastic = stochastic_cleaning_robot().with_gamma(1.0).unwrap();
    let pi = PolicyIteration {
        evaluation: EvaluationMethod::Exact,
        ..PolicyIteration::default()
    }
    .solve(&stochastic)
    .unwrap();
    let vi = value_iteration(Sweep::Jacobi).solve(&stochastic).unwrap();
    assert_eq!(pi.policy[1..5], vi.policy[1..5]);
    assert!(max_distance(&pi.q.policy_values(&pi.policy), &vi.v) < 1e-9);
    // The iterative evaluation with the default tie tolerance (2 ε_PE at γ = 1) agrees.
    let iterative = PolicyIteration::default().solve(&stochastic).unwrap();
    assert_eq!(iterative.policy, pi.policy);
    // A model without terminal states never terminates: forest at γ = 1.
    let forest = forest(3, 4.0, 2.0, 0.1, 1.0).unwrap();
    let never = exact
        .solve(&FixedPolicy {
            mdp: &forest,
            policy: &[0, 0, 0],
        })
        .unwrap_err()
        .to_string();
    assert!(
        never.contains("singular") && never.contains("gamma = 1"),
        "{never}"
    );
    // Iterative methods run to their limit.
    let limited = ValueIteration {
        max_iterations: 30,
        ..ValueIteration::default()
    }
    .solve(&forest)
    .unwrap();
    assert_eq!(limited.termination, Termination::IterationLimit);
    // ... while relative value iteration is made for it: the forest's average reward.
    let rvi = RelativeValueIteration::default().solve(&forest).unwrap();
    assert_eq!(rvi.termination, Termination::Converged);
    assert!((rvi.average_reward - 3.24).abs() < 1e-9);
    // Modified policy iteration stops on the span of W − V, which goes to 0 as V grows by the
    // average reward per step: it converges, with the average-optimal policy and a V that
    // means nothing.
    let mpi = ModifiedPolicyIteration::default().solve(&forest).unwrap();
    assert_eq!(mpi.termination, Termination::Converged);
    assert_eq!(mpi.policy, rvi.policy);
    assert!(ValueIteration::iteration_bound(&forest, 0.01, None).is_err());
}

fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool")
        .install(f)
}

#[test]
fn parallel_sweeps_are_bit_identical() {
    let mdp = random_mdp(2 * BLOCK_STATES + 7, 3, 3, 13, 0.9).unwrap();
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let vi = |parallelism| ValueIteration {
        tolerance: 1e-10,
        parallelism,
        ..ValueIteration::default()
    };
    let a = vi(Parallelism::Sequential).solve(&mdp).unwrap();
    let b = in_pool(4, || vi(Parallelism::Rayon).solve(&mdp).unwrap());
    assert_eq!(
        (bits(&a.v), &a.policy, &a.residuals),
        (bits(&b.v), &b.policy, &b.residuals)
    );

    let mpi = |parallelism| ModifiedPolicyIteration {
        tolerance: 1e-10,
        parallelism,
        ..ModifiedPolicyIteration::default()
    };
    let a = mpi(Parallelism::Sequential).solve(&mdp).unwrap();
    let b = in_pool(3, || mpi(Parallelism::Rayon).solve(&mdp).unwrap());
    assert_eq!(bits(&a.v), bits(&b.v));
    assert_eq!(a.evaluation_sweeps, b.evaluation_sweeps);

    let rvi = |parallelism| RelativeValueIteration {
        tolerance: 1e-10,
        parallelism,
        ..RelativeValueIteration::default()
    };
    let a = rvi(Parallelism::Sequential).solve(&mdp).unwrap();
    let b = in_pool(4, || rvi(Parallelism::Rayon).solve(&mdp).unwrap());
    assert_eq!(bits(&a.v), bits(&b.v));
    assert_eq!(a.average_reward.to_bits(), b.average_reward.to_bits());

    let fh = |parallelism| FiniteHorizon {
        horizon: 5,
        parallelism,
        ..FiniteHorizon::default()
    };
    let a = fh(Parallelism::Sequential).solve(&mdp).unwrap();
    let b = in_pool(4, || fh(Parallelism::Rayon).solve(&mdp).unwrap());
    assert_eq!(bits(&a.v[0]), bits(&b.v[0]));
    assert_eq!(a.policy, b.policy);
}

#[test]
fn settings_read_from_json_keep_their_defaults() {
    // Files written before the new settings still parse, to the old behaviour.
    let old: PolicyIteration = serde_json::from_str(
        r#"{"evaluation": {"kind": "iterative", "tolerance": 1e-6, "max_sweeps": 100}}"#,
    )
    .unwrap();
    assert_eq!(old.improvement, Improvement::KeepTies);
    assert_eq!(old.evaluation_residual, ResidualOf::Q);
    let new: PolicyIteration =
        serde_json::from_str(r#"{"improvement": "first-best", "evaluation_residual": "v"}"#)
            .unwrap();
    assert_eq!(
        (new.improvement, new.evaluation_residual),
        (Improvement::FirstBest, ResidualOf::V)
    );
    let evaluation: PolicyEvaluation = serde_json::from_str(r#"{"residual": "v"}"#).unwrap();
    assert_eq!(evaluation.residual, ResidualOf::V);
    let vi: ValueIteration =
        serde_json::from_str(r#"{"sweep": "gauss-seidel", "stopping": "span", "tolerance": 0.5}"#)
            .unwrap();
    assert_eq!(
        (vi.sweep, vi.stopping, vi.tolerance),
        (Sweep::GaussSeidel, ValueStopping::Span, 0.5)
    );
    assert!(serde_json::from_str::<ValueIteration>(r#"{"sweeps": "jacobi"}"#).is_err());
    let mpi: ModifiedPolicyIteration = serde_json::from_str(r#"{"evaluation_sweeps": 3}"#).unwrap();
    assert_eq!(mpi.evaluation_sweeps, 3);
    let rvi: RelativeValueIteration = serde_json::from_str(r#"{"reference_state": 0}"#).unwrap();
    assert_eq!(rvi.reference_state, Some(0));
    let fh: FiniteHorizon =
        serde_json::from_str(r#"{"horizon": 3, "terminal_values": [1, 2]}"#).unwrap();
    assert_eq!((fh.horizon, fh.terminal_values), (3, Some(vec![1.0, 2.0])));
}
