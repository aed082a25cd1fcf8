//! Chapters 7–8: the Rosenbrock fits of Ex. 7.1–7.2 (pyramidal BFs, normalized RBFs, local
//! linear regression), and on the DC motor the near-optimal reference of fuzzy Q-iteration
//! (Alg. 8.1) on a fine grid, fitted Q-iteration with LLR (Alg. 8.2, Ex. 8.1) and LSPI
//! (Alg. 8.4, Ex. 8.2). The DC-motor fits are
//! [`FitExperiment`](crate::experiment::FitExperiment)s run from the same files as
//! `experiments/`; the learned policies are compared with the reference's return.

use rand::RngExt;

use super::{Check, Report, experiment, number, wrong_kind};
use crate::approx::basis::{RbfGrid, TriangularGrid};
use crate::approx::least_squares::LeastSquaresFit;
use crate::approx::nonparametric::LlrRegressor;
use crate::approx::{Features, SparseFeatures};
use crate::error::{Error, Result};
use crate::experiment::{Experiment, FitResult};
use crate::observe::NoObserver;
use crate::random::seeded;
use crate::solver::Termination;

const ROSENBROCK: &str = "§7 Rosenbrock fits (Ex. 7.1-7.2)";
const FUZZY: &str = "§8 fuzzy QI reference";
const FITTED: &str = "§8 fitted QI, LLR (Ex. 8.1)";
const LSPI: &str = "§8 LSPI (Ex. 8.2)";

const FUZZY_FILE: (&str, &str) = experiment_file!("dc_motor_fuzzy_q_iteration.toml");
const LSPI_FILE: (&str, &str) = experiment_file!("dc_motor_lspi.toml");
const LLR_FILE: (&str, &str) = experiment_file!("dc_motor_fitted_llr.toml");

/// Learned policies must have a return within this fraction of the reference's.
const RETURN_MARGIN: f64 = 0.02;

/// The slightly modified Rosenbrock function of Ex. 7.1,
/// `g(x) = (1 − x1)² + 100 ((x2 + 1.5) − x1²)²`.
fn rosenbrock(x: &[f64]) -> f64 {
    (1.0 - x[0]).powi(2) + 100.0 * ((x[1] + 1.5) - x[0] * x[0]).powi(2)
}

/// The mean squared error of `predict` on the 31 × 31 grid of `[−2, 2] × [−1.5, 1.5]`.
fn grid_mse(predict: &mut dyn FnMut(&[f64]) -> f64) -> f64 {
    let mut total = 0.0;
    for i in 0..31 {
        for j in 0..31 {
            let x = [-2.0 + 4.0 * i as f64 / 30.0, -1.5 + 3.0 * j as f64 / 30.0];
            total += (predict(&x) - rosenbrock(&x)).powi(2);
        }
    }
    total / 961.0
}

/// The grid MSE of the least-squares fit of `features` to the samples.
fn linear_mse<F: Features>(features: &F, states: &[f64], targets: &[f64]) -> Result<f64> {
    let theta = LeastSquaresFit::default().fit_features(features, states, targets)?;
    let mut phi = SparseFeatures::default();
    Ok(grid_mse(&mut |x| {
        features.eval(x, &mut phi);
        phi.dot(&theta, 0)
    }))
}

/// "Same order as the literature": within a factor of 3 either way.
fn same_order(computed: f64, literature: f64) -> bool {
    (literature / 3.0..=literature * 3.0).contains(&computed)
}

/// Ex. 7.1–7.2: 200 uniform samples of the Rosenbrock function fitted by 6 × 6 pyramidal BFs,
/// 6 × 6 normalized RBFs and LLR (K = 5). Statistical (the MSE depends on the samples); runs
/// in a fraction of a second.
pub fn rosenbrock_checks(progress: &mut dyn FnMut(&Check)) -> Result<Vec<Check>> {
    let mut report = Report::new(progress);
    rosenbrock_fits(&mut report)?;
    Ok(report.finish())
}

fn rosenbrock_fits(report: &mut Report<'_>) -> Result<()> {
    let mut rng = seeded(7);
    let mut states = Vec::with_capacity(400);
    for _ in 0..200 {
        states.push(rng.random_range(-2.0..2.0));
        states.push(rng.random_range(-1.5..1.5));
    }
    let targets: Vec<f64> = states.chunks(2).map(rosenbrock).collect();
    let (low, high) = ([-2.0, -1.5], [2.0, 1.5]);
    let pyramidal = linear_mse(
        &TriangularGrid::uniform(&low, &high, &[6, 6])?,
        &states,
        &targets,
    )?;
    let rbf = linear_mse(
        &RbfGrid::uniform(&low, &high, &[6, 6], 1.0)?,
        &states,
        &targets,
    )?;
    let mut llr = LlrRegressor::new(5, vec![0.5, 1.0 / 1.5])?;
    llr.fit(&states, &targets)?;
    let mut scratch = Default::default();
    let local = grid_mse(&mut |x| llr.predict(x, &mut scratch));
    for (name, mse, literature) in [
        ("MSE, 6x6 pyramidal BFs, 200 samples", pyramidal, 4035.0),
        ("MSE, 6x6 normalized RBFs, 200 samples", rbf, 4263.0),
        ("MSE, LLR K = 5, W = diag(1/2, 1/1.5)", local, 4018.0),
    ] {
        report.push(Check::statistical(
            ROSENBROCK,
            name,
            format!("{mse:.0}"),
            format!("about {literature:.0} (depends on the samples)"),
            same_order(mse, literature),
        ));
    }
    Ok(())
}

