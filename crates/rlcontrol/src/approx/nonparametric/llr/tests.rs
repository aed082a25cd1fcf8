//! Unit tests of the local fit: the QR workspace against faer's own least-squares solver, the
//! smoother weights against the queries, the rank test and the reuse of the buffers.

use super::qr::PivotedQr;
use super::*;
use crate::random::seeded;
use faer::linalg::solvers::SolveLstsq;
use rand::RngExt;

/// Fills and factors an `m × n` problem in `qr`; returns the matrix that was factored.
fn factor_random(qr: &mut PivotedQr, m: usize, n: usize, seed: u64) -> (faer::Mat<f64>, bool) {
    let mut rng = seeded(seed);
    let a = faer::Mat::<f64>::from_fn(m, n, |_, _| rng.random_range(-1.0..1.0));
    let mut view = qr.matrix(m, n, m);
    view.copy_from(a.as_ref());
    let full_rank = qr.factor(1e-8);
    (a, full_rank)
}

#[test]
fn solve_and_coefficient_weights_agree_with_a_fresh_least_squares_solve() {
    let mut qr = PivotedQr::default();
    for (m, n) in [(3, 3), (10, 3), (40, 4), (200, 5), (7, 1)] {
        let (a, full_rank) = factor_random(&mut qr, m, n, m as u64);
        assert!(full_rank);
        let mut rng = seeded(100 + m as u64);
        let b: Vec<f64> = (0..m).map(|_| rng.random_range(-1.0..1.0)).collect();
        let expected = a
            .col_piv_qr()
            .solve_lstsq(&faer::Mat::<f64>::from_fn(m, 1, |i, _| b[i]));
        qr.rhs().copy_from_slice(&b);
        let beta = qr.solve().to_vec();
        for j in 0..n {
            assert!((beta[j] - expected[(j, 0)]).abs() < 1e-10, "{m}×{n}, β_{j}");
            // β_j as weights over b, from the same factorization.
            let w = qr.coefficient_weights(j);
            let beta_j: f64 = w.iter().zip(&b).map(|(w, b)| w * b).sum();
            assert!(
                (beta_j - beta[j]).abs() < 1e-10,
                "{m}×{n}, weights of β_{j}"
            );
        }
    }
}

#[test]
fn rank_deficient_matrices_are_detected() {
    let mut qr = PivotedQr::default();
    // Third column = first + second: rank 2.
    let mut a = qr.matrix(6, 3, 6);
    for i in 0..6 {
        let (x, y) = (i as f64, (i * i) as f64);
        a[(i, 0)] = x;
        a[(i, 1)] = y;
        a[(i, 2)] = x + y;
    }
    assert!(!qr.factor(1e-8));
    // A zero column.
    let mut a = qr.matrix(4, 2, 4);
    for i in 0..4 {
        a[(i, 0)] = 1.0;
        a[(i, 1)] = 0.0;
    }
    assert!(!qr.factor(1e-8));
    // Full rank again in the same buffers.
    assert!(factor_random(&mut qr, 5, 2, 3).1);
}

/// A random memory of `n` samples in `D` dimensions and `actions` actions, fitted.
fn random_llr(n: usize, dimension: usize, k: usize, actions: usize, seed: u64) -> Llr {
    let mut rng = seeded(seed);
    let states: Vec<f64> = (0..n * dimension)
        .map(|_| rng.random_range(-1.0..1.0))
        .collect();
    let inputs = StateActions {
        dimension,
        actions: (0..n).map(|_| rng.random_range(0..actions)).collect(),
        states,
    };
    let targets: Vec<f64> = (0..n)
        .map(|i| {
            let x = inputs.state(i);
            x.iter().map(|v| v.sin()).sum::<f64>() + inputs.actions[i] as f64
        })
        .collect();
    let mut llr = Llr::new(LlrSettings::new(k, vec![1.0; dimension], actions)).unwrap();
    llr.fit(&inputs, &targets).unwrap();
    llr
}

