//! Function approximation (SPEC §7): the invariants of the basis functions, the discrete-action
//! approximator's blocks, least squares, and the Rosenbrock reference of Ex. 7.1–7.2.

use rand::RngExt;
use rlcontrol::Error;
use rlcontrol::approx::basis::{
    CentreGrid, FourierBasis, PolynomialBasis, RbfGrid, TileCoding, TileOffsets, TriangularGrid,
};
use rlcontrol::approx::least_squares::{LeastSquaresFit, least_squares};
use rlcontrol::approx::{
    Features, LinearQ, QApproximator, QRegressor, SparseFeatures, StateActions,
};
use rlcontrol::random::{Rng, seeded};

/// A uniform random point of the box `[low, high]` (`low_d` where `low_d = high_d`).
fn random_point(rng: &mut Rng, low: &[f64], high: &[f64]) -> Vec<f64> {
    low.iter()
        .zip(high)
        .map(|(&a, &b)| if a < b { rng.random_range(a..b) } else { a })
        .collect()
}

/// The pyramidal grids the invariants are checked on: 1-D, 2-D (uniform, as in Ex. 7.1), 3-D with
/// uneven centres and a single-centre dimension.
fn triangular_grids() -> Vec<TriangularGrid> {
    vec![
        TriangularGrid::new(vec![vec![-1.0, 0.0, 0.5, 2.0]]).unwrap(),
        TriangularGrid::uniform(&[-2.0, -1.5], &[2.0, 1.5], &[6, 6]).unwrap(),
        TriangularGrid::new(vec![
            vec![0.0, 0.1, 0.7, 1.0],
            vec![-3.0, 3.0],
            vec![1.0, 2.0, 4.0, 8.0, 16.0],
        ])
        .unwrap(),
        TriangularGrid::new(vec![vec![0.0, 1.0], vec![5.0], vec![-1.0, 0.0, 1.0]]).unwrap(),
    ]
}

/// The box of the grid's centres, widened by `margin` on both sides.
fn grid_box(grid: &CentreGrid, margin: f64) -> (Vec<f64>, Vec<f64>) {
    (0..grid.dimension())
        .map(|d| {
            let c = grid.centres(d);
            (c[0] - margin, c[c.len() - 1] + margin)
        })
        .unzip()
}

#[test]
fn pyramidal_bfs_sum_to_one_with_at_most_2_to_the_d_nonzeros() {
    let mut rng = seeded(1);
    let mut phi = SparseFeatures::default();
    for bfs in triangular_grids() {
        let dims = bfs.dimension();
        // Points inside and up to 2 units outside the grid (clamped).
        let (low, high) = grid_box(bfs.grid(), 2.0);
        for _ in 0..2000 {
            let x = random_point(&mut rng, &low, &high);
            bfs.eval(&x, &mut phi);
            assert!(phi.len() <= 1 << dims, "{} nonzeros at {x:?}", phi.len());
            assert!(phi.indices.windows(2).all(|w| w[0] < w[1]), "{phi:?}");
            assert!(phi.indices.iter().all(|&i| i < bfs.len()));
            assert!(phi.values.iter().all(|&v| v > 0.0 && v <= 1.0));
            let sum: f64 = phi.values.iter().sum();
            assert!((sum - 1.0).abs() < 1e-12, "sum {sum} at {x:?}");
        }
    }
}

