//! LSTD-Q (Alg. 8.4) against the matrix-product bound on this machine:
//!
//! - `lstdq/evaluate_rbf_15x9`: one policy evaluation on the DC motor (15000 samples, 15 × 9
//!   normalized RBFs × 5 actions = 675 parameters) at LSPI's final policy: the blocks of `A`
//!   (`2·N²` flops per non-terminal sample, 547 Mflop) and the 675 × 675 LU (`2/3·n³`, 205 Mflop);
//! - `gemm/phi_t_phi_135x15000`: faer's `Φᵀ Φ'` for `Φ`, `Φ'` of 15000 × 135, one product on one
//!   thread and two independent products on two threads (`2·135²·15000` flops each);
//!   (`…/1_thread_lhs_column_major`: with `Φᵀ` stored column-major instead of `Φ`);
//! - `gemm/square_675`: faer's 675 × 675 × 675 product on one thread;
//! - `lu/675`: faer's partial-pivoting LU of a 675 × 675 matrix on one thread.
//!
//! - `online_solve_363`: the solve alternatives of online LSPI (see [`online_solve`]).
//!
//! Throughputs are in flops (criterion's "elem/s"), so the reports read as GFLOP/s.
//! Run with `cargo bench -p rlcontrol --features bench --bench lstdq`.

use std::f64::consts::PI;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use faer::{Accum, Mat, Par};
use rlcontrol::approx::LinearQ;
use rlcontrol::approx::basis::RbfGrid;
use rlcontrol::data::Samples;
use rlcontrol::mdp::{DiscreteActions, System};
use rlcontrol::offline::{Batch, InitialPolicy, Lspi, LstdqProblem};
use rlcontrol::solver::Solver;
use rlcontrol::systems::DcMotor;

fn filled(rows: usize, columns: usize, seed: usize) -> Mat<f64> {
    Mat::from_fn(rows, columns, |i, j| {
        ((i * 31 + j * 17 + seed * 7) % 101) as f64 / 101.0 - 0.5
    })
}

fn lstdq(c: &mut Criterion) {
    let motor =
        DiscreteActions::new(DcMotor::default(), vec![-10.0, -5.0, 0.0, 5.0, 10.0]).unwrap();
    let samples = Samples::uniform(&motor, 15_000, 1).unwrap();
    let rbf = RbfGrid::uniform(&[-PI, -16.0 * PI], &[PI, 16.0 * PI], &[15, 9], 1.0).unwrap();
    let lspi = Lspi {
        initial_policy: InitialPolicy::Constant(0),
        ..Lspi::default()
    };
    let batch = Batch::new(&samples, motor.gamma(), LinearQ::zeros(rbf.clone(), 5));
    let theta = lspi.solve(&batch).unwrap().q.theta;
    let problem = LstdqProblem::new(&rbf, 5, motor.gamma(), &samples).unwrap();
    let mut next_actions = vec![0; problem.num_samples()];
    problem.greedy_next_actions(&theta, &mut next_actions);
    let n = problem.num_parameters();
    let flops = 2 * 135 * 135 * 15_000 + 2 * n * n * n / 3;

    let mut group = c.benchmark_group("lstdq");
    group.sample_size(20);
    group.throughput(Throughput::Elements(flops as u64));
    group.bench_function("evaluate_rbf_15x9", |b| {
        b.iter(|| problem.evaluate(&next_actions, 0.0).unwrap())
    });
    group.finish();

    let mut group = c.benchmark_group("gemm");
    group.sample_size(20);
    let (lhs, rhs) = (filled(15_000, 135, 1), filled(15_000, 135, 2));
    let mut out = [Mat::<f64>::zeros(135, 135), Mat::<f64>::zeros(135, 135)];
    let product = |out: &mut Mat<f64>| {
        faer::linalg::matmul::matmul(out, Accum::Replace, lhs.transpose(), &rhs, 1.0, Par::Seq)
    };
    group.throughput(Throughput::Elements(2 * 135 * 135 * 15_000));
    group.bench_function("phi_t_phi_135x15000/1_thread", |b| {
        b.iter(|| product(&mut out[0]))
    });
    // The same product with `Φᵀ` stored column-major (N × rows): the other layout of the lhs.
    let lhs_transposed = lhs.transpose().to_owned();
    group.bench_function("phi_t_phi_135x15000/1_thread_lhs_column_major", |b| {
        b.iter(|| {
            faer::linalg::matmul::matmul(
                &mut out[0],
                Accum::Replace,
                &lhs_transposed,
                &rhs,
                1.0,
                Par::Seq,
            )
        })
    });
    group.throughput(Throughput::Elements(2 * 2 * 135 * 135 * 15_000));
    group.bench_function("phi_t_phi_135x15000/2_threads", |b| {
        b.iter(|| {
            let [first, second] = &mut out;
            rayon::join(|| product(first), || product(second))
        })
    });
    let (left, right) = (filled(675, 675, 3), filled(675, 675, 4));
    let mut square = Mat::<f64>::zeros(675, 675);
    group.throughput(Throughput::Elements(2 * 675 * 675 * 675));
    group.bench_function("square_675/1_thread", |b| {
        b.iter(|| {
            faer::linalg::matmul::matmul(&mut square, Accum::Replace, &left, &right, 1.0, Par::Seq)
        })
    });
    group.finish();

    let mut group = c.benchmark_group("lu");
    group.sample_size(20);
    let matrix = Mat::from_fn(675, 675, |i, j| {
        left[(i, j)] + if i == j { 100.0 } else { 0.0 }
    });
    group.throughput(Throughput::Elements(2 * 675 * 675 * 675 / 3));
    group.bench_function("675/1_thread", |b| b.iter(|| matrix.partial_piv_lu()));
    group.finish();
}

