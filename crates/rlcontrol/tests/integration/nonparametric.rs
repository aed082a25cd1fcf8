//! Nonparametric regressors (SPEC §7): local linear regression and extremely randomized trees —
//! exactness on affine / piecewise constant functions, the documented fallbacks, bit-identical
//! results for any thread count, allocation-free queries, a cross-check with smartcore's
//! extra-trees, the Rosenbrock reference of Ex. 7.1–7.2, and errors naming bad settings.

use rand::RngExt;
use rlcontrol::Error;
use rlcontrol::approx::nonparametric::{
    ExtraTrees, ExtraTreesRegressor, ExtraTreesSettings, Forest, Llr, LlrRegressor, LlrScratch,
    LlrSettings, LocalFit,
};
use rlcontrol::approx::{QApproximator, QRegressor, StateActions};
use rlcontrol::random::{Rng, derive_seed, seeded};

use crate::support::allocations;

/// `n` uniform points of the box `[low, high]`, row-major.
fn uniform(rng: &mut Rng, n: usize, low: &[f64], high: &[f64]) -> Vec<f64> {
    (0..n)
        .flat_map(|_| {
            low.iter()
                .zip(high)
                .map(|(l, h)| l + (h - l) * rng.random::<f64>())
                .collect::<Vec<_>>()
        })
        .collect()
}

fn setting_name(error: &Error) -> &str {
    match error {
        Error::InvalidSetting { name, .. } => name,
        other => panic!("expected an invalid-setting error, got {other:?}"),
    }
}

/// Three affine functions of `x ∈ R²`, one per action.
fn affine(x: &[f64], action: usize) -> f64 {
    match action {
        0 => 1.5 + 2.0 * x[0] - 3.0 * x[1],
        1 => -4.0 - 0.5 * x[0] + 7.0 * x[1],
        _ => 10.0 + 0.25 * x[0],
    }
}

#[test]
fn llr_reproduces_affine_functions_per_action() {
    let mut rng = seeded(11);
    let n = 300;
    let states = uniform(&mut rng, n, &[-2.0, -1.5], &[2.0, 1.5]);
    let actions: Vec<usize> = (0..n).map(|_| rng.random_range(0..3)).collect();
    let inputs = StateActions {
        dimension: 2,
        states,
        actions,
    };
    let targets: Vec<f64> = (0..n)
        .map(|i| affine(inputs.state(i), inputs.actions[i]))
        .collect();
    // The plain affine fit (no clip): it extrapolates affine functions exactly.
    let settings = LlrSettings::new(5, vec![1.0 / 2.0, 1.0 / 1.5], 3).with_clip(false);
    let mut llr = Llr::new(settings.clone()).unwrap();
    llr.fit(&inputs, &targets).unwrap();
    let mut clipped = Llr::new(settings.with_clip(true)).unwrap();
    clipped.fit(&inputs, &targets).unwrap();
    assert_eq!(llr.len(), n);
    assert_eq!(
        (0..3).map(|j| llr.samples_of(j)).sum::<usize>(),
        n,
        "every sample is in its action's memory"
    );
    let mut scratch = LlrScratch::default();
    let mut q = [0.0; 3];
    // Inside and well outside the sample cloud [−2,2]×[−1.5,1.5].
    let queries = uniform(&mut rng, 500, &[-8.0, -6.0], &[8.0, 6.0]);
    let mut worst: f64 = 0.0;
    for x in queries.chunks(2) {
        llr.q_values(x, &mut scratch, &mut q);
        for (j, &value) in q.iter().enumerate() {
            worst = worst.max((value - affine(x, j)).abs());
            assert_eq!(llr.query(x, j, &mut scratch), (value, LocalFit::Affine));
        }
    }
    println!("LLR, affine Q per action: largest error {worst:.3e}");
    assert!(worst < 1e-9, "largest error {worst:e}");
    // Clipped (the default), far outside the cloud the prediction stops at the neighbours'
    // largest or smallest value; inside the cloud it is the affine value wherever that lies
    // within the neighbours' range (the brute-force test below checks the values).
    let (mut inside, mut stopped) = (0, 0);
    for x in queries.chunks(2) {
        for j in 0..3 {
            let plain = llr.query(x, j, &mut scratch).0;
            let value = clipped.query(x, j, &mut scratch).0;
            if value == plain {
                inside += 1;
            } else {
                stopped += 1;
            }
        }
    }
    assert!(
        inside > 0 && stopped > 0,
        "{inside} unchanged, {stopped} clipped"
    );
}