#[test]
fn pyramidal_bfs_interpolate_centre_values_and_reproduce_multilinear_functions() {
    let mut rng = seeded(2);
    let mut phi = SparseFeatures::default();
    for bfs in triangular_grids() {
        let dims = bfs.dimension();
        // θ_k = values at the centres: Σ_i φ_i(c_k) θ_i = θ_k.
        let theta: Vec<f64> = (0..bfs.len())
            .map(|_| rng.random_range(-10.0..10.0))
            .collect();
        for k in 0..bfs.len() {
            bfs.eval(&bfs.centre(k), &mut phi);
            assert_eq!(
                (phi.indices.as_slice(), phi.values.as_slice()),
                (&[k][..], &[1.0][..])
            );
            assert_eq!(phi.dot(&theta, 0), theta[k]);
        }
        // A multilinear function f(x) = a_0 + Σ_d a_d x_d + b Π_d x_d is reproduced everywhere
        // inside the grid by θ_k = f(c_k).
        let a: Vec<f64> = (0..=dims).map(|_| rng.random_range(-3.0..3.0)).collect();
        let b = rng.random_range(-1.0..1.0);
        let f = |x: &[f64]| {
            a[0] + x.iter().zip(&a[1..]).map(|(x, a)| a * x).sum::<f64>()
                + b * x.iter().product::<f64>()
        };
        let theta: Vec<f64> = (0..bfs.len()).map(|k| f(&bfs.centre(k))).collect();
        let (low, high) = grid_box(bfs.grid(), 0.0);
        for _ in 0..1000 {
            let mut x = random_point(&mut rng, &low, &high);
            // Dimensions with one centre: the interpolant is constant there, f is evaluated at it.
            for (d, xd) in x.iter_mut().enumerate() {
                if bfs.grid().centres(d).len() == 1 {
                    *xd = bfs.grid().centres(d)[0];
                }
            }
            bfs.eval(&x, &mut phi);
            let value = phi.dot(&theta, 0);
            assert!(
                (value - f(&x)).abs() < 1e-9 * (1.0 + f(&x).abs()),
                "{value} vs {}",
                f(&x)
            );
        }
    }
}

#[test]
fn pyramidal_bfs_clamp_states_outside_the_grid() {
    let bfs = TriangularGrid::uniform(&[0.0, 0.0], &[1.0, 1.0], &[3, 3]).unwrap();
    let (mut a, mut b) = (SparseFeatures::default(), SparseFeatures::default());
    bfs.eval(&[-4.0, 0.25], &mut a);
    bfs.eval(&[0.0, 0.25], &mut b);
    assert_eq!(a, b);
    bfs.eval(&[7.0, 9.0], &mut a);
    assert_eq!((a.indices, a.values), (vec![8], vec![1.0]));
}

#[test]
fn normalized_rbfs_are_positive_and_sum_to_one_even_far_outside() {
    let mut rng = seeded(3);
    let mut phi = SparseFeatures::default();
    let grids = [
        RbfGrid::uniform(&[-2.0, -1.5], &[2.0, 1.5], &[6, 6], 1.0).unwrap(),
        RbfGrid::new(vec![vec![0.0, 0.3, 1.0], vec![-1.0, 1.0], vec![2.0]], 0.5).unwrap(),
        RbfGrid::uniform(&[0.0], &[1.0], &[11], 3.0).unwrap(),
    ];
    for rbfs in &grids {
        let n = rbfs.len();
        let (low, high) = grid_box(rbfs.grid(), 1.0);
        for _ in 0..1000 {
            let x = random_point(&mut rng, &low, &high);
            rbfs.eval(&x, &mut phi);
            assert_eq!(phi.indices, (0..n).collect::<Vec<_>>());
            assert!(
                phi.values.iter().all(|&v| v > 0.0),
                "{:?} at {x:?}",
                phi.values
            );
            let sum: f64 = phi.values.iter().sum();
            assert!((sum - 1.0).abs() < 1e-12, "sum {sum} at {x:?}");
        }
        // Far outside: no NaN, no division by 0, still a partition of unity.
        for scale in [1e2, 1e6, 1e12, 1e100, 1e300, f64::INFINITY] {
            for sign in [-1.0, 1.0] {
                let x: Vec<f64> = (0..rbfs.dimension())
                    .map(|d| sign * scale * (d as f64 + 1.0))
                    .collect();
                rbfs.eval(&x, &mut phi);
                assert!(
                    phi.values.iter().all(|&v| (0.0..=1.0).contains(&v)),
                    "{x:?}"
                );
                let sum: f64 = phi.values.iter().sum();
                assert!((sum - 1.0).abs() < 1e-12, "sum {sum} at {x:?}");
            }
        }
    }
    // At 10^6 grid steps beyond the last centre, all weight is on the edge RBF.
    let rbfs = &grids[2];
    rbfs.eval(&[1e5], &mut phi);
    assert_eq!(phi.values[10], 1.0);
}

#[test]
fn normalized_rbfs_use_the_width_factor_times_the_step() {
    let rbfs = RbfGrid::uniform(&[-2.0, -1.5], &[2.0, 1.5], &[6, 6], 1.0).unwrap();
    let widths = rbfs.widths();
    assert!((widths[0] - 0.8).abs() < 1e-15 && (widths[1] - 0.6).abs() < 1e-15);
    let wide = RbfGrid::uniform(&[0.0], &[1.0], &[5], 2.5).unwrap();
    assert!((wide.widths()[0] - 0.625).abs() < 1e-15);
    assert_eq!(RbfGrid::DEFAULT_WIDTH_FACTOR, 1.0);
}