/// A fit of an experiment file, run and evaluated from the test state `[−π, 0]`.
struct Evaluated {
    result: FitResult,
    /// The state after the 0.8 s test trajectory.
    end: [f64; 2],
}

impl Evaluated {
    /// The discounted return from `[−π, 0]` over the file's evaluation steps (300).
    fn value(&self) -> f64 {
        self.result.return_from_x0
    }
}

/// Runs the fit of `file` on its system and evaluates it.
fn run_fit(file: (&str, &str)) -> Result<Evaluated> {
    let Experiment::Fit(experiment) = experiment(file)? else {
        return Err(wrong_kind(file.0, "a fit experiment"));
    };
    let result = experiment.run(&mut NoObserver)?;
    let end = match result.test_trajectory.final_state() {
        &[angle, velocity] => [angle, velocity],
        other => {
            return Err(Error::Shape(format!(
                "the DC motor's state has 2 coordinates, the test trajectory ends in {other:?}"
            )));
        }
    };
    Ok(Evaluated { result, end })
}

fn near_zero(end: [f64; 2]) -> bool {
    end[0].abs() < 0.2 && end[1].abs() < 0.5
}

/// The fuzzy-Q-iteration reference of the DC motor (201 × 101 grid, 5 actions): it converges
/// and its policy brings the motor near 0 within 0.8 s. Exact checks; the fit takes seconds.
pub fn fuzzy_reference_checks(progress: &mut dyn FnMut(&Check)) -> Result<Vec<Check>> {
    let mut report = Report::new(progress);
    fuzzy_reference(&mut report)?;
    Ok(report.finish())
}

/// Runs the reference fit and pushes its checks; returns its return from `[−π, 0]`.
fn fuzzy_reference(report: &mut Report<'_>) -> Result<f64> {
    let reference = run_fit(FUZZY_FILE)?;
    let r = &reference.result;
    let residual = r.residuals.last().copied().unwrap_or(f64::NAN);
    report.push(Check::new(
        FUZZY,
        "201x101 pyramidal grid, 5 actions",
        format!(
            "{} after {} iterations, residual {:.1e}",
            r.termination, r.iterations, residual
        ),
        "converges (a gamma-contraction)",
        r.termination == Termination::Converged,
    ));
    report.push(Check::new(
        FUZZY,
        "reference return from [-pi, 0] (300 steps)",
        number(reference.value()),
        "its state after 0.8 s is near 0",
        near_zero(reference.end),
    ));
    Ok(reference.value())
}

/// The learned policy's return against the reference's, and where it leaves the motor.
fn policy_checks(report: &mut Report<'_>, section: &'static str, run: &Evaluated, reference: f64) {
    report.push(Check::new(
        section,
        "return from [-pi, 0] (300 steps)",
        number(run.value()),
        format!(
            "within {:.0}% of the reference {}",
            RETURN_MARGIN * 100.0,
            number(reference)
        ),
        run.value() >= reference * (1.0 + RETURN_MARGIN),
    ));
    report.push(Check::new(
        section,
        "state after 0.8 s from [-pi, 0]",
        format!("({}, {})", number(run.end[0]), number(run.end[1])),
        "near 0 (|alpha| < 0.2, |alpha'| < 0.5)",
        near_zero(run.end),
    ));
}

/// The checks of chapters 7–8, reported to `progress` one by one.
pub fn checks(progress: &mut dyn FnMut(&Check)) -> Result<Vec<Check>> {
    let mut report = Report::new(progress);
    rosenbrock_fits(&mut report)?;
    let reference = fuzzy_reference(&mut report)?;

    // Ex. 8.1: fitted Q-iteration with LLR ends in a limit cycle.
    let llr = run_fit(LLR_FILE)?;
    let o = &llr.result;
    let ending = match o.termination.period() {
        Some(p) => format!("oscillating (period {p}) after {} iterations", o.iterations),
        None => format!("{} after {} iterations", o.termination, o.iterations),
    };
    report.push(Check::statistical(
        FITTED,
        "15000 samples, precision 0.001",
        ending,
        "oscillation between two nearby solutions after 63 iterations",
        o.termination.period() == Some(2),
    ));
    policy_checks(&mut report, FITTED, &llr, reference);

    // Ex. 8.2: LSPI converges in about 12 iterations.
    let lspi = run_fit(LSPI_FILE)?;
    let o = &lspi.result;
    report.push(Check::statistical(
        LSPI,
        "15x9 RBFs, 15000 samples: iterations",
        format!("{} after {}", o.termination, o.iterations),
        "converges in 12 iterations",
        o.termination == Termination::Converged && o.iterations.abs_diff(12) <= 2,
    ));
    policy_checks(&mut report, LSPI, &lspi, reference);
    Ok(report.finish())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_built_in_files_are_fits_on_the_dc_motor() {
        for file in [FUZZY_FILE, LSPI_FILE, LLR_FILE] {
            let Experiment::Fit(fit) = experiment(file).unwrap() else {
                panic!("{} is not a fit", file.0);
            };
            assert_eq!(fit.system, "dc-motor", "{}", file.0);
        }
    }

    #[test]
    fn the_rosenbrock_function_is_modified_as_in_ex_7_1() {
        assert_eq!(rosenbrock(&[1.0, -0.5]), 0.0);
        assert_eq!(rosenbrock(&[0.0, -1.5]), 1.0);
        assert!(same_order(4035.0 * 2.9, 4035.0) && !same_order(4035.0 / 3.1, 4035.0));
    }
}
