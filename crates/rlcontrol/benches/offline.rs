//! Benchmarks of the batch methods on the DC motor (5 actions in [−10, 10] V, 15000 uniformly
//! random samples), each to convergence (or oscillation):
//!
//! - `lspi/rbf_15x9`: LSPI with normalized RBFs on a 15 × 9 grid (675 parameters), initial
//!   policy −10 V (the literature's Matlab: 118 s);
//! - `fitted_q_iteration/llr`: fitted Q-iteration with LLR, K = 10, precision 0.001
//!   (the literature's Matlab: 90 s);
//! - `fuzzy_q_iteration/triangular_201x101`: the reference solution;
//! - `extra_trees/q_values_point` and `extra_trees/q_values_batch`: `Q̂(x'_i, u)` for all
//!   15000 next states and 5 actions with mushroom-rl's extra-trees (50 trees,
//!   `min_samples_split = 5`, `min_samples_leaf = 2`) fitted to the rewards, point by point
//!   and tree-major.
//!
//! Run with `cargo bench -p rlcontrol --features bench --bench offline`. With `RLCONTROL_PEER_DIR=DIR` set it
//! runs no benchmark but the extra-trees side of `benchmarks/peers/extra_trees_sklearn.py`
//! (see [`peer`]).

use std::f64::consts::PI;

use criterion::{Criterion, criterion_group};
use rlcontrol::approx::LinearQ;
use rlcontrol::approx::QApproximator;
use rlcontrol::approx::basis::{RbfGrid, TriangularGrid};
use rlcontrol::approx::nonparametric::{ExtraTrees, ExtraTreesSettings, Llr, LlrSettings};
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

/// mushroom-rl's extra-trees for fitted Q-iteration on the DC motor: 50 trees,
/// `min_samples_split = 5`, `min_samples_leaf = 2`, all inputs tried.
fn mushroom_trees(actions: usize) -> ExtraTrees {
    let settings = ExtraTreesSettings {
        trees: 50,
        min_samples_split: 5,
        max_features: None,
        seed: 0,
    };
    ExtraTrees::new(settings, 2, actions)
        .unwrap()
        .with_min_samples_leaf(2)
        .unwrap()
}

fn queries(c: &mut Criterion) {
    let motor =
        DiscreteActions::new(DcMotor::default(), vec![-10.0, -5.0, 0.0, 5.0, 10.0]).unwrap();
    let samples = Samples::uniform(&motor, 15_000, 1).unwrap();
    let mut q = mushroom_trees(5);
    let inputs = rlcontrol::approx::StateActions {
        dimension: 2,
        states: samples.states.clone(),
        actions: samples.actions.clone(),
    };
    rlcontrol::approx::QRegressor::fit(&mut q, &inputs, &samples.rewards).unwrap();
    let points = &samples.next_states;
    let mut out = vec![0.0; samples.rewards.len() * 5];
    let mut group = c.benchmark_group("extra_trees");
    group.sample_size(10);
    group.bench_function("q_values_point", |b| {
        b.iter(|| {
            use rayon::prelude::*;
            out.par_chunks_mut(5)
                .zip(points.par_chunks(2))
                .for_each(|(row, x)| q.q_values(x, &mut (), row));
        })
    });
    group.bench_function("q_values_batch", |b| {
        b.iter(|| q.q_values_batch(points, &mut out))
    });
    group.finish();
}

criterion_group!(benches, offline, queries);