#[test]
fn tile_coding_has_exactly_one_active_tile_per_tiling() {
    let mut rng = seeded(4);
    let mut phi = SparseFeatures::default();
    let low = [-1.0, 0.0, 10.0];
    let high = [1.0, 5.0, 20.0];
    for offsets in [TileOffsets::Asymmetric, TileOffsets::Uniform] {
        for tilings in [1, 3, 8] {
            let tiles = TileCoding::new(&low, &high, &[4, 3, 5], tilings)
                .unwrap()
                .with_offsets(offsets);
            let normalized = tiles.clone().with_normalize(true);
            let mut hit = vec![false; tiles.len()];
            for _ in 0..3000 {
                // Also outside the box (clamped).
                let x = random_point(&mut rng, &[-2.0, -1.0, 5.0], &[2.0, 6.0, 25.0]);
                tiles.eval(&x, &mut phi);
                assert_eq!(phi.len(), tilings);
                assert!(phi.indices.windows(2).all(|w| w[0] < w[1]));
                assert!(phi.indices.iter().all(|&i| i < tiles.len()));
                assert!(phi.values.iter().all(|&v| v == 1.0));
                for &i in &phi.indices {
                    hit[i] = true;
                }
                normalized.eval(&x, &mut phi);
                assert!((phi.values.iter().sum::<f64>() - 1.0).abs() < 1e-12);
            }
            // Every tile is reachable: no wasted features.
            assert!(hit.iter().all(|&h| h), "{offsets:?}, {tilings} tilings");
        }
    }
    // A state outside the box activates the same tiles as its clamped version.
    let tiles = TileCoding::new(&low, &high, &[4, 3, 5], 8).unwrap();
    let mut clamped = SparseFeatures::default();
    tiles.eval(&[-7.0, 2.0, 30.0], &mut phi);
    tiles.eval(&[-1.0, 2.0, 20.0], &mut clamped);
    assert_eq!(phi, clamped);
}

#[test]
fn polynomial_basis_known_values() {
    let poly = PolynomialBasis::new(&[-1.0, 0.0, 0.0], &[1.0, 2.0, 10.0], 3).unwrap();
    assert_eq!(poly.len(), 20); // C(3 + 3, 3)
    let mut phi = SparseFeatures::default();
    // x̃ = (0.5, 0, −0.6)
    poly.eval(&[0.5, 1.0, 2.0], &mut phi);
    assert_eq!(phi.indices, (0..20).collect::<Vec<_>>());
    assert_eq!(phi.values[0], 1.0);
    assert_eq!(&phi.values[1..4], &[0.5, 0.0, -0.6]);
    for i in 0..poly.len() {
        let e = poly.exponents(i);
        let expected =
            0.5f64.powi(e[0] as i32) * 0.0f64.powi(e[1] as i32) * (-0.6f64).powi(e[2] as i32);
        assert!((phi.values[i] - expected).abs() < 1e-15, "monomial {e:?}");
    }
    assert_eq!(poly.exponents(4), &[2, 0, 0]);
    assert_eq!(poly.exponents(19), &[0, 0, 3]);
    // Clamped outside the box: x̃_1 = 1.
    poly.eval(&[5.0, 1.0, 2.0], &mut phi);
    assert_eq!(phi.values[1], 1.0);
    // Degree 0: only the constant.
    let constant = PolynomialBasis::new(&[0.0], &[1.0], 0).unwrap();
    constant.eval(&[0.3], &mut phi);
    assert_eq!((phi.indices, phi.values), (vec![0], vec![1.0]));
}