#[test]
fn smoother_weights_reproduce_the_queries() {
    for (dimension, k) in [(1, 2), (2, 5), (2, 10), (3, 40)] {
        let llr = random_llr(300, dimension, k, 2, k as u64);
        let mut scratch = LlrScratch::default();
        let mut weights = Vec::new();
        let mut rng = seeded(7);
        for _ in 0..50 {
            let x: Vec<f64> = (0..dimension)
                .map(|_| rng.random_range(-1.5..1.5))
                .collect();
            for action in 0..2 {
                let (value, how) = llr.query(&x, action, &mut scratch);
                let kind = llr.query_weights(&x, action, &mut scratch, &mut weights);
                assert_eq!(kind, how);
                assert_eq!(weights.len(), k);
                let total: f64 = weights.iter().map(|w| w.1).sum();
                assert!((total - 1.0).abs() < 1e-12, "weights sum to {total}");
                let values: Vec<f64> = weights
                    .iter()
                    .map(|&(i, _)| llr.value(i as usize).unwrap())
                    .collect();
                let (low, high) = local_fit::range(values.iter().copied());
                // The prediction is the weighted sum clipped to the neighbours' range.
                let combined: f64 = weights
                    .iter()
                    .zip(&values)
                    .map(|(&(_, w), q)| w * q)
                    .sum::<f64>()
                    .clamp(low, high);
                assert!(
                    low <= value && value <= high,
                    "{value} outside [{low}, {high}]"
                );
                assert!(
                    (combined - value).abs() < 1e-10 * value.abs().max(1.0),
                    "D = {dimension}, K = {k}: {combined} vs {value}"
                );
            }
        }
    }
}

#[test]
fn collinear_neighbours_give_the_mean_with_uniform_weights() {
    // Samples on the line x_2 = x_1 in 2-D: every local system is rank deficient.
    let states: Vec<f64> = (0..10).flat_map(|i| [i as f64, i as f64]).collect();
    let inputs = StateActions {
        dimension: 2,
        actions: vec![0; 10],
        states,
    };
    let targets: Vec<f64> = (0..10).map(|i| (i * i) as f64).collect();
    let mut llr = Llr::new(LlrSettings::new(4, vec![1.0, 1.0], 1)).unwrap();
    llr.fit(&inputs, &targets).unwrap();
    let mut scratch = LlrScratch::default();
    let (value, how) = llr.query(&[0.2, -0.1], 0, &mut scratch);
    assert_eq!(how, LocalFit::Mean);
    assert_eq!(value, (0.0 + 1.0 + 4.0 + 9.0) / 4.0);
    let mut weights = Vec::new();
    assert_eq!(
        llr.query_weights(&[0.2, -0.1], 0, &mut scratch, &mut weights),
        LocalFit::Mean
    );
    assert_eq!(weights, vec![(0, 0.25), (1, 0.25), (2, 0.25), (3, 0.25)]);
    // No samples of an action: no weights.
    assert_eq!(
        llr.query_weights(&[0.0, 0.0], 1, &mut scratch, &mut weights),
        LocalFit::NoSamples
    );
    assert!(weights.is_empty());
}

#[test]
fn buffers_are_sized_once_for_the_largest_k_of_the_memory() {
    let llr = random_llr(500, 2, 12, 1, 3);
    let mut scratch = LlrScratch::default();
    llr.query(&[0.0, 0.0], 0, &mut scratch);
    let sized = format!("{:?}", scratch.qr);
    let mut weights = Vec::with_capacity(12);
    for i in 0..100 {
        let x = [-1.2 + 0.024 * i as f64, 0.5];
        llr.query(&x, 0, &mut scratch);
        llr.query_weights(&x, 0, &mut scratch, &mut weights);
    }
    assert_eq!(format!("{:?}", scratch.qr), sized);
    // A clone is an independent, equally sized workspace.
    let mut copy = scratch.clone();
    assert_eq!(
        llr.query(&[0.3, 0.3], 0, &mut copy),
        llr.query(&[0.3, 0.3], 0, &mut scratch)
    );
}
