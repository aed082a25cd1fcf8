//! Tests of cross-entropy policy search: reproducibility across thread counts, optima known by
//! enumeration, the refit and smoothing by hand, the settings' errors.

use std::ops::ControlFlow;

use super::cross_entropy::{CrossEntropyIteration, ranking, threshold_settled};
use super::{CrossEntropyDistribution, CrossEntropyPolicySearch, RbfPolicy};
use crate::approx::QApproximator;
use crate::error::Error;
use crate::eval::{greedy_action, rollout};
use crate::mdp::{BoxSpace, DiscreteActions, Space, Step, System};
use crate::observe::Observer;
use crate::random::{Rng, seeded};
use crate::solver::{Parallelism, Solver, Termination};
use crate::systems::DcMotor;

/// A static 1-D system: `x' = x` on `[−1, 1]`, actions `−1` and `+1` (indices 0 and 1),
/// `ρ(x, u) = x u`: the best action is the sign of `x`, whatever the horizon.
struct Sign;

impl System for Sign {
    type State = [f64; 1];
    type Action = usize;

    fn state_space(&self) -> Space {
        Space::Box(BoxSpace::new(vec![-1.0], vec![1.0]))
    }

    fn action_space(&self) -> Space {
        Space::Discrete { n: 2 }
    }

    fn step(&self, x: &[f64; 1], u: &usize, _rng: &mut Rng) -> Step<[f64; 1]> {
        let value = if *u == 0 { -1.0 } else { 1.0 };
        Step {
            next_state: *x,
            reward: x[0] * value,
            terminated: false,
        }
    }

    fn is_deterministic(&self) -> bool {
        true
    }

    fn gamma(&self) -> f64 {
        0.9
    }

    fn initial_state(&self, _rng: &mut Rng) -> [f64; 1] {
        [0.5]
    }

    fn test_state(&self) -> [f64; 1] {
        [0.5]
    }

    fn reward_range(&self) -> (f64, f64) {
        (-1.0, 1.0)
    }
}

fn motor(actions: Vec<f64>) -> DiscreteActions<DcMotor> {
    DiscreteActions::new(DcMotor::default(), actions).unwrap()
}

#[test]
fn same_seed_same_result_for_any_thread_count() {
    let system = motor(vec![-10.0, 0.0, 10.0]);
    let search = |seed, parallelism| CrossEntropyPolicySearch {
        rbfs: 3,
        population: Some(30),
        elite_fraction: 0.1,
        max_iterations: 4,
        steps: Some(60),
        seed,
        initial_states: vec![vec![-3.0, 0.0], vec![1.0, 20.0]],
        parallelism,
        ..CrossEntropyPolicySearch::default()
    };
    let sequential = search(3, Parallelism::Sequential).solve(&system).unwrap();
    assert_eq!(sequential.iterations, 4);
    assert_eq!(sequential.rollouts, 4 * 30 * 2);
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let parallel = pool.install(|| search(3, Parallelism::Rayon).solve(&system).unwrap());
        assert_eq!(parallel, sequential, "{threads} threads");
    }
    let other = search(4, Parallelism::Rayon).solve(&system).unwrap();
    assert_ne!(other.policy, sequential.policy);
    assert_ne!(other.history, sequential.history);
}

#[test]
fn finds_the_enumerated_optimum_of_a_static_system() {
    // X0 = {−0.5, 0.5}, 3 steps: enumerate the actions in the two states.
    let (states, steps) = ([[-0.5], [0.5]], 3);
    let value = |x: [f64; 1], u: usize| {
        rollout(&Sign, |_: &[f64; 1]| u, x, steps, &mut seeded(0)).discounted_return(0.9)
    };
    let best = (0..4)
        .map(|k| 0.0 + 0.5 * value(states[0], k % 2) + 0.5 * value(states[1], k / 2))
        .fold(f64::NEG_INFINITY, f64::max);
    assert!((best - 0.5 * 2.71).abs() < 1e-12, "{best}");
    let result = CrossEntropyPolicySearch {
        rbfs: 2,
        population: Some(40),
        elite_fraction: 0.1,
        steps: Some(steps),
        initial_states: states.iter().map(|x| x.to_vec()).collect(),
        ..CrossEntropyPolicySearch::default()
    }
    .solve(&Sign)
    .unwrap();
    assert_eq!(result.score, best);
    assert_eq!(
        (result.policy.action(&[-0.5]), result.policy.action(&[0.5])),
        (0, 1)
    );
    assert_eq!(result.termination, Termination::Converged);
    assert!(result.iterations < 100);
}

