//! Parallel sweeps give bit-identical results whatever the number of threads.

use rlcontrol::dp::{
    EvaluationMethod, PolicyIteration, PolicySearch, QIteration, QIterationResult,
};
use rlcontrol::solver::{Parallelism, Solver};
use rlcontrol::systems::{BLOCK, random_mdp};

fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool")
        .install(f)
}

fn bits(result: &QIterationResult) -> Vec<u64> {
    result.q.values().iter().map(|v| v.to_bits()).collect()
}

#[test]
fn q_iteration_is_identical_on_one_and_many_threads() {
    // Several blocks of the sweep kernel and of the generator.
    let states = 3 * rlcontrol::dp::BLOCK_STATES + 17;
    let mdp = random_mdp(states, 3, 4, 11, 0.9).unwrap();
    let solver = |parallelism| QIteration {
        tolerance: 1e-10,
        parallelism,
        ..QIteration::default()
    };
    let sequential = solver(Parallelism::Sequential).solve(&mdp).unwrap();
    let one = in_pool(1, || solver(Parallelism::Rayon).solve(&mdp).unwrap());
    let four = in_pool(4, || solver(Parallelism::Rayon).solve(&mdp).unwrap());
    assert_eq!(bits(&sequential), bits(&one));
    assert_eq!(bits(&sequential), bits(&four));
    assert_eq!(sequential.residuals, four.residuals);
}

#[test]
fn the_random_generator_does_not_depend_on_the_thread_count() {
    let states = 2 * BLOCK + 5;
    let one = in_pool(1, || random_mdp(states, 2, 3, 5, 0.9).unwrap());
    let three = in_pool(3, || random_mdp(states, 2, 3, 5, 0.9).unwrap());
    for x in [0, BLOCK, states - 1] {
        for u in 0..2 {
            assert_eq!(one.row(x, u).next, three.row(x, u).next);
            assert_eq!(one.row(x, u).probability, three.row(x, u).probability);
        }
    }
}

#[test]
fn policy_iteration_and_search_are_identical_across_threads() {
    let mdp = random_mdp(2 * rlcontrol::dp::BLOCK_STATES + 3, 2, 3, 2, 0.8).unwrap();
    let solver = PolicyIteration {
        evaluation: EvaluationMethod::Iterative {
            tolerance: 1e-10,
            max_sweeps: 10_000,
        },
        ..PolicyIteration::default()
    };
    let a = in_pool(1, || solver.solve(&mdp).unwrap());
    let b = in_pool(4, || solver.solve(&mdp).unwrap());
    assert_eq!(a.policy, b.policy);
    assert_eq!(a.evaluation_sweeps, b.evaluation_sweeps);
    assert_eq!(a.q, b.q);

    let small = random_mdp(9, 3, 2, 4, 0.7).unwrap();
    let search = |parallelism| PolicySearch {
        parallelism,
        ..PolicySearch::default()
    };
    let s1 = search(Parallelism::Sequential).solve(&small).unwrap();
    let s2 = in_pool(4, || search(Parallelism::Rayon).solve(&small).unwrap());
    assert_eq!(s1.policy, s2.policy);
    assert_eq!(s1.returns, s2.returns);
}