#[test]
fn llr_scalar_regressor_reproduces_an_affine_function_and_uses_what_it_has() {
    let g = |x: &[f64]| 3.0 - x[0] + 0.5 * x[1];
    let mut rng = seeded(12);
    let states = uniform(&mut rng, 4, &[0.0, 0.0], &[1.0, 1.0]);
    let targets: Vec<f64> = states.chunks(2).map(g).collect();
    // K = 5 (or absurdly large) but only 4 samples: the fit uses all 4 (3 suffice for an affine
    // model in 2-D).
    for k in [5, 1 << 40] {
        let plain = LlrSettings::new(k, vec![1.0, 1.0], 1).with_clip(false);
        let mut llr = LlrRegressor::with_settings(plain).unwrap();
        llr.fit(&states, &targets).unwrap();
        let mut scratch = LlrScratch::default();
        for x in uniform(&mut rng, 50, &[-3.0, -3.0], &[3.0, 3.0]).chunks(2) {
            let (value, how) = llr.query(x, &mut scratch);
            assert_eq!(how, LocalFit::Affine);
            assert!((value - g(x)).abs() < 1e-9);
        }
    }
}

/// Indices of the `k` samples nearest to `x` under `‖W (x − x')‖`, ties broken by index.
fn nearest(states: &[f64], weights: &[f64], x: &[f64], k: usize) -> Vec<usize> {
    let d = weights.len();
    let mut order: Vec<(f64, usize)> = states
        .chunks(d)
        .enumerate()
        .map(|(i, s)| {
            let distance = s
                .iter()
                .zip(x)
                .zip(weights)
                .map(|((a, b), w)| (w * (a - b)).powi(2))
                .sum::<f64>();
            (distance, i)
        })
        .collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    order.into_iter().take(k).map(|(_, i)| i).collect()
}

#[test]
fn llr_singular_local_systems_fall_back_to_the_mean_of_the_neighbours() {
    let mut scratch = LlrScratch::default();
    // All neighbours identical: ten copies of one point; K = 5 takes the first five (ties by index).
    let states = [0.3, -0.7].repeat(10);
    let targets: Vec<f64> = (1..=10).map(f64::from).collect();
    let mut llr = LlrRegressor::new(5, vec![1.0, 2.0]).unwrap();
    llr.fit(&states, &targets).unwrap();
    for x in [[0.3, -0.7], [5.0, 5.0], [-1.0, 0.2]] {
        let (value, how) = llr.query(&x, &mut scratch);
        assert_eq!(how, LocalFit::Mean);
        assert_eq!(value, 3.0, "mean of q_1..q_5");
    }

    // Collinear samples (on x_2 = 2 x_1 − 1): the local system has rank 2 < D + 1 = 3.
    let weights = vec![0.5, 1.0 / 1.5];
    let mut rng = seeded(13);
    let states: Vec<f64> = (0..40)
        .flat_map(|_| {
            let t = rng.random::<f64>() * 4.0 - 2.0;
            [t, 2.0 * t - 1.0]
        })
        .collect();
    let targets: Vec<f64> = states.chunks(2).map(|x| x[0] * x[0] - x[1]).collect();
    let k = 6;
    let mut llr = LlrRegressor::new(k, weights.clone()).unwrap();
    llr.fit(&states, &targets).unwrap();
    for x in uniform(&mut rng, 30, &[-3.0, -3.0], &[3.0, 3.0]).chunks(2) {
        let (value, how) = llr.query(x, &mut scratch);
        let expected = nearest(&states, &weights, x, k)
            .iter()
            .map(|&i| targets[i])
            .sum::<f64>()
            / k as f64;
        assert!(value.is_finite());
        assert_eq!(how, LocalFit::Mean);
        assert!((value - expected).abs() <= 1e-12 * expected.abs().max(1.0));
    }

    // Fewer samples than D + 1: two samples in 2-D.
    let mut llr = LlrRegressor::new(5, vec![1.0, 1.0]).unwrap();
    llr.fit(&[0.0, 0.0, 1.0, 1.0], &[2.0, 4.0]).unwrap();
    assert_eq!(llr.query(&[7.0, -2.0], &mut scratch), (3.0, LocalFit::Mean));

    // An action without samples: Q = 0.
    let mut q = Llr::new(LlrSettings::new(3, vec![1.0], 2)).unwrap();
    let inputs = StateActions {
        dimension: 1,
        states: vec![0.0, 1.0, 2.0],
        actions: vec![0, 0, 0],
    };
    q.fit(&inputs, &[1.0, 2.0, 3.0]).unwrap();
    assert_eq!(q.query(&[0.5], 1, &mut scratch), (0.0, LocalFit::NoSamples));
    let mut out = [f64::NAN; 2];
    // At 10 the affine fit of q = x + 1 gives 11, beyond every neighbour: clipped to 3.
    q.q_values(&[10.0], &mut scratch, &mut out);
    assert!((out[0] - 3.0).abs() < 1e-12 && out[1] == 0.0, "{out:?}");
    let mut plain = Llr::new(LlrSettings::new(3, vec![1.0], 2).with_clip(false)).unwrap();
    plain.fit(&inputs, &[1.0, 2.0, 3.0]).unwrap();
    plain.q_values(&[10.0], &mut scratch, &mut out);
    assert!((out[0] - 11.0).abs() < 1e-9 && out[1] == 0.0);
    // An unfitted memory is Q = 0 everywhere.
    let empty = Llr::new(LlrSettings::new(3, vec![1.0], 2)).unwrap();
    empty.q_values(&[0.5], &mut scratch, &mut out);
    assert_eq!(out, [0.0, 0.0]);
}