#[test]
fn fourier_basis_known_values() {
    use std::f64::consts::PI;
    let fourier = FourierBasis::new(&[0.0, -1.0], &[4.0, 1.0], 3).unwrap();
    assert_eq!(fourier.len(), 16);
    let mut phi = SparseFeatures::default();
    let mut rng = seeded(5);
    for _ in 0..100 {
        let x = random_point(&mut rng, &[-1.0, -2.0], &[5.0, 2.0]);
        fourier.eval(&x, &mut phi);
        assert_eq!(phi.values[0], 1.0); // c = 0
        assert!(phi.values.iter().all(|v| v.abs() <= 1.0));
    }
    // x̃ = (0.25, 0.5): φ_c = cos(π (0.25 c_1 + 0.5 c_2)), index 4 c_1 + c_2.
    fourier.eval(&[1.0, 0.0], &mut phi);
    for c1 in 0..4 {
        for c2 in 0..4 {
            let expected = (PI * (0.25 * c1 as f64 + 0.5 * c2 as f64)).cos();
            assert!((phi.values[4 * c1 + c2] - expected).abs() < 1e-14);
            assert_eq!(fourier.coefficients(4 * c1 + c2), vec![c1, c2]);
        }
    }
    // At the lower corner every BF is 1.
    fourier.eval(&[0.0, -1.0], &mut phi);
    assert!(phi.values.iter().all(|&v| v == 1.0));
}

#[test]
fn evaluating_again_does_not_reallocate() {
    let bases: Vec<Box<dyn Features>> = vec![
        Box::new(TriangularGrid::uniform(&[0.0; 3], &[1.0; 3], &[4, 5, 6]).unwrap()),
        Box::new(RbfGrid::uniform(&[0.0; 2], &[1.0; 2], &[7, 3], 1.0).unwrap()),
        Box::new(TileCoding::new(&[0.0; 2], &[1.0; 2], &[4, 4], 8).unwrap()),
        Box::new(PolynomialBasis::new(&[0.0; 3], &[1.0; 3], 4).unwrap()),
        Box::new(FourierBasis::new(&[0.0; 2], &[1.0; 2], 5).unwrap()),
    ];
    let mut rng = seeded(6);
    for basis in &bases {
        let mut phi = SparseFeatures::default();
        let low = vec![0.0; basis.dimension()];
        let high = vec![1.0; basis.dimension()];
        for _ in 0..10 {
            basis.eval(&random_point(&mut rng, &low, &high), &mut phi);
        }
        let capacity = (phi.indices.as_ptr(), phi.values.as_ptr());
        for _ in 0..100 {
            basis.eval(&random_point(&mut rng, &low, &high), &mut phi);
            assert_eq!((phi.indices.as_ptr(), phi.values.as_ptr()), capacity);
        }
    }
}

#[test]
fn discrete_action_approximator_puts_phi_in_block_j() {
    let bfs = TriangularGrid::uniform(&[0.0], &[1.0], &[3]).unwrap(); // centres 0, 0.5, 1
    let mut q = LinearQ::zeros(bfs, 2);
    assert_eq!(q.num_parameters(), 6);
    let mut phi = SparseFeatures::default();
    q.state_action_features(&[0.75], 0, &mut phi);
    assert_eq!(
        (phi.indices.clone(), phi.values.clone()),
        (vec![1, 2], vec![0.5, 0.5])
    );
    q.state_action_features(&[0.75], 1, &mut phi);
    assert_eq!(
        (phi.indices.clone(), phi.values.clone()),
        (vec![4, 5], vec![0.5, 0.5])
    );
    assert_eq!(q.parameter(2, 1), 5);
    // θ by hand: Q(c, u_0) = 1, 2, 3 and Q(c, u_1) = 10, 20, 30 at the centres.
    q.theta = vec![1.0, 2.0, 3.0, 10.0, 20.0, 30.0];
    let mut values = [0.0; 2];
    q.q_values(&[0.75], &mut phi, &mut values);
    assert_eq!(values, [2.5, 25.0]);
    q.q_values(&[0.0], &mut phi, &mut values);
    assert_eq!(values, [1.0, 10.0]);
    // Many states at once (the default of q_values_many): row i holds Q(x_i, ·).
    let mut many = [0.0; 6];
    q.q_values_many(&[0.75, 0.0, 0.25], &mut phi, &mut many);
    assert_eq!(many, [2.5, 25.0, 1.0, 10.0, 1.5, 15.0]);
}

/// A well-conditioned design: `rows × cols` with a constant column.
fn random_design(rng: &mut Rng, rows: usize, cols: usize) -> faer::Mat<f64> {
    faer::Mat::from_fn(rows, cols, |_, j| {
        if j == 0 {
            1.0
        } else {
            rng.random_range(-1.0..1.0)
        }
    })
}