fn main() {
    if let Ok(dir) = std::env::var("RLCONTROL_PEER_DIR") {
        peer::run(std::path::Path::new(&dir));
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}

/// The extra-trees side of `benchmarks/peers/extra_trees_sklearn.py`, in the directory `DIR`
/// the script gives in `RLCONTROL_PEER_DIR`:
///
/// - Rosenbrock: reads `rosenbrock_train.csv` and `rosenbrock_test.csv` (rows `x1,x2,y`), fits
///   the extra-trees regressor with mushroom's settings, writes its held-out predictions to
///   `rosenbrock_rlcontrol.csv`;
/// - DC motor: fitted Q-iteration with mushroom's settings (15000 uniform samples, 5 actions,
///   20 iterations), its greedy return from `[−π, 0]` over the preset's 300 steps, and the same
///   with a minimum leaf size of 1, each for the trees' seeds 0 to `RLCONTROL_PEER_FQI_SEEDS − 1`
///   (default: 0 only; the samples, rows `x1,x2,u,r,x1',x2'`, in
///   `motor_samples.csv`); then the Bellman targets `r + γ max_u Q̂(x', u)` of the
///   first result on those samples
///   (`motor_train.csv`) and on 5000 other uniform samples (`motor_test.csv`), rows
///   `x1,x2,u,q`, and the held-out predictions of the per-action extra-trees fitted to the
///   first (`motor_rlcontrol.csv`);
/// - LSTD-Q: the rate of one policy evaluation of LSPI on the DC motor against faer's matrix
///   product on this machine (see `lstdq_rates`).
///
/// Prints one JSON object of the timings and results.
mod peer {
    use super::*;
    use rlcontrol::approx::nonparametric::ExtraTreesRegressor;
    use rlcontrol::approx::{QRegressor, StateActions};
    use rlcontrol::eval::greedy_return;
    use std::io::Write;
    use std::path::Path;
    use std::time::Instant;

    fn read(path: &Path, columns: usize) -> Vec<Vec<f64>> {
        let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
        text.lines()
            .filter(|l| !l.trim().is_empty())
            .map(|l| {
                let row: Vec<f64> = l.split(',').map(|v| v.trim().parse().unwrap()).collect();
                assert_eq!(row.len(), columns, "{path:?}: {l}");
                row
            })
            .collect()
    }

    fn write(path: &Path, rows: impl Iterator<Item = String>) {
        let mut file = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
        for row in rows {
            writeln!(file, "{row}").unwrap();
        }
    }

    /// `r_i + γ max_u Q̂(x'_i, u)` (0 bootstrap at a terminal `x'_i`).
    fn targets(q: &ExtraTrees, samples: &Samples, gamma: f64) -> Vec<f64> {
        let actions = q.num_actions();
        let mut values = vec![0.0; samples.rewards.len() * actions];
        q.q_values_batch(&samples.next_states, &mut values);
        values
            .chunks(actions)
            .enumerate()
            .map(|(i, row)| {
                let next = if samples.terminal[i] {
                    0.0
                } else {
                    row.iter().copied().fold(f64::NEG_INFINITY, f64::max)
                };
                samples.rewards[i] + gamma * next
            })
            .collect()
    }

    fn inputs(samples: &Samples) -> StateActions {
        StateActions {
            dimension: 2,
            states: samples.states.clone(),
            actions: samples.actions.clone(),
        }
    }

    fn rows(samples: &Samples, q: &[f64]) -> impl Iterator<Item = String> {
        (0..q.len()).map(move |i| {
            let x = &samples.states[2 * i..2 * i + 2];
            format!("{:?},{:?},{},{:?}", x[0], x[1], samples.actions[i], q[i])
        })
    }

    pub(super) fn run(dir: &Path) {
        // Rosenbrock.
        let train = read(&dir.join("rosenbrock_train.csv"), 3);
        let test = read(&dir.join("rosenbrock_test.csv"), 3);
        let states: Vec<f64> = train.iter().flat_map(|r| [r[0], r[1]]).collect();
        let values: Vec<f64> = train.iter().map(|r| r[2]).collect();
        let queries: Vec<f64> = test.iter().flat_map(|r| [r[0], r[1]]).collect();
        let settings = mushroom_trees(1).settings().clone();
        let mut regressor = ExtraTreesRegressor::new(settings, 2)
            .unwrap()
            .with_min_samples_leaf(2)
            .unwrap();
        let start = Instant::now();
        regressor.fit(&states, &values).unwrap();
        let fit = start.elapsed().as_secs_f64();
        let mut predictions = vec![0.0; test.len()];
        let start = Instant::now();
        regressor.predict_batch(&queries, &mut predictions);
        let predict = start.elapsed().as_secs_f64();
        let start = Instant::now();
        let pointwise: Vec<f64> = {
            use rayon::prelude::*;
            queries
                .par_chunks(2)
                .map(|x| regressor.predict(x))
                .collect()
        };
        let predict_point = start.elapsed().as_secs_f64();
        assert_eq!(pointwise, predictions);
        write(
            &dir.join("rosenbrock_rlcontrol.csv"),
            predictions.iter().map(|y| format!("{y:?}")),
        );

        // DC motor: fitted Q-iteration with mushroom's settings.
        let motor =
            DiscreteActions::new(DcMotor::default(), vec![-10.0, -5.0, 0.0, 5.0, 10.0]).unwrap();
        let gamma = motor.gamma();
        let settings = FittedQIteration {
            max_iterations: 20,
            ..FittedQIteration::default()
        };
        let samples = Samples::uniform(&motor, 15_000, 1).unwrap();
        write(
            &dir.join("motor_samples.csv"),
            (0..samples.rewards.len()).map(|i| {
                let (x, y) = (&samples.states[2 * i..], &samples.next_states[2 * i..]);
                format!(
                    "{:?},{:?},{},{:?},{:?},{:?}",
                    x[0], x[1], samples.actions[i], samples.rewards[i], y[0], y[1]
                )
            }),
        );
        let steps = DcMotor::default().preset().evaluation_steps;
        // With mushroom's minimum leaf size 2, and with 1 (what `rlcontrol fit` grows); the
        // trees' seeds 0 … RLCONTROL_PEER_FQI_SEEDS − 1 (default 1: seed 0 only).
        let seeds: u64 = std::env::var("RLCONTROL_PEER_FQI_SEEDS")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(1)
            .max(1);
        let mut runs = Vec::new();
        for leaf in [2, 1] {
            for seed in 0..seeds {
                let trees = ExtraTrees::new(
                    ExtraTreesSettings {
                        seed,
                        ..mushroom_trees(5).settings().clone()
                    },
                    2,
                    5,
                )
                .unwrap()
                .with_min_samples_leaf(leaf)
                .unwrap();
                let start = Instant::now();
                let result = settings.solve(&Batch::new(&samples, gamma, trees)).unwrap();
                let seconds = start.elapsed().as_secs_f64();
                let ret = greedy_return(&motor, &result.q, motor.test_state(), steps);
                runs.push((leaf, seed, result, seconds, ret));
            }
        }
        let fqi: Vec<_> = runs
            .iter()
            .map(|(leaf, seed, result, seconds, ret)| {
                serde_json::json!({"min_samples_leaf": leaf, "seed": seed, "seconds": seconds,
                    "iterations": result.iterations,
                    "termination": result.termination.to_string(), "return_from_x0": ret,
                    "steps": steps})
            })
            .collect();
        let result = runs.swap_remove(0).2;

        // Bellman targets of the result, fitted on the training samples.
        let held_out = Samples::uniform(&motor, 5_000, 2).unwrap();
        let (q_train, q_test) = (
            targets(&result.q, &samples, gamma),
            targets(&result.q, &held_out, gamma),
        );
        write(&dir.join("motor_train.csv"), rows(&samples, &q_train));
        write(&dir.join("motor_test.csv"), rows(&held_out, &q_test));
        let mut fitted = mushroom_trees(5);
        let start = Instant::now();
        fitted.fit(&inputs(&samples), &q_train).unwrap();
        let motor_fit = start.elapsed().as_secs_f64();
        // Each action's ensemble over the held-out states of that action.
        let start = Instant::now();
        let mut motor_predictions = vec![0.0; q_test.len()];
        for j in 0..5 {
            let mine: Vec<usize> = (0..q_test.len())
                .filter(|&i| held_out.actions[i] == j)
                .collect();
            let points: Vec<f64> = mine
                .iter()
                .flat_map(|&i| [held_out.states[2 * i], held_out.states[2 * i + 1]])
                .collect();
            let mut out = vec![0.0; mine.len()];
            fitted.forest(j).unwrap().predict_batch(&points, &mut out);
            for (&i, y) in mine.iter().zip(out) {
                motor_predictions[i] = y;
            }
        }
        let motor_predict = start.elapsed().as_secs_f64();
        write(
            &dir.join("motor_rlcontrol.csv"),
            motor_predictions.iter().map(|y| format!("{y:?}")),
        );
        println!(
            "{}",
            serde_json::json!({
                "threads": rayon::current_num_threads(),
                "rosenbrock": {"fit_seconds": fit, "predict_seconds": predict,
                    "predict_point_seconds": predict_point},
                "fqi": fqi,
                "motor": {"fit_seconds": motor_fit, "predict_seconds": motor_predict},
                "lstdq": lstdq_rates(&motor),
            })
        );
    }

    /// The median of `runs` timings of `f`, in seconds.
    fn median_seconds(runs: usize, mut f: impl FnMut()) -> f64 {
        let mut times: Vec<f64> = (0..runs)
            .map(|_| {
                let start = Instant::now();
                f();
                start.elapsed().as_secs_f64()
            })
            .collect();
        times.sort_by(f64::total_cmp);
        times[times.len() / 2]
    }

    /// LSTD-Q on the DC motor (15000 uniform samples, 15 × 9 RBFs × 5 actions) against faer's
    /// matrix product here: the setup (features, the policy-independent blocks), one policy
    /// evaluation at LSPI's final policy and its rate (`2·N²` flops per non-terminal sample
    /// for the cross blocks, `2/3·n³` for the LU), and faer's `Φᵀ Φ'` (15000 × 135, the
    /// evaluation's kind of product) on one thread and as two independent products on two.
    fn lstdq_rates(motor: &DiscreteActions<DcMotor>) -> serde_json::Value {
        use faer::{Accum, Mat, Par};
        use rlcontrol::offline::LstdqProblem;
        let samples = Samples::uniform(motor, 15_000, 1).unwrap();
        let rbf = RbfGrid::uniform(&[-PI, -16.0 * PI], &[PI, 16.0 * PI], &[15, 9], 1.0).unwrap();
        let lspi = Lspi {
            initial_policy: InitialPolicy::Constant(0),
            ..Lspi::default()
        };
        let batch = Batch::new(&samples, motor.gamma(), LinearQ::zeros(rbf.clone(), 5));
        let theta = lspi.solve(&batch).unwrap().q.theta;
        let setup = median_seconds(5, || {
            std::hint::black_box(LstdqProblem::new(&rbf, 5, motor.gamma(), &samples).unwrap());
        });
        let problem = LstdqProblem::new(&rbf, 5, motor.gamma(), &samples).unwrap();
        let mut next_actions = vec![0; problem.num_samples()];
        problem.greedy_next_actions(&theta, &mut next_actions);
        let evaluate = median_seconds(10, || {
            std::hint::black_box(problem.evaluate(&next_actions, 0.0).unwrap());
        });
        let (n, basis) = (problem.num_parameters() as f64, 135.0);
        let live = samples.terminal.iter().filter(|&&t| !t).count() as f64;
        let flops = 2.0 * basis * basis * live + 2.0 * n * n * n / 3.0;
        let filled = |seed: usize| {
            Mat::from_fn(15_000, 135, |i, j| {
                ((i * 31 + j * 17 + seed * 7) % 101) as f64 / 101.0 - 0.5
            })
        };
        let (lhs, rhs) = (filled(1), filled(2));
        let mut out = [Mat::<f64>::zeros(135, 135), Mat::<f64>::zeros(135, 135)];
        let product = |out: &mut Mat<f64>| {
            faer::linalg::matmul::matmul(out, Accum::Replace, lhs.transpose(), &rhs, 1.0, Par::Seq)
        };
        let gemm_flops = 2.0 * 135.0 * 135.0 * 15_000.0;
        let one = median_seconds(20, || product(&mut out[0]));
        let two = median_seconds(20, || {
            let [first, second] = &mut out;
            rayon::join(|| product(first), || product(second));
        });
        serde_json::json!({
            "setup_seconds": setup,
            "evaluate_seconds": evaluate,
            "evaluate_gflops": flops / evaluate / 1e9,
            "gemm_gflops_1_thread": gemm_flops / one / 1e9,
            "gemm_gflops_2_threads": 2.0 * gemm_flops / two / 1e9,
        })
    }
}