#[test]
fn llr_set_values_equals_a_fit_with_the_same_inputs() {
    let mut rng = seeded(14);
    let n = 400;
    let inputs = StateActions {
        dimension: 2,
        states: uniform(&mut rng, n, &[-1.0, -1.0], &[1.0, 1.0]),
        actions: (0..n).map(|_| rng.random_range(0..2)).collect(),
    };
    let first: Vec<f64> = (0..n).map(|_| rng.random::<f64>()).collect();
    let second: Vec<f64> = (0..n)
        .map(|i| inputs.state(i)[0].sin() * 5.0 + rng.random::<f64>())
        .collect();
    let settings = LlrSettings::new(7, vec![1.0, 1.0], 2);
    let mut updated = Llr::new(settings.clone()).unwrap();
    updated.fit(&inputs, &first).unwrap();
    updated.set_values(&second).unwrap();
    let mut fresh = Llr::new(settings.clone()).unwrap();
    fresh.fit(&inputs, &second).unwrap();
    // A second fit with the same inputs only replaces the values.
    let mut refitted = Llr::new(settings).unwrap();
    refitted.fit(&inputs, &first).unwrap();
    refitted.fit(&inputs, &second).unwrap();
    assert_eq!(updated, fresh);
    assert_eq!(refitted, fresh);
    assert_eq!(updated.value(17), Some(second[17]));
    let mut scratch = LlrScratch::default();
    let (mut a, mut b) = ([0.0; 2], [0.0; 2]);
    for x in uniform(&mut rng, 200, &[-1.5, -1.5], &[1.5, 1.5]).chunks(2) {
        updated.q_values(x, &mut scratch, &mut a);
        fresh.q_values(x, &mut scratch, &mut b);
        assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits));
    }
}

#[test]
fn queries_allocate_nothing() {
    let mut rng = seeded(15);
    let n = 2000;
    let inputs = StateActions {
        dimension: 2,
        states: uniform(&mut rng, n, &[-1.0, -1.0], &[1.0, 1.0]),
        actions: (0..n).map(|_| rng.random_range(0..3)).collect(),
    };
    let targets: Vec<f64> = (0..n).map(|i| inputs.state(i)[0].cos()).collect();
    let mut llr = Llr::new(LlrSettings::new(10, vec![1.0, 1.0], 3)).unwrap();
    llr.fit(&inputs, &targets).unwrap();
    let mut trees = ExtraTrees::new(ExtraTreesSettings::default(), 2, 3).unwrap();
    trees.fit(&inputs, &targets).unwrap();
    let queries = uniform(&mut rng, 300, &[-2.0, -2.0], &[2.0, 2.0]);
    let mut scratch = LlrScratch::default();
    let mut q = [0.0; 3];
    llr.q_values(&queries[..2], &mut scratch, &mut q); // grows the buffers once
    let before = allocations();
    let mut total = 0.0;
    for x in queries.chunks(2) {
        llr.q_values(x, &mut scratch, &mut q);
        total += q.iter().sum::<f64>();
        trees.q_values(x, &mut (), &mut q);
        total += q.iter().sum::<f64>();
    }
    assert_eq!(allocations() - before, 0, "queries allocated");
    assert!(total.is_finite());
}