#[test]
fn least_squares_recovers_known_parameters_exactly() {
    let mut rng = seeded(7);
    for (rows, cols) in [(3, 3), (10, 2), (200, 36), (500, 50)] {
        let design = random_design(&mut rng, rows, cols);
        let theta: Vec<f64> = (0..cols).map(|_| rng.random_range(-5.0..5.0)).collect();
        let targets: Vec<f64> = (0..rows)
            .map(|i| (0..cols).map(|j| design[(i, j)] * theta[j]).sum())
            .collect();
        let fitted = least_squares(design.as_ref(), &targets, 0.0).unwrap();
        for (a, b) in fitted.iter().zip(&theta) {
            assert!((a - b).abs() < 1e-10, "{rows}×{cols}: {a} vs {b}");
        }
    }
}

#[test]
fn ridge_matches_the_closed_form() {
    // Φ = [1 0; 1 1; 1 2], g = (1, 2, 4), λ = 0.5:
    // ΦᵀΦ + λI = [3.5 3; 3 5.5], Φᵀg = (7, 10), θ = (ΦᵀΦ + λI)⁻¹ Φᵀg by Cramer's rule.
    let design = faer::Mat::from_fn(3, 2, |i, j| if j == 0 { 1.0 } else { i as f64 });
    let theta = least_squares(design.as_ref(), &[1.0, 2.0, 4.0], 0.5).unwrap();
    let det = 3.5 * 5.5 - 3.0 * 3.0;
    let expected = [
        (5.5 * 7.0 - 3.0 * 10.0) / det,
        (3.5 * 10.0 - 3.0 * 7.0) / det,
    ];
    for (a, b) in theta.iter().zip(expected) {
        assert!((a - b).abs() < 1e-12, "{a} vs {b}");
    }
    // With λ > 0 even an underdetermined system has a solution: θ = Φᵀ (ΦΦᵀ + λI)⁻¹ g.
    let row = faer::Mat::from_fn(1, 2, |_, j| [3.0, 4.0][j]);
    let theta = least_squares(row.as_ref(), &[25.0], 1.0).unwrap();
    assert!((theta[0] - 3.0 * 25.0 / 26.0).abs() < 1e-12);
    assert!((theta[1] - 4.0 * 25.0 / 26.0).abs() < 1e-12);
}

#[test]
fn rank_deficient_design_without_ridge_is_singular() {
    let mut rng = seeded(8);
    let base = random_design(&mut rng, 20, 3);
    // Column 3 = column 1 + column 2.
    let design = faer::Mat::from_fn(20, 4, |i, j| {
        if j < 3 {
            base[(i, j)]
        } else {
            base[(i, 1)] + base[(i, 2)]
        }
    });
    let targets: Vec<f64> = (0..20).map(|i| i as f64).collect();
    let err = least_squares(design.as_ref(), &targets, 0.0).unwrap_err();
    assert!(matches!(err, Error::Singular(_)), "{err}");
    assert!(err.to_string().contains("rank 3 < 4"), "{err}");
    // A zero column, and an all-zero design.
    let zero_column = faer::Mat::from_fn(5, 2, |_, j| if j == 0 { 1.0 } else { 0.0 });
    assert!(matches!(
        least_squares(zero_column.as_ref(), &[1.0; 5], 0.0),
        Err(Error::Singular(_))
    ));
    let zero = faer::Mat::<f64>::zeros(5, 2);
    assert!(matches!(
        least_squares(zero.as_ref(), &[1.0; 5], 0.0),
        Err(Error::Singular(_))
    ));
    // The ridge makes it solvable, with finite parameters.
    let theta = least_squares(design.as_ref(), &targets, 1e-6).unwrap();
    assert!(theta.iter().all(|v| v.is_finite()));
}

