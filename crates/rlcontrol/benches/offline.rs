//! Benchmarks of the batch methods on the DC motor (5 actions in [−10, 10] V, 15000 uniformly
//! random samples), each to convergence (or oscillation):
//!
//! - `lspi/rbf_15x9`: LSPI with normalized RBFs on a 15 × 9 grid (675 parameters), initial
//!   policy −10 V (the literature's Matlab: 118 s);
//! - `fitted_q_iteration/llr`: fitted Q-iteration with LLR, K = 10, precision 0.001
//!   (the literature's Matlab: 90 s);
//! - `fuzzy_q_iteration/triangular_201x101`: the reference solution.
//!
//! Run with `cargo bench -p rlcontrol --bench offline`.

use std::f64::consts::PI;

use criterion::{Criterion, criterion_group, criterion_main};
use rlcontrol::approx::LinearQ;
use rlcontrol::approx::basis::{RbfGrid, TriangularGrid};
use rlcontrol::approx::nonparametric::{Llr, LlrSettings};
use rlcontrol::data::Samples;
use rlcontrol::mdp::{DiscreteActions, System};
use rlcontrol::offline::{
    Batch, FittedQIteration, FuzzyQIteration, InitialPolicy, Lspi, ModelBased,
};
use rlcontrol::solver::Solver;
use rlcontrol::systems::DcMotor;

fn offline(c: &mut Criterion) {
    let motor =
        DiscreteActions::new(DcMotor::default(), vec![-10.0, -5.0, 0.0, 5.0, 10.0]).unwrap();
    let samples = Samples::uniform(&motor, 15_000, 1).unwrap();
    let (low, high) = ([-PI, -16.0 * PI], [PI, 16.0 * PI]);
    let mut group = c.benchmark_group("dc_motor");
    group.sample_size(10);

    let rbf = RbfGrid::uniform(&low, &high, &[15, 9], 1.0).unwrap();
    let lspi = Lspi {
        initial_policy: InitialPolicy::Constant(0),
        ..Lspi::default()
    };
    let problem = Batch::new(&samples, motor.gamma(), LinearQ::zeros(rbf, 5));
    let iterations = lspi.solve(&problem).unwrap().iterations;
    println!("LSPI: {iterations} iterations");
    group.bench_function("lspi/rbf_15x9", |b| {
        b.iter(|| lspi.solve(&problem).unwrap())
    });

    let settings = FittedQIteration {
        tolerance: 1e-3,
        max_iterations: 500,
        oscillation_window: 10,
        smoother_shortcut: true,
    };
    let llr = || Llr::new(LlrSettings::new(10, vec![1.0 / PI, 1.0 / (16.0 * PI)], 5)).unwrap();
    let result = settings
        .solve(&Batch::new(&samples, motor.gamma(), llr()))
        .unwrap();
    println!(
        "fitted QI with LLR: {} iterations, {}",
        result.iterations, result.termination
    );
    group.bench_function("fitted_q_iteration/llr", |b| {
        b.iter(|| {
            settings
                .solve(&Batch::new(&samples, motor.gamma(), llr()))
                .unwrap()
        })
    });

    let grid = TriangularGrid::uniform(&low, &high, &[201, 101]).unwrap();
    let fuzzy = FuzzyQIteration {
        tolerance: 1e-8,
        max_iterations: 10_000,
        ..FuzzyQIteration::default()
    };
    group.bench_function("fuzzy_q_iteration/triangular_201x101", |b| {
        b.iter(|| {
            fuzzy
                .solve(&ModelBased {
                    system: &motor,
                    basis: grid.clone(),
                })
                .unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, offline);
criterion_main!(benches);