#[test]
fn one_rbf_finds_the_best_constant_policy_of_the_dc_motor() {
    let system = motor(vec![-10.0, -5.0, 0.0, 5.0, 10.0]);
    let steps = 100;
    let returns: Vec<f64> = (0..5)
        .map(|u| {
            rollout(
                &system,
                |_: &[f64; 2]| u,
                system.test_state(),
                steps,
                &mut seeded(0),
            )
            .discounted_return(system.gamma())
        })
        .collect();
    let best = crate::numeric::first_argmax(&returns);
    let result = CrossEntropyPolicySearch {
        rbfs: 1,
        population: Some(20),
        steps: Some(steps),
        ..CrossEntropyPolicySearch::default()
    }
    .solve(&system)
    .unwrap();
    assert_eq!(result.policy.actions(), [best]);
    assert_eq!(result.score, returns[best]);
    assert_eq!(result.steps, steps);
}

#[test]
fn the_horizon_formula_sets_the_default_steps() {
    let result = CrossEntropyPolicySearch {
        rbfs: 1,
        population: Some(2),
        max_iterations: 1,
        ..CrossEntropyPolicySearch::default()
    }
    .solve(&Sign)
    .unwrap();
    // K = ⌈log_0.9(0.01 · 0.1 / 1)⌉ = 66.
    assert_eq!(result.steps, crate::eval::horizon(0.9, 0.01, 1.0).unwrap());
    assert_eq!(result.steps, 66);
    assert_eq!(result.termination, Termination::IterationLimit);
}

#[test]
fn the_refit_is_the_smoothed_maximum_likelihood_fit() {
    let mut p = CrossEntropyDistribution::initial(1, 2, &[-2.0], &[2.0]);
    // Initial: centre N(0, 2²), width N(2, 2²), η = (½, ½).
    assert_eq!(
        (
            p.centre_mean[0],
            p.centre_std[0],
            p.width_mean[0],
            p.width_std[0]
        ),
        (0.0, 2.0, 2.0, 2.0)
    );
    let elites = [
        RbfPolicy::new(1, 2, vec![1.0], vec![2.0], vec![1]).unwrap(),
        RbfPolicy::new(1, 2, vec![-1.0], vec![4.0], vec![1]).unwrap(),
        RbfPolicy::new(1, 2, vec![0.0], vec![3.0], vec![0]).unwrap(),
        RbfPolicy::new(1, 2, vec![2.0], vec![3.0], vec![1]).unwrap(),
    ];
    p.refit(&elites.iter().collect::<Vec<_>>(), 0.7);
    // Fitted: centre mean ½, std √(5/4); width mean 3, std √(1/2); η = (¼, ¾).
    let close = |a: f64, b: f64| assert!((a - b).abs() < 1e-14, "{a} vs {b}");
    close(p.centre_mean[0], 0.7 * 0.5 + 0.3 * 0.0);
    close(p.centre_std[0], 0.7 * 1.25f64.sqrt() + 0.3 * 2.0);
    close(p.width_mean[0], 0.7 * 3.0 + 0.3 * 2.0);
    close(p.width_std[0], 0.7 * 0.5f64.sqrt() + 0.3 * 2.0);
    close(p.action_probabilities[0], 0.7 * 0.25 + 0.3 * 0.5);
    close(p.action_probabilities[1], 0.7 * 0.75 + 0.3 * 0.5);
    // The spread: the largest std relative to the side 4, or 1 − max η.
    close(p.spread(), (0.7 * 1.25f64.sqrt() + 0.3 * 2.0) / 4.0);
}

#[test]
fn elites_are_the_best_scores_ties_by_index_nan_last() {
    let order = ranking([1.0, f64::NAN, 3.0, 3.0, -1.0].into_iter());
    assert_eq!(order, vec![2, 3, 0, 4, 1]);
}

#[test]
fn samples_stay_valid_and_the_policy_is_its_greedy_view() {
    let mut p = CrossEntropyDistribution::initial(4, 3, &[-1.0, 0.0], &[1.0, 10.0]);
    for s in p.centre_std.iter_mut().chain(&mut p.width_std) {
        *s = 100.0;
    }
    let mut rng = seeded(5);
    for _ in 0..50 {
        let h = p.sample(&mut rng);
        for (k, (&c, &b)) in h.centres().iter().zip(h.widths()).enumerate() {
            let (low, high) = ([-1.0, 0.0][k % 2], [1.0, 10.0][k % 2]);
            assert!((low..=high).contains(&c), "{c}");
            assert!(b >= 1e-3 * (high - low), "{b}");
        }
        // Rebuilt through the checked constructor, and argmax of the Q view = h.
        let h = RbfPolicy::new(
            2,
            3,
            h.centres().to_vec(),
            h.widths().to_vec(),
            h.actions().to_vec(),
        )
        .unwrap();
        let mut values = vec![0.0; h.num_actions()];
        for x in [[0.3, 2.0], [-1.0, 10.0], [1e6, -1e6]] {
            assert_eq!(greedy_action(&h, &x, &mut (), &mut values), h.action(&x));
        }
    }
}