#[test]
fn linear_q_fit_solves_one_problem_per_action() {
    let mut rng = seeded(9);
    let bfs = TriangularGrid::uniform(&[0.0, 0.0], &[1.0, 1.0], &[3, 4]).unwrap();
    let n = bfs.len();
    let mut q = LinearQ::zeros(bfs, 3);
    // Targets from a known θ for actions 0 and 2; action 1 has no samples.
    let truth: Vec<f64> = (0..3 * n).map(|_| rng.random_range(-1.0..1.0)).collect();
    let mut inputs = StateActions {
        dimension: 2,
        ..StateActions::default()
    };
    let mut targets = Vec::new();
    let mut phi = SparseFeatures::default();
    for k in 0..300 {
        let x = random_point(&mut rng, &[0.0, 0.0], &[1.0, 1.0]);
        let u = if k % 2 == 0 { 0 } else { 2 };
        q.state_action_features(&x, u, &mut phi);
        targets.push(phi.dot(&truth, 0));
        inputs.states.extend_from_slice(&x);
        inputs.actions.push(u);
    }
    q.fit(&inputs, &targets).unwrap();
    for j in [0, 2] {
        for i in 0..n {
            let p = q.parameter(i, j);
            assert!((q.theta[p] - truth[p]).abs() < 1e-10, "θ[{p}]");
        }
    }
    assert!(
        q.theta[n..2 * n].iter().all(|&v| v == 0.0),
        "empty block keeps 0"
    );
    // The same with a ridge through the sparse normal equations (nearly the same θ).
    let mut ridged = LinearQ::zeros(q.features.clone(), 3);
    LeastSquaresFit {
        ridge: 1e-12,
        singular_fallback: None,
    }
    .fit_linear_q(&mut ridged, &inputs, &targets)
    .unwrap();
    for (a, b) in ridged.theta.iter().zip(&q.theta) {
        assert!((a - b).abs() < 1e-6);
    }
}

#[test]
fn linear_q_fit_of_a_singular_block_falls_back_to_a_tiny_ridge() {
    let bfs = TriangularGrid::uniform(&[0.0], &[1.0], &[5]).unwrap();
    // Two samples, both near the left end: BFs 2..4 are never active.
    let inputs = StateActions {
        dimension: 1,
        states: vec![0.0, 0.1],
        actions: vec![1, 1],
    };
    let targets = [1.0, 2.0];
    let mut q = LinearQ::zeros(bfs.clone(), 2);
    q.fit(&inputs, &targets).unwrap();
    assert!(q.theta.iter().all(|v| v.is_finite()));
    let mut values = [0.0; 2];
    let mut phi = SparseFeatures::default();
    for (x, g) in [(0.0, 1.0), (0.1, 2.0)] {
        q.q_values(&[x], &mut phi, &mut values);
        assert!((values[1] - g).abs() < 1e-6, "{} vs {g}", values[1]);
    }
    // Never-active BFs stay at 0.
    assert!(q.theta[q.parameter(2, 1)..].iter().all(|&v| v == 0.0));
    // Without the fallback the singular block is an error naming the action; θ is untouched.
    let strict = LeastSquaresFit {
        ridge: 0.0,
        singular_fallback: None,
    };
    let mut q = LinearQ::zeros(bfs, 2);
    q.theta[0] = 7.0;
    let err = strict.fit_linear_q(&mut q, &inputs, &targets).unwrap_err();
    assert!(
        matches!(&err, Error::Singular(m) if m.contains("action 1")),
        "{err}"
    );
    assert_eq!(q.theta[0], 7.0);
}

#[test]
fn linear_q_fit_validates_its_inputs() {
    let bfs = TriangularGrid::uniform(&[0.0], &[1.0], &[2]).unwrap();
    let mut q = LinearQ::zeros(bfs, 2);
    let inputs = StateActions {
        dimension: 1,
        states: vec![0.0, 1.0],
        actions: vec![0, 2],
    };
    let err = q.fit(&inputs, &[0.0, 1.0]).unwrap_err();
    assert!(err.to_string().contains("inputs.actions[1]"), "{err}");
    let inputs = StateActions {
        dimension: 1,
        states: vec![0.0, 1.0],
        actions: vec![0, 1],
    };
    let err = q.fit(&inputs, &[0.0]).unwrap_err();
    assert!(err.to_string().contains("targets"), "{err}");
    let err = q.fit(&inputs, &[0.0, f64::INFINITY]).unwrap_err();
    assert!(err.to_string().contains("targets[1]"), "{err}");
    let bad = StateActions {
        dimension: 2,
        ..inputs.clone()
    };
    let err = q.fit(&bad, &[0.0, 1.0]).unwrap_err();
    assert!(err.to_string().contains("inputs.dimension"), "{err}");
    let err = LeastSquaresFit {
        ridge: -1.0,
        singular_fallback: None,
    }
    .fit_linear_q(&mut q, &inputs, &[0.0, 1.0])
    .unwrap_err();
    assert!(err.to_string().contains("ridge"), "{err}");
}

