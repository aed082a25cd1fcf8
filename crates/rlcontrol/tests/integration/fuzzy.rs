//! Fuzzy Q-iteration runs on the exact-DP sweep kernel; it must still be Alg. 8.1 to the digit
//! (checked against the definition, written out naively here) and give the same bits on any
//! number of threads.

use std::f64::consts::PI;

use rlcontrol::approx::basis::TriangularGrid;
use rlcontrol::approx::{Features, SparseFeatures};
use rlcontrol::offline::ModelBased;
use rlcontrol::prelude::*;
use rlcontrol::systems::DcMotor;

fn motor() -> DiscreteActions<DcMotor> {
    DiscreteActions::new(DcMotor::default(), vec![-10.0, -5.0, 0.0, 5.0, 10.0]).unwrap()
}

fn grid(counts: &[usize]) -> TriangularGrid {
    TriangularGrid::uniform(&[-PI, -16.0 * PI], &[PI, 16.0 * PI], counts).unwrap()
}

/// Alg. 8.1 as written: `θ_{ℓ+1}[i,j] = ρ(x_i,u_j) + γ max_j' Σ_k φ_k(f(x_i,u_j)) θ_ℓ[k,j']`
/// until `‖θ_{ℓ+1} − θ_ℓ‖∞ ≤ tolerance` (θ in the layout `θ[j·N + i]`).
fn by_definition(
    system: &DiscreteActions<DcMotor>,
    grid: &TriangularGrid,
    tolerance: f64,
) -> (Vec<f64>, usize) {
    let (n, m) = (grid.len(), 5);
    let gamma = system.gamma();
    let mut rng = rlcontrol::random::seeded(0);
    let mut phi = SparseFeatures::default();
    let successors: Vec<(f64, Vec<(usize, f64)>)> = (0..n * m)
        .map(|pair| {
            let (i, j) = (pair / m, pair % m);
            let c = grid.centre(i);
            let step = system.step(&[c[0], c[1]], &j, &mut rng);
            grid.eval(&step.next_state, &mut phi);
            (step.reward, phi.iter().collect())
        })
        .collect();
    let mut theta = vec![0.0; n * m];
    for iteration in 1.. {
        let mut next = vec![0.0; n * m];
        for i in 0..n {
            for j in 0..m {
                let (reward, phi) = &successors[i * m + j];
                let best = (0..m)
                    .map(|a| phi.iter().map(|&(k, w)| w * theta[a * n + k]).sum::<f64>())
                    .fold(f64::NEG_INFINITY, f64::max);
                next[j * n + i] = reward + gamma * best;
            }
        }
        let residual = next
            .iter()
            .zip(&theta)
            .fold(0.0f64, |d, (a, b)| d.max((a - b).abs()));
        theta = next;
        if residual <= tolerance {
            return (theta, iteration);
        }
    }
    unreachable!()
}

#[test]
fn fuzzy_q_iteration_is_alg_8_1() {
    let system = motor();
    let basis = grid(&[41, 21]);
    let (expected, iterations) = by_definition(&system, &basis, 1e-8);
    let result = FuzzyQIteration {
        tolerance: 1e-8,
        ..FuzzyQIteration::default()
    }
    .solve(&ModelBased {
        system: &system,
        basis,
    })
    .unwrap();
    assert_eq!(result.termination, Termination::Converged);
    assert_eq!(result.iterations, iterations);
    let distance = result
        .q
        .theta
        .iter()
        .zip(&expected)
        .fold(0.0f64, |d, (a, b)| d.max((a - b).abs()));
    assert!(distance <= 1e-12, "θ differs from Alg. 8.1 by {distance}");
}

#[test]
fn fuzzy_q_iteration_gives_the_same_bits_on_any_number_of_threads() {
    let system = motor();
    // More than one block of 4096 centres, so the sweep really splits.
    let basis = grid(&[101, 51]);
    let run = |threads: usize, parallelism: Parallelism| {
        let problem = ModelBased {
            system: &system,
            basis: basis.clone(),
        };
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                FuzzyQIteration {
                    tolerance: 1e-6,
                    parallelism,
                    ..FuzzyQIteration::default()
                }
                .solve(&problem)
                .unwrap()
            })
    };
    let bits = |theta: &[f64]| theta.iter().map(|v| v.to_bits()).collect::<Vec<u64>>();
    let sequential = run(1, Parallelism::Sequential);
    let one = run(1, Parallelism::Rayon);
    let two = run(2, Parallelism::Rayon);
    assert_eq!(bits(&sequential.q.theta), bits(&one.q.theta));
    assert_eq!(bits(&sequential.q.theta), bits(&two.q.theta));
    assert_eq!(sequential.residuals, two.residuals);
}