#[test]
fn an_observer_stops_the_search() {
    struct StopAtTwo;
    impl Observer for StopAtTwo {
        fn on_iteration(&mut self, record: &crate::observe::Iteration<'_>) -> ControlFlow<()> {
            let iteration = record.index;
            if iteration == 2 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        }
    }
    let search = CrossEntropyPolicySearch {
        rbfs: 1,
        population: Some(4),
        steps: Some(5),
        ..CrossEntropyPolicySearch::default()
    };
    let result = search.solve_observed(&Sign, &mut StopAtTwo).unwrap();
    assert_eq!(
        (result.iterations, result.termination),
        (2, Termination::Stopped)
    );
}

/// The name of the invalid setting of `search`'s error.
fn invalid(search: CrossEntropyPolicySearch) -> String {
    match search.solve(&Sign) {
        Err(Error::InvalidSetting { name, .. }) => name,
        other => panic!("expected an invalid setting, got {other:?}"),
    }
}

#[test]
fn bad_settings_are_typed_errors() {
    let base = CrossEntropyPolicySearch::default;
    for bad in [0.0, -0.1, 1.5, f64::NAN, f64::INFINITY] {
        let s = CrossEntropyPolicySearch {
            elite_fraction: bad,
            ..base()
        };
        assert_eq!(invalid(s), "elite_fraction", "{bad}");
        let s = CrossEntropyPolicySearch {
            smoothing: bad,
            ..base()
        };
        assert_eq!(invalid(s), "smoothing", "{bad}");
    }
    assert_eq!(
        invalid(CrossEntropyPolicySearch {
            population: Some(0),
            ..base()
        }),
        "population"
    );
    assert_eq!(
        invalid(CrossEntropyPolicySearch { rbfs: 0, ..base() }),
        "rbfs"
    );
    assert_eq!(
        invalid(CrossEntropyPolicySearch {
            tolerance: f64::NAN,
            ..base()
        }),
        "tolerance"
    );
    assert_eq!(
        invalid(CrossEntropyPolicySearch {
            steps: Some(0),
            ..base()
        }),
        "steps"
    );
    let nan_state = CrossEntropyPolicySearch {
        initial_states: vec![vec![f64::NAN]],
        ..base()
    };
    assert_eq!(invalid(nan_state), "initial_states");
    let zero_weights = CrossEntropyPolicySearch {
        weights: vec![0.0],
        ..base()
    };
    assert_eq!(invalid(zero_weights), "weights");
    // Shapes that only the system can check.
    let wrong_dimension = CrossEntropyPolicySearch {
        initial_states: vec![vec![0.0, 1.0]],
        ..base()
    };
    assert!(matches!(wrong_dimension.solve(&Sign), Err(Error::Shape(_))));
    let wrong_weights = CrossEntropyPolicySearch {
        weights: vec![1.0, 1.0],
        ..base()
    };
    assert!(matches!(wrong_weights.solve(&Sign), Err(Error::Shape(_))));
    assert!(RbfPolicy::new(1, 2, vec![0.0], vec![0.0], vec![0]).is_err());
    assert!(RbfPolicy::new(1, 2, vec![0.0], vec![1.0], vec![2]).is_err());
}

#[test]
fn the_search_stops_when_the_threshold_settles_over_d_iterations() {
    let with = |thresholds: &[f64]| -> Vec<CrossEntropyIteration> {
        thresholds
            .iter()
            .map(|&threshold| CrossEntropyIteration {
                best: 0.0,
                elite_mean: 0.0,
                threshold,
                spread: 0.0,
            })
            .collect()
    };
    // d = 3: the last three λ within ε = 0.01 of the latest.
    assert!(!threshold_settled(&with(&[-5.0, -4.0]), 3, 0.01));
    assert!(!threshold_settled(
        &with(&[-5.0, -4.0, -3.995, -3.99]),
        3,
        0.005
    ));
    assert!(threshold_settled(
        &with(&[-5.0, -4.0, -3.995, -3.99]),
        3,
        0.01
    ));
    assert!(threshold_settled(&with(&[-1.0]), 1, 0.0));
    assert!(!threshold_settled(&[], 1, 1.0));
}