/// A piecewise constant function of one input.
fn steps(x: f64) -> f64 {
    if x < 0.3 {
        1.0
    } else if x < 0.7 {
        -2.0
    } else {
        5.0
    }
}

#[test]
fn extra_trees_fit_a_piecewise_constant_function_exactly_with_n_min_2() {
    let mut rng = seeded(16);
    let n = 200;
    let states: Vec<f64> = (0..n).map(|_| rng.random::<f64>()).collect();
    let targets: Vec<f64> = states.iter().map(|&x| steps(x)).collect();
    let settings = ExtraTreesSettings {
        trees: 20,
        min_samples_split: 2,
        max_features: None,
        seed: 3,
    };
    let mut trees = ExtraTreesRegressor::new(settings, 1).unwrap();
    trees.fit(&states, &targets).unwrap();
    // Every leaf is pure: exact at the samples ...
    for (&x, &y) in states.iter().zip(&targets) {
        assert_eq!(trees.predict(&[x]), y);
    }
    // ... and anywhere between two neighbouring samples of the same piece, or beyond the ends.
    let mut sorted = states.clone();
    sorted.sort_by(f64::total_cmp);
    for pair in sorted.windows(2) {
        if steps(pair[0]) == steps(pair[1]) {
            let middle = 0.5 * (pair[0] + pair[1]);
            assert_eq!(trees.predict(&[middle]), steps(pair[0]));
        }
    }
    assert_eq!(trees.predict(&[-3.0]), 1.0);
    assert_eq!(trees.predict(&[4.0]), 5.0);
    assert_eq!(trees.forest().num_trees(), 20);
}

#[test]
fn extra_trees_predictions_lie_within_the_range_of_the_targets() {
    let mut rng = seeded(17);
    let n = 300;
    let states = uniform(&mut rng, n, &[0.0, 0.0, 0.0], &[1.0, 1.0, 1.0]);
    let targets: Vec<f64> = (0..n).map(|_| 0.1 + rng.random::<f64>() * 0.2).collect();
    let (low, high) = targets
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &y| {
            (l.min(y), h.max(y))
        });
    for min_split in [2, 5, 50] {
        for attributes in [Some(1), Some(2), None] {
            let settings = ExtraTreesSettings {
                trees: 10,
                min_samples_split: min_split,
                max_features: attributes,
                seed: 4,
            };
            let mut trees = ExtraTreesRegressor::new(settings, 3).unwrap();
            trees.fit(&states, &targets).unwrap();
            for x in uniform(&mut rng, 200, &[-1.0, -1.0, -1.0], &[2.0, 2.0, 2.0]).chunks(3) {
                let y = trees.predict(x);
                assert!((low..=high).contains(&y), "{y} outside [{low}, {high}]");
            }
        }
    }
    // All outputs equal: a single leaf per tree holding exactly that value.
    let mut trees = ExtraTreesRegressor::new(ExtraTreesSettings::default(), 3).unwrap();
    trees.fit(&states, &vec![0.1; n]).unwrap();
    assert_eq!(trees.forest().num_nodes(), 50);
    assert_eq!(trees.predict(&[0.5, 0.5, 0.5]), 0.1);
}

fn fit_q_trees(seed: u64) -> (ExtraTrees, Vec<u64>) {
    let mut rng = seeded(18);
    let n = 1500;
    let inputs = StateActions {
        dimension: 2,
        states: uniform(&mut rng, n, &[-1.0, -1.0], &[1.0, 1.0]),
        actions: (0..n).map(|_| rng.random_range(0..3)).collect(),
    };
    let targets: Vec<f64> = (0..n)
        .map(|i| {
            let x = inputs.state(i);
            (3.0 * x[0]).sin() * x[1] + inputs.actions[i] as f64 + 0.1 * rng.random::<f64>()
        })
        .collect();
    let settings = ExtraTreesSettings {
        trees: 30,
        min_samples_split: 2,
        max_features: Some(1),
        seed,
    };
    let mut trees = ExtraTrees::new(settings, 2, 3).unwrap();
    trees.fit(&inputs, &targets).unwrap();
    let mut q = [0.0; 3];
    let mut bits = Vec::new();
    for x in uniform(&mut seeded(19), 400, &[-1.2, -1.2], &[1.2, 1.2]).chunks(2) {
        trees.q_values(x, &mut (), &mut q);
        bits.extend(q.map(f64::to_bits));
    }
    (trees, bits)
}