/// The slightly modified Rosenbrock function of Ex. 7.1.
fn rosenbrock(x: &[f64]) -> f64 {
    (1.0 - x[0]).powi(2) + 100.0 * ((x[1] + 1.5) - x[0] * x[0]).powi(2)
}

/// MSE of the least-squares fit of `features` to 200 uniform random samples of the Rosenbrock
/// function, measured on the 31×31 grid of the box.
fn rosenbrock_mse<F: Features>(features: &F, seed: u64) -> f64 {
    let (low, high) = ([-2.0, -1.5], [2.0, 1.5]);
    let mut rng = seeded(seed);
    let mut states = Vec::with_capacity(400);
    let mut targets = Vec::with_capacity(200);
    for _ in 0..200 {
        let x = random_point(&mut rng, &low, &high);
        targets.push(rosenbrock(&x));
        states.extend_from_slice(&x);
    }
    // Plain least squares (QR, no ridge, no fallback): every BF is active at some sample.
    let plain = LeastSquaresFit {
        ridge: 0.0,
        singular_fallback: None,
    };
    let theta = plain.fit_features(features, &states, &targets).unwrap();
    let mut phi = SparseFeatures::default();
    let mut sum = 0.0;
    for i in 0..31 {
        for j in 0..31 {
            let x = [
                low[0] + (high[0] - low[0]) * i as f64 / 30.0,
                low[1] + (high[1] - low[1]) * j as f64 / 30.0,
            ];
            features.eval(&x, &mut phi);
            sum += (phi.dot(&theta, 0) - rosenbrock(&x)).powi(2);
        }
    }
    sum / (31.0 * 31.0)
}

#[test]
fn rosenbrock_reference_ex_7_1_and_7_2() {
    let (low, high) = ([-2.0, -1.5], [2.0, 1.5]);
    let pyramidal = TriangularGrid::uniform(&low, &high, &[6, 6]).unwrap();
    let rbfs = RbfGrid::uniform(&low, &high, &[6, 6], RbfGrid::DEFAULT_WIDTH_FACTOR).unwrap();
    let seeds = [1u64, 2, 3, 4, 5];
    let tri: Vec<f64> = seeds
        .iter()
        .map(|&s| rosenbrock_mse(&pyramidal, s))
        .collect();
    let rbf: Vec<f64> = seeds.iter().map(|&s| rosenbrock_mse(&rbfs, s)).collect();
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    println!(
        "Rosenbrock, 200 random samples, MSE on the 31×31 grid (seeds {seeds:?}):\n  \
         6×6 pyramidal BFs:       {tri:.0?} (mean {:.0}; literature ≈ 4035)\n  \
         6×6 normalized RBFs:     {rbf:.0?} (mean {:.0}; literature ≈ 4263)",
        mean(&tri),
        mean(&rbf)
    );
    // The exact figures depend on the random samples (Matlab's are not reproducible here), so
    // only the order of magnitude is asserted.
    for mse in tri.iter().chain(&rbf) {
        assert!(
            mse.is_finite() && (400.0..40_000.0).contains(mse),
            "MSE {mse}"
        );
    }
}