/// The alternatives for online LSPI's solve of `(A/n + ridge·I) θ = b/n` with 363 parameters
/// (11 × 11 RBFs × 3 actions): the LU and solve done every K steps; one product `A v` (the
/// unit of an iterative solve warm-started from the previous θ); one Sherman–Morrison update
/// `B ← B − (B u)(vᵀ B) / (1 + vᵀ B u)` of an inverse, which would be needed at every step.
fn online_solve(c: &mut Criterion) {
    let n = 363;
    let matrix = Mat::from_fn(n, n, |i, j| {
        ((i * 31 + j * 17) % 101) as f64 / 101.0 - 0.5 + if i == j { 60.0 } else { 0.0 }
    });
    let rhs = faer::Col::<f64>::from_fn(n, |i| (i % 7) as f64);
    let mut group = c.benchmark_group("online_solve_363");
    group.sample_size(20);
    group.bench_function("lu_and_solve", |b| {
        b.iter(|| {
            use faer::linalg::solvers::Solve;
            matrix.partial_piv_lu().solve(&rhs)
        })
    });
    let mut product = faer::Col::<f64>::zeros(n);
    group.bench_function("matrix_vector_product", |b| {
        b.iter(|| {
            faer::linalg::matmul::matmul(
                product.as_mat_mut(),
                Accum::Replace,
                &matrix,
                rhs.as_mat(),
                1.0,
                Par::Seq,
            )
        })
    });
    let mut inverse = matrix.clone();
    let (u, v) = (
        rhs.clone(),
        faer::Col::<f64>::from_fn(n, |i| (i % 5) as f64 * 1e-3),
    );
    let (mut bu, mut vb) = (faer::Col::<f64>::zeros(n), faer::Row::<f64>::zeros(n));
    group.bench_function("sherman_morrison_update", |b| {
        b.iter(|| {
            faer::linalg::matmul::matmul(
                bu.as_mat_mut(),
                Accum::Replace,
                &inverse,
                u.as_mat(),
                1.0,
                Par::Seq,
            );
            faer::linalg::matmul::matmul(
                vb.as_mat_mut(),
                Accum::Replace,
                v.transpose().as_mat(),
                &inverse,
                1.0,
                Par::Seq,
            );
            let denominator = 1.0 + (0..n).map(|i| v[i] * bu[i]).sum::<f64>();
            faer::linalg::matmul::matmul(
                &mut inverse,
                Accum::Add,
                bu.as_mat(),
                vb.as_mat(),
                -1.0 / denominator,
                Par::Seq,
            );
        })
    });
    group.finish();
}

criterion_group!(benches, lstdq, online_solve);
criterion_main!(benches);