#[test]
fn extra_trees_are_bit_identical_for_any_thread_count() {
    let pool = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
    };
    let (one, bits_one) = pool(1).install(|| fit_q_trees(5));
    let (four, bits_four) = pool(4).install(|| fit_q_trees(5));
    assert_eq!(one, four);
    assert_eq!(bits_one, bits_four);
    let (_, other_seed) = pool(4).install(|| fit_q_trees(6));
    assert_ne!(bits_one, other_seed, "another seed grows other trees");
}

#[test]
fn extra_trees_q_grows_each_action_like_a_scalar_regressor_with_a_derived_seed() {
    let (q, _) = fit_q_trees(7);
    let mut rng = seeded(18);
    let n = 1500;
    let states = uniform(&mut rng, n, &[-1.0, -1.0], &[1.0, 1.0]);
    let actions: Vec<usize> = (0..n).map(|_| rng.random_range(0..3)).collect();
    let targets: Vec<f64> = (0..n)
        .map(|i| {
            let x = &states[2 * i..2 * i + 2];
            (3.0 * x[0]).sin() * x[1] + actions[i] as f64 + 0.1 * rng.random::<f64>()
        })
        .collect();
    for j in 0..3 {
        let (mut s, mut t) = (Vec::new(), Vec::new());
        for i in (0..n).filter(|&i| actions[i] == j) {
            s.extend_from_slice(&states[2 * i..2 * i + 2]);
            t.push(targets[i]);
        }
        let settings = ExtraTreesSettings {
            seed: derive_seed(7, j as u64),
            ..q.settings().clone()
        };
        let forest = Forest::grow(&settings, 2, &s, &t).unwrap();
        assert_eq!(q.forest(j), Some(&forest));
    }
    // An action without samples predicts 0.
    let mut sparse = ExtraTrees::new(ExtraTreesSettings::default(), 1, 2).unwrap();
    let inputs = StateActions {
        dimension: 1,
        states: vec![0.0, 1.0],
        actions: vec![1, 1],
    };
    sparse.fit(&inputs, &[3.0, 3.0]).unwrap();
    let mut out = [f64::NAN; 2];
    sparse.q_values(&[0.5], &mut (), &mut out);
    assert_eq!(out, [0.0, 3.0]);
}

fn smooth(x: &[f64]) -> f64 {
    (1.5 * x[0]).sin() + 0.5 * x[1] * x[1]
}

#[test]
fn extra_trees_cross_check_with_smartcore() {
    use smartcore::ensemble::extra_trees_regressor::{
        ExtraTreesRegressor as SmartExtraTrees, ExtraTreesRegressorParameters,
    };
    use smartcore::linalg::basic::matrix::DenseMatrix;

    let mut rng = seeded(20);
    let n = 500;
    let states = uniform(&mut rng, n, &[-2.0, -2.0], &[2.0, 2.0]);
    let targets: Vec<f64> = states.chunks(2).map(smooth).collect();
    let grid: Vec<f64> = (0..41)
        .flat_map(|i| (0..41).flat_map(move |j| [-2.0 + 0.1 * i as f64, -2.0 + 0.1 * j as f64]))
        .collect();
    let truth: Vec<f64> = grid.chunks(2).map(smooth).collect();
    let mse = |predictions: &[f64]| {
        predictions
            .iter()
            .zip(&truth)
            .map(|(p, t)| (p - t) * (p - t))
            .sum::<f64>()
            / truth.len() as f64
    };
    let mean = truth.iter().sum::<f64>() / truth.len() as f64;
    let variance = truth.iter().map(|t| (t - mean).powi(2)).sum::<f64>() / truth.len() as f64;

    let settings = ExtraTreesSettings {
        trees: 50,
        min_samples_split: 2,
        max_features: Some(2),
        seed: 1,
    };
    let mut ours = ExtraTreesRegressor::new(settings, 2).unwrap();
    ours.fit(&states, &targets).unwrap();
    let our_predictions: Vec<f64> = grid.chunks(2).map(|x| ours.predict(x)).collect();
    let our_mse = mse(&our_predictions);

    let rows: Vec<Vec<f64>> = states.chunks(2).map(<[f64]>::to_vec).collect();
    let x = DenseMatrix::from_2d_vec(&rows).unwrap();
    let parameters = ExtraTreesRegressorParameters::default()
        .with_n_trees(50)
        .with_m(2)
        .with_min_samples_split(2)
        .with_seed(1);
    let theirs = SmartExtraTrees::fit(&x, &targets, parameters).unwrap();
    let grid_rows: Vec<Vec<f64>> = grid.chunks(2).map(<[f64]>::to_vec).collect();
    let their_predictions: Vec<f64> = theirs
        .predict(&DenseMatrix::from_2d_vec(&grid_rows).unwrap())
        .unwrap();
    let their_mse = mse(&their_predictions);
    println!(
        "extra-trees on sin(1.5 x1) + x2²/2, 500 samples, 41×41 grid: MSE rlcontrol {our_mse:.5}, \
         smartcore {their_mse:.5} (variance of g {variance:.3})"
    );
    assert!(our_mse < 0.05 * variance && their_mse < 0.05 * variance);
    assert!(our_mse < 2.0 * their_mse && their_mse < 2.0 * our_mse);
}

