//! Benchmarks of tabular learning.
//!
//! - `td_steps/{q_learning,q_lambda}`: environment steps per second of Q-learning and
//!   Q(λ = 0.9) on an open 100 × 100 gridworld (10^4 cells), ε = 0.1 with random ties,
//!   trials of 1000 steps.
//! - `experiment/*`: a whole 30-run experiment — Ex. 5.1 (Q-learning on the cleaning robot,
//!   50 trials) and Q(λ) on the Dyna maze (50 trials of at most 2000 steps).
//!
//! Run with `cargo bench -p rlcontrol --features bench --bench learning`.

use std::ops::ControlFlow;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use rlcontrol::Solver;
use rlcontrol::experiment::Experiment;
use rlcontrol::explore::{Exploration, Schedule};
use rlcontrol::learning::{TabularAgent, run_trials};
use rlcontrol::mdp::{Environment, FiniteMdp};
use rlcontrol::observe::NoObserver;
use rlcontrol::systems::{Gridworld, build_system, cleaning_robot};
use rlcontrol::td::{QLambda, QLearning, TraceKind};

const TRIALS: usize = 100;
const MAX_STEPS: usize = 1000;

fn exploration() -> Exploration {
    Exploration::EpsilonGreedy {
        epsilon: Schedule::constant(0.1),
        random_ties: true,
    }
}

/// Steps of `TRIALS` trials of a fresh agent (the same on every call: everything is seeded).
fn steps<A: TabularAgent>(mdp: &FiniteMdp, mut agent: A) -> usize {
    let mut env = Environment::new(mdp.clone(), MAX_STEPS, 3);
    run_trials(&mut env, &mut agent, TRIALS, &mut NoObserver, |_, _| {
        ControlFlow::Continue(())
    })
    .summaries
    .iter()
    .map(|t| t.steps)
    .sum()
}

fn td_steps(c: &mut Criterion) {
    let room = Gridworld::open_room(100)
        .unwrap()
        .to_mdp(1.0, 0.95)
        .unwrap();
    let alpha = Schedule::constant(0.5);
    let q_learning = QLearning {
        alpha,
        exploration: exploration(),
        initial_q: 0.0,
    };
    let q_lambda = QLambda {
        alpha,
        exploration: exploration(),
        lambda: 0.9,
        traces: Some(TraceKind::Replacing),
        watkins_reset: Some(true),
        trace_threshold: 1e-8,
        initial_q: 0.0,
    };
    let mut group = c.benchmark_group("td_steps");
    group.sample_size(20);
    let n = steps(&room, q_learning.agent(&room, 1).unwrap());
    group.throughput(Throughput::Elements(n as u64));
    group.bench_function(BenchmarkId::new("q_learning", "gridworld-10^4"), |b| {
        b.iter(|| steps(&room, q_learning.agent(&room, 1).unwrap()))
    });
    let n = steps(&room, q_lambda.agent(&room, 1).unwrap());
    group.throughput(Throughput::Elements(n as u64));
    group.bench_function(BenchmarkId::new("q_lambda", "gridworld-10^4"), |b| {
        b.iter(|| steps(&room, q_lambda.agent(&room, 1).unwrap()))
    });
    group.finish();
}

fn experiments(c: &mut Criterion) {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../experiments/");
    let mut group = c.benchmark_group("experiment");
    group.sample_size(10);
    for (name, file, mdp) in [
        (
            "ex_5_1_q_learning_30_runs",
            "q_learning_cleaning_robot.toml",
            cleaning_robot(),
        ),
        (
            "dyna_maze_q_lambda_30_runs",
            "gridworld_q_lambda.toml",
            build_system("gridworld")
                .unwrap()
                .into_finite("bench")
                .unwrap(),
        ),
    ] {
        let Experiment::Tabular(config) = Experiment::from_file(format!("{root}{file}")).unwrap()
        else {
            panic!("{file} is not a tabular experiment")
        };
        let steps = config.solve(&mdp).unwrap().total_steps;
        group.throughput(Throughput::Elements(steps));
        group.bench_function(name, |b| b.iter(|| config.solve(&mdp).unwrap()));
    }
    group.finish();
}

criterion_group!(benches, td_steps, experiments);
criterion_main!(benches);
