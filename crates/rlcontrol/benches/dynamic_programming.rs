//! Benchmarks of exact DP on random sparse MDPs (4 actions, 8 successors per row).
//!
//! - `q_iteration/{sequential,rayon}/S`: 10 synchronous Q-iteration sweeps on `S` states;
//!   the throughput is Bellman backups (state-action pairs) per second.
//!   `q_iteration/{sequential,rayon}-f32-gather/S`: the same with the opt-in `f32` copy of `V`
//!   for the successor gather.
//! - `policy_iteration/rayon/S`: a whole policy-iteration solve (iterative evaluation to 1e-6,
//!   warm-started), γ = 0.95; `policy_iteration/rayon-krylov/S` the same with the BiCGSTAB
//!   evaluation to 1e-6.
//!
//! Run with `cargo bench -p rlcontrol --features bench --bench dynamic_programming`; a filter such as
//! `-- q_iteration/rayon` selects a group.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use rlcontrol::dp::{EvaluationMethod, PolicyIteration, QIteration};
use rlcontrol::solver::{Parallelism, Solver};
use rlcontrol::systems::random_mdp;

const ACTIONS: usize = 4;
const SUCCESSORS: usize = 8;
const SWEEPS: usize = 10;

fn q_iteration(c: &mut Criterion) {
    let mut group = c.benchmark_group("q_iteration");
    group.sample_size(10);
    for states in [10_000, 100_000, 1_000_000] {
        let mdp = random_mdp(states, ACTIONS, SUCCESSORS, 1, 0.95).expect("valid sizes");
        group.throughput(Throughput::Elements((SWEEPS * states * ACTIONS) as u64));
        for (name, parallelism, single_precision_gather) in [
            ("sequential", Parallelism::Sequential, false),
            ("rayon", Parallelism::Rayon, false),
            ("sequential-f32-gather", Parallelism::Sequential, true),
            ("rayon-f32-gather", Parallelism::Rayon, true),
        ] {
            let solver = QIteration {
                tolerance: 0.0,
                max_iterations: SWEEPS,
                parallelism,
                single_precision_gather,
                ..QIteration::default()
            };
            group.bench_with_input(BenchmarkId::new(name, states), &mdp, |b, mdp| {
                b.iter(|| solver.solve(mdp).expect("solves"))
            });
        }
    }
    group.finish();
}

fn policy_iteration(c: &mut Criterion) {
    let mut group = c.benchmark_group("policy_iteration");
    group.sample_size(10);
    for states in [10_000, 100_000] {
        let mdp = random_mdp(states, ACTIONS, SUCCESSORS, 1, 0.95).expect("valid sizes");
        for (name, evaluation) in [
            (
                "rayon",
                EvaluationMethod::Iterative {
                    tolerance: 1e-6,
                    max_sweeps: 100_000,
                },
            ),
            (
                "rayon-krylov",
                EvaluationMethod::Krylov {
                    tolerance: 1e-6,
                    max_iterations: 100_000,
                },
            ),
        ] {
            let solver = PolicyIteration {
                evaluation,
                warm_start: true,
                ..PolicyIteration::default()
            };
            group.bench_with_input(BenchmarkId::new(name, states), &mdp, |b, mdp| {
                b.iter(|| solver.solve(mdp).expect("solves"))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, q_iteration, policy_iteration);
criterion_main!(benches);