/// The slightly modified Rosenbrock function of Ex. 7.1.
fn rosenbrock(x: &[f64]) -> f64 {
    (1.0 - x[0]).powi(2) + 100.0 * ((x[1] + 1.5) - x[0] * x[0]).powi(2)
}

/// MSE on the 31×31 grid of `[−2,2]×[−1.5,1.5]` of LLR (K = 5, `W = diag(1/2, 1/1.5)`) fitted
/// to 200 uniform samples drawn with `seed`, and the number of grid points that fell back to
/// the mean.
fn rosenbrock_llr_mse(seed: u64) -> (f64, usize) {
    let mut rng = seeded(seed);
    let states = uniform(&mut rng, 200, &[-2.0, -1.5], &[2.0, 1.5]);
    let targets: Vec<f64> = states.chunks(2).map(rosenbrock).collect();
    let mut llr = LlrRegressor::new(5, vec![1.0 / 2.0, 1.0 / 1.5]).unwrap();
    llr.fit(&states, &targets).unwrap();
    let mut scratch = LlrScratch::default();
    let (mut squared, mut means) = (0.0, 0);
    for x in rosenbrock_grid().chunks(2) {
        let (value, how) = llr.query(x, &mut scratch);
        means += usize::from(how == LocalFit::Mean);
        squared += (value - rosenbrock(x)).powi(2);
    }
    (squared / 961.0, means)
}

/// The 31×31 grid of `[−2,2]×[−1.5,1.5]`, row-major.
fn rosenbrock_grid() -> Vec<f64> {
    (0..31)
        .flat_map(|i| {
            (0..31).flat_map(move |j| [-2.0 + 4.0 * i as f64 / 30.0, -1.5 + 3.0 * j as f64 / 30.0])
        })
        .collect()
}

/// LLR by brute force: the K nearest samples by sorting all distances, then faer's Householder
/// QR least-squares solve of `[x'ᵀ, 1] β ≈ q` in unscaled, uncentred coordinates; with the
/// neighbours' smallest and largest value.
fn brute_force_llr(
    states: &[f64],
    targets: &[f64],
    weights: &[f64],
    k: usize,
    x: &[f64],
) -> (f64, f64, f64) {
    use faer::linalg::solvers::SolveLstsq;
    let d = weights.len();
    let neighbours = nearest(states, weights, x, k);
    let a = faer::Mat::<f64>::from_fn(neighbours.len(), d + 1, |r, c| {
        if c < d {
            states[neighbours[r] * d + c]
        } else {
            1.0
        }
    });
    let b = faer::Mat::<f64>::from_fn(neighbours.len(), 1, |r, _| targets[neighbours[r]]);
    let beta = a.qr().solve_lstsq(&b);
    let value = (0..d).map(|c| beta[(c, 0)] * x[c]).sum::<f64>() + beta[(d, 0)];
    let values = neighbours.iter().map(|&i| targets[i]);
    let low = values.clone().fold(f64::INFINITY, f64::min);
    let high = values.fold(f64::NEG_INFINITY, f64::max);
    (value, low, high)
}

