//! SPEC §7–§8: the Rosenbrock fits of Ex. 7.1–7.2, and the DC-motor results of Ex. 8.1–8.2
//! against the fuzzy-Q-iteration reference. The batch runs use the same files as
//! `experiments/`.

use std::f64::consts::PI;

use anyhow::Result;
use rand::RngExt;
use rlcontrol::approx::basis::{RbfGrid, TriangularGrid};
use rlcontrol::approx::least_squares::LeastSquaresFit;
use rlcontrol::approx::nonparametric::LlrRegressor;
use rlcontrol::approx::{Features, SparseFeatures};
use rlcontrol::dp::Termination;
use rlcontrol::eval::{greedy_return, greedy_trajectory};
use rlcontrol::mdp::DiscreteActions;
use rlcontrol::offline::{FitConfig, FitOutcome, fit};
use rlcontrol::systems::DcMotor;

use super::Check;
use crate::format::number;

const ROSENBROCK: &str = "§7 Rosenbrock fits (Ex. 7.1-7.2)";
const FUZZY: &str = "§8 fuzzy QI reference";
const FITTED: &str = "§8 fitted QI, LLR (Ex. 8.1)";
const LSPI: &str = "§8 LSPI (Ex. 8.2)";

const FUZZY_FILE: &str = include_str!("../../../../../experiments/dc_motor_fuzzy_q_iteration.toml");
const LSPI_FILE: &str = include_str!("../../../../../experiments/dc_motor_lspi.toml");
const LLR_FILE: &str = include_str!("../../../../../experiments/dc_motor_fitted_llr.toml");

/// Learned policies must have a return within this fraction of the reference's.
const RETURN_MARGIN: f64 = 0.02;

/// `g(x) = (1 − x1)² + 100 ((x2 + 1.5) − x1²)²`.
fn rosenbrock(x: &[f64]) -> f64 {
    (1.0 - x[0]).powi(2) + 100.0 * ((x[1] + 1.5) - x[0] * x[0]).powi(2)
}

/// MSE on the 31 × 31 grid of `[−2, 2] × [−1.5, 1.5]`.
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

fn rosenbrock_checks(checks: &mut Vec<Check>) -> Result<()> {
    let mut rng = rlcontrol::random::seeded(7);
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
        checks.push(Check::statistical(
            ROSENBROCK,
            name,
            format!("{mse:.0}"),
            format!("about {literature:.0} (depends on the samples)"),
            same_order(mse, literature),
        ));
    }
    Ok(())
}

struct Evaluated {
    outcome: FitOutcome,
    value: f64,
    end: [f64; 2],
}

fn run_fit(text: &str) -> Result<Evaluated> {
    let config = FitConfig::from_toml(text)?;
    let motor = DiscreteActions::new(DcMotor::default(), config.actions.clone())?;
    let outcome = fit(&config, &motor)?;
    let value = greedy_return(&motor, &outcome.q, [-PI, 0.0], config.evaluation_steps);
    let trajectory = greedy_trajectory(&motor, &outcome.q, [-PI, 0.0], DcMotor::TEST_STEPS);
    let end = trajectory.states[DcMotor::TEST_STEPS];
    Ok(Evaluated {
        outcome,
        value,
        end,
    })
}

fn near_zero(end: [f64; 2]) -> bool {
    end[0].abs() < 0.2 && end[1].abs() < 0.5
}

fn policy_checks(checks: &mut Vec<Check>, section: &'static str, run: &Evaluated, reference: f64) {
    checks.push(Check::new(
        section,
        "return from [-pi, 0] (300 steps)",
        number(run.value),
        format!(
            "within {:.0}% of the reference {}",
            RETURN_MARGIN * 100.0,
            number(reference)
        ),
        run.value >= reference * (1.0 + RETURN_MARGIN),
    ));
    checks.push(Check::new(
        section,
        "state after 0.8 s from [-pi, 0]",
        format!("({}, {})", number(run.end[0]), number(run.end[1])),
        "near 0 (|alpha| < 0.2, |alpha'| < 0.5)".into(),
        near_zero(run.end),
    ));
}

pub fn checks() -> Result<Vec<Check>> {
    let mut checks = Vec::new();
    rosenbrock_checks(&mut checks)?;

    let reference = run_fit(FUZZY_FILE)?;
    let residual = reference
        .outcome
        .residuals
        .last()
        .copied()
        .unwrap_or(f64::NAN);
    checks.push(Check::new(
        FUZZY,
        "201x101 pyramidal grid, 5 actions",
        format!(
            "{} after {} iterations, residual {:.1e}",
            reference.outcome.termination, reference.outcome.iterations, residual
        ),
        "converges (a gamma-contraction)".into(),
        reference.outcome.termination == Termination::Converged,
    ));
    checks.push(Check::new(
        FUZZY,
        "reference return from [-pi, 0] (300 steps)",
        number(reference.value),
        "its state after 0.8 s is near 0".into(),
        near_zero(reference.end),
    ));

    let llr = run_fit(LLR_FILE)?;
    let o = &llr.outcome;
    let ending = match o.period {
        Some(p) => format!("oscillating (period {p}) after {} iterations", o.iterations),
        None => format!("{} after {} iterations", o.termination, o.iterations),
    };
    checks.push(Check::statistical(
        FITTED,
        "15000 samples, precision 0.001",
        ending,
        "oscillation between two nearby solutions after 63 iterations".into(),
        o.termination == Termination::Oscillating && o.period == Some(2),
    ));
    policy_checks(&mut checks, FITTED, &llr, reference.value);

    let lspi = run_fit(LSPI_FILE)?;
    checks.push(Check::statistical(
        LSPI,
        "15x9 RBFs, 15000 samples: iterations",
        format!(
            "{} after {}",
            lspi.outcome.termination, lspi.outcome.iterations
        ),
        "converges in 12 iterations".into(),
        lspi.outcome.termination == Termination::Converged
            && lspi.outcome.iterations.abs_diff(12) <= 2,
    ));
    policy_checks(&mut checks, LSPI, &lspi, reference.value);
    Ok(checks)
}