#[test]
fn invalid_settings_name_the_setting() {
    fn names(err: Error, setting: &str) {
        match &err {
            Error::InvalidSetting { name, .. } => assert_eq!(name, setting, "{err}"),
            other => panic!("expected an invalid {setting}, got {other}"),
        }
    }
    names(TriangularGrid::new(vec![]).unwrap_err(), "centres");
    names(
        TriangularGrid::new(vec![vec![0.0], vec![]]).unwrap_err(),
        "centres[1]",
    );
    names(
        TriangularGrid::new(vec![vec![0.0, 1.0, 1.0]]).unwrap_err(),
        "centres[0]",
    );
    names(
        TriangularGrid::new(vec![vec![2.0, 1.0]]).unwrap_err(),
        "centres[0]",
    );
    names(
        TriangularGrid::new(vec![vec![0.0, f64::NAN]]).unwrap_err(),
        "centres[0]",
    );
    names(
        TriangularGrid::uniform(&[0.0, 0.0], &[1.0, 1.0], &[3, 0]).unwrap_err(),
        "counts[1]",
    );
    names(
        TriangularGrid::uniform(&[0.0], &[1.0], &[3, 3]).unwrap_err(),
        "counts",
    );
    names(
        TriangularGrid::uniform(&[0.0], &[0.0], &[3]).unwrap_err(),
        "high[0]",
    );
    names(TriangularGrid::uniform(&[], &[], &[]).unwrap_err(), "low");
    names(
        RbfGrid::uniform(&[0.0], &[1.0], &[3], 0.0).unwrap_err(),
        "width_factor",
    );
    names(
        RbfGrid::uniform(&[0.0], &[1.0], &[3], -1.0).unwrap_err(),
        "width_factor",
    );
    names(
        RbfGrid::new(vec![vec![0.0, 1.0]], f64::NAN).unwrap_err(),
        "width_factor",
    );
    names(
        TileCoding::new(&[0.0], &[1.0], &[0], 4).unwrap_err(),
        "tiles[0]",
    );
    names(
        TileCoding::new(&[0.0], &[1.0], &[4], 0).unwrap_err(),
        "tilings",
    );
    names(
        TileCoding::new(&[0.0], &[1.0], &[4, 4], 2).unwrap_err(),
        "tiles",
    );
    names(
        TileCoding::new(&[1.0], &[1.0], &[4], 2).unwrap_err(),
        "high[0]",
    );
    names(
        TileCoding::new(&[0.0, 0.0], &[1.0], &[4, 4], 2).unwrap_err(),
        "high",
    );
    names(
        PolynomialBasis::new(&[0.0], &[f64::INFINITY], 2).unwrap_err(),
        "high[0]",
    );
    names(
        FourierBasis::new(&[f64::NAN], &[1.0], 2).unwrap_err(),
        "low[0]",
    );
    assert!(matches!(
        FourierBasis::new(&[0.0; 10], &[1.0; 10], 9),
        Err(Error::TooLarge { .. })
    ));
    assert!(matches!(
        PolynomialBasis::new(&[0.0; 50], &[1.0; 50], 20),
        Err(Error::TooLarge { .. })
    ));
    names(
        LeastSquaresFit {
            ridge: 0.0,
            singular_fallback: Some(0.0),
        }
        .validate()
        .unwrap_err(),
        "singular_fallback",
    );
}

#[test]
fn bases_are_send_and_sync() {
    fn check<T: Send + Sync + Clone + std::fmt::Debug>() {}
    check::<CentreGrid>();
    check::<TriangularGrid>();
    check::<RbfGrid>();
    check::<TileCoding>();
    check::<PolynomialBasis>();
    check::<FourierBasis>();
    check::<LeastSquaresFit>();
}

#[test]
fn least_squares_fit_settings_read_from_toml() {
    let fit: LeastSquaresFit = toml::from_str("ridge = 0.5").unwrap();
    assert_eq!(fit.ridge, 0.5);
    assert_eq!(fit.singular_fallback, Some(1e-10));
    assert!(toml::from_str::<LeastSquaresFit>("rige = 0.5").is_err());
}

#[test]
fn factored_least_squares_equals_the_plain_fit() {
    use rlcontrol::approx::basis::TriangularGrid;
    use rlcontrol::approx::least_squares::FactoredLinearQ;
    use rlcontrol::approx::{LinearQ, QRegressor, StateActions};
    let grid = TriangularGrid::uniform(&[-1.0, -1.0], &[1.0, 1.0], &[5, 4]).unwrap();
    let mut rng = rlcontrol::random::seeded(3);
    use rand::RngExt;
    let mut inputs = StateActions {
        dimension: 2,
        ..StateActions::default()
    };
    for _ in 0..300 {
        inputs.states.push(rng.random_range(-1.0..1.0));
        inputs.states.push(rng.random_range(-1.0..1.0));
        inputs.actions.push(rng.random_range(0..3));
    }
    let mut plain = LinearQ::zeros(grid.clone(), 3);
    let mut factored = FactoredLinearQ::new(LinearQ::zeros(grid, 3));
    for round in 0..3 {
        let targets: Vec<f64> = (0..300)
            .map(|i| (i as f64 * 0.37 + round as f64).sin())
            .collect();
        plain.fit(&inputs, &targets).unwrap();
        factored.fit(&inputs, &targets).unwrap();
        for (a, b) in plain.theta.iter().zip(&factored.q.theta) {
            assert!((a - b).abs() < 1e-7, "round {round}: {a} vs {b}");
        }
    }
}