#[test]
fn llr_agrees_with_a_brute_force_implementation_on_rosenbrock() {
    let mut rng = seeded(21);
    let weights = vec![1.0 / 2.0, 1.0 / 1.5];
    let states = uniform(&mut rng, 200, &[-2.0, -1.5], &[2.0, 1.5]);
    let targets: Vec<f64> = states.chunks(2).map(rosenbrock).collect();
    let mut worst: f64 = 0.0;
    let mut clipped = 0;
    for k in [3, 5, 12] {
        let mut llr = LlrRegressor::new(k, weights.clone()).unwrap();
        llr.fit(&states, &targets).unwrap();
        let plain = LlrSettings::new(k, weights.clone(), 1).with_clip(false);
        let mut plain = LlrRegressor::with_settings(plain).unwrap();
        plain.fit(&states, &targets).unwrap();
        let mut scratch = LlrScratch::default();
        let mut queries = rosenbrock_grid();
        queries.extend(uniform(&mut rng, 300, &[-3.0, -2.5], &[3.0, 2.5]));
        for x in queries.chunks(2) {
            let (affine, low, high) = brute_force_llr(&states, &targets, &weights, k, x);
            // The plain fit is the affine one; the default clips it to [low, high].
            for (value, how, expected) in [
                (plain.query(x, &mut scratch), "plain", affine),
                (
                    llr.query(x, &mut scratch),
                    "clipped",
                    affine.clamp(low, high),
                ),
            ] {
                assert_eq!(value.1, LocalFit::Affine);
                let error = (value.0 - expected).abs() / expected.abs().max(1.0);
                worst = worst.max(error);
                assert!(
                    error <= 1e-9,
                    "K = {k}, {how}, x = {x:?}: {value:?} vs {expected}"
                );
            }
            clipped += usize::from(!(low..=high).contains(&affine));
        }
    }
    assert!(
        clipped > 0,
        "some affine predictions leave their neighbours' range"
    );
    println!("LLR vs brute force (faer QR) on Rosenbrock: largest relative difference {worst:.2e}");
}

#[test]
fn rosenbrock_reference_with_llr() {
    let seed = 2009;
    let (mse, means) = rosenbrock_llr_mse(seed);
    let mut others: Vec<f64> = (0..20).map(|s| rosenbrock_llr_mse(s).0).collect();
    others.sort_by(f64::total_cmp);
    let mut rng = seeded(seed);
    let states = uniform(&mut rng, 200, &[-2.0, -1.5], &[2.0, 1.5]);
    let targets: Vec<f64> = states.chunks(2).map(rosenbrock).collect();
    let mut trees = ExtraTreesRegressor::new(ExtraTreesSettings::default(), 2).unwrap();
    trees.fit(&states, &targets).unwrap();
    let tree_mse = rosenbrock_grid()
        .chunks(2)
        .map(|x| (trees.predict(x) - rosenbrock(x)).powi(2))
        .sum::<f64>()
        / 961.0;
    println!(
        "Rosenbrock, 200 samples (seed {seed}), 31×31 grid: LLR (K = 5, W = diag(1/2, 1/1.5)) \
         MSE {mse:.1} (literature ≈ 4018; {means} grid points fell back to the mean); \
         over seeds 0..20: min {:.1}, median {:.1}, max {:.1}; \
         extra-trees (M = 50, n_min = 2) MSE {tree_mse:.1}",
        others[0], others[10], others[19]
    );
    // The figure depends on the random samples (and the literature's came from Matlab's
    // generator): only the order of magnitude is checked.
    assert!(
        mse.is_finite() && (400.0..40000.0).contains(&mse),
        "MSE {mse}"
    );
}

