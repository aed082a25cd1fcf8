//! Fitted Q-iteration with extra-trees (Alg. 8.2): the fused fit, in which the next states go
//! down the trees as they grow, gives the Q-function of the plain loop of separate fits and
//! batch predictions, bit for bit.

use super::{Batch, FittedQIteration};
use crate::approx::nonparametric::{ExtraTrees, ExtraTreesSettings};
use crate::approx::{QRegressor, StateActions};
use crate::data::Samples;
use crate::random::seeded;
use crate::solver::Solver;
use rand::RngExt;

/// `n` uniform points of `[−2, 2]²` and the Rosenbrock-like targets.
fn sample(n: usize, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let mut rng = seeded(seed);
    let states: Vec<f64> = (0..2 * n).map(|_| rng.random_range(-2.0..2.0)).collect();
    let targets = states
        .chunks(2)
        .map(|x| (1.0 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2))
        .collect();
    (states, targets)
}

#[test]
fn fitted_q_iteration_with_trees_is_the_plain_loop() {
    let (states, rewards) = sample(600, 8);
    let (next, _) = sample(600, 9);
    let mut samples = Samples::with_dimension(2);
    for i in 0..600 {
        let x = &states[2 * i..2 * i + 2];
        let y = &next[2 * i..2 * i + 2];
        samples.push(x, i % 3, -rewards[i] / 1000.0, y, i % 17 == 5);
    }
    let settings = ExtraTreesSettings {
        trees: 7,
        min_samples_split: 5,
        ..ExtraTreesSettings::default()
    };
    let trees = ExtraTrees::new(settings, 2, 3)
        .unwrap()
        .with_min_samples_leaf(2)
        .unwrap();
    let fqi = FittedQIteration {
        tolerance: 0.0,
        max_iterations: 5,
        oscillation_window: 0,
        smoother_shortcut: true,
    };
    let result = fqi
        .solve(&Batch::new(&samples, 0.9, trees.clone()))
        .unwrap();
    assert_eq!(result.iterations, 5);
    // The loop of Alg. 8.2 with separate fits and predictions.
    let inputs = StateActions {
        dimension: 2,
        states: samples.states.clone(),
        actions: samples.actions.clone(),
    };
    let mut q = trees;
    let mut targets: Vec<f64> = samples.rewards.clone();
    let mut values = vec![0.0; 600 * 3];
    for iteration in 0..5 {
        if iteration > 0 {
            q.q_values_batch(&samples.next_states, &mut values);
            for (i, target) in targets.iter_mut().enumerate() {
                let best = crate::numeric::max(&values[3 * i..3 * i + 3]);
                *target = if samples.terminal[i] {
                    samples.rewards[i]
                } else {
                    samples.rewards[i] + 0.9 * best
                };
            }
        }
        q.fit(&inputs, &targets).unwrap();
    }
    assert_eq!(result.q, q);
}