#[test]
fn bad_settings_give_errors_naming_the_setting() {
    let llr = |k, weights: Vec<f64>, actions| Llr::new(LlrSettings::new(k, weights, actions));
    assert_eq!(
        setting_name(&llr(0, vec![1.0], 1).unwrap_err()),
        "neighbours"
    );
    assert_eq!(
        setting_name(&llr(3, vec![1.0, -0.5], 1).unwrap_err()),
        "weights"
    );
    assert_eq!(setting_name(&llr(3, vec![0.0], 1).unwrap_err()), "weights");
    assert_eq!(
        setting_name(&llr(3, vec![f64::NAN], 1).unwrap_err()),
        "weights"
    );
    assert_eq!(setting_name(&llr(3, vec![], 1).unwrap_err()), "weights");
    assert_eq!(setting_name(&llr(3, vec![1.0], 0).unwrap_err()), "actions");
    let bad_rcond = LlrSettings {
        rcond: 1.5,
        ..LlrSettings::new(3, vec![1.0], 1)
    };
    assert_eq!(setting_name(&Llr::new(bad_rcond).unwrap_err()), "rcond");
    let e = LlrRegressor::new(0, vec![1.0]).unwrap_err();
    assert_eq!(setting_name(&e), "neighbours");
    assert!(e.to_string().contains("neighbours = 0"), "{e}");

    let trees = |trees, min_split, attributes| {
        ExtraTreesSettings {
            trees,
            min_samples_split: min_split,
            max_features: attributes,
            seed: 0,
        }
        .validate(2)
    };
    assert_eq!(setting_name(&trees(0, 2, None).unwrap_err()), "trees");
    assert_eq!(
        setting_name(&trees(10, 1, None).unwrap_err()),
        "min_samples_split"
    );
    assert_eq!(
        setting_name(&trees(10, 0, None).unwrap_err()),
        "min_samples_split"
    );
    assert_eq!(
        setting_name(&trees(10, 2, Some(0)).unwrap_err()),
        "max_features"
    );
    assert_eq!(
        setting_name(&trees(10, 2, Some(3)).unwrap_err()),
        "max_features"
    );
    assert!(trees(10, 2, Some(2)).is_ok());
    let e = ExtraTrees::new(ExtraTreesSettings::default(), 2, 0).unwrap_err();
    assert_eq!(setting_name(&e), "actions");
    let e = ExtraTreesRegressor::new(ExtraTreesSettings::default(), 0).unwrap_err();
    assert_eq!(setting_name(&e), "dimension");

    // Mismatched lengths, dimensions and action indices in fit.
    let inputs = StateActions {
        dimension: 2,
        states: vec![0.0, 1.0, 2.0, 3.0],
        actions: vec![0, 1],
    };
    let mut q = Llr::new(LlrSettings::new(3, vec![1.0, 1.0], 2)).unwrap();
    assert_eq!(
        setting_name(&q.fit(&inputs, &[1.0]).unwrap_err()),
        "targets"
    );
    assert_eq!(
        setting_name(&q.fit(&inputs, &[1.0, f64::NAN]).unwrap_err()),
        "targets"
    );
    let short = StateActions {
        states: vec![0.0, 1.0, 2.0],
        ..inputs.clone()
    };
    assert_eq!(
        setting_name(&q.fit(&short, &[1.0, 2.0]).unwrap_err()),
        "states"
    );
    let wrong_action = StateActions {
        actions: vec![0, 2],
        ..inputs.clone()
    };
    assert_eq!(
        setting_name(&q.fit(&wrong_action, &[1.0, 2.0]).unwrap_err()),
        "actions"
    );
    let one_dimensional = StateActions {
        dimension: 1,
        states: vec![0.0, 1.0],
        actions: vec![0, 1],
    };
    assert_eq!(
        setting_name(&q.fit(&one_dimensional, &[1.0, 2.0]).unwrap_err()),
        "dimension"
    );
    q.fit(&inputs, &[1.0, 2.0]).unwrap();
    assert_eq!(setting_name(&q.set_values(&[1.0]).unwrap_err()), "targets");
    let mut scalar = LlrRegressor::new(3, vec![1.0, 1.0]).unwrap();
    assert_eq!(
        setting_name(&scalar.fit(&[0.0, 1.0, 2.0], &[1.0]).unwrap_err()),
        "states"
    );

    let mut et = ExtraTrees::new(ExtraTreesSettings::default(), 2, 2).unwrap();
    assert_eq!(
        setting_name(&et.fit(&inputs, &[1.0]).unwrap_err()),
        "targets"
    );
    assert_eq!(
        setting_name(&et.fit(&wrong_action, &[1.0, 2.0]).unwrap_err()),
        "actions"
    );
    assert_eq!(
        setting_name(&et.fit(&inputs, &[1.0, f64::INFINITY]).unwrap_err()),
        "targets"
    );
    let mut scalar = ExtraTreesRegressor::new(ExtraTreesSettings::default(), 2).unwrap();
    assert_eq!(
        setting_name(&scalar.fit(&[0.0, 1.0, 2.0, 3.0], &[1.0]).unwrap_err()),
        "targets"
    );
}

#[test]
fn public_types_are_send_and_sync() {
    fn check<T: Send + Sync>() {}
    check::<Llr>();
    check::<LlrRegressor>();
    check::<LlrScratch>();
    check::<LlrSettings>();
    check::<ExtraTrees>();
    check::<ExtraTreesRegressor>();
    check::<ExtraTreesSettings>();
    check::<Forest>();
}
