//! Every policy learned offline on the DC motor drives `x0 = [−π, 0]` near 0 within 0.8 s,
//! with a return close to the fuzzy-Q-iteration reference (SPEC §8).

use std::f64::consts::PI;

use rlcontrol::approx::basis::{RbfGrid, TriangularGrid};
use rlcontrol::approx::nonparametric::{Llr, LlrSettings};
use rlcontrol::approx::{LinearQ, QApproximator};
use rlcontrol::data::Samples;
use rlcontrol::eval::{greedy_return, greedy_trajectory};
use rlcontrol::mdp::{DiscreteActions, System};
use rlcontrol::offline::{
    Batch, FittedQIteration, FuzzyQIteration, InitialPolicy, Lspi, ModelBased,
};
use rlcontrol::solver::{Solver, Termination};
use rlcontrol::systems::DcMotor;

/// Returns are measured over 300 steps; learned policies must be within this fraction of the
/// reference return (the reference is near-optimal, so they are at most this much worse).
const MARGIN: f64 = 0.02;

fn motor() -> DiscreteActions<DcMotor> {
    DiscreteActions::new(DcMotor::default(), vec![-10.0, -5.0, 0.0, 5.0, 10.0]).unwrap()
}

fn reference(system: &DiscreteActions<DcMotor>) -> f64 {
    let grid = TriangularGrid::uniform(&[-PI, -16.0 * PI], &[PI, 16.0 * PI], &[101, 51]).unwrap();
    let result = FuzzyQIteration {
        tolerance: 1e-8,
        max_iterations: 10_000,
        ..Default::default()
    }
    .solve(&ModelBased {
        system,
        basis: grid,
    })
    .unwrap();
    assert_eq!(result.termination, Termination::Converged);
    check_policy("fuzzy Q-iteration", system, &result.q, None)
}

/// Asserts the greedy trajectory from [−π, 0] is near 0 after 0.8 s; returns its return.
fn check_policy<Q: QApproximator>(
    name: &str,
    system: &DiscreteActions<DcMotor>,
    q: &Q,
    reference: Option<f64>,
) -> f64 {
    let trajectory = greedy_trajectory(system, q, [-PI, 0.0], DcMotor::TEST_STEPS);
    let end = trajectory.states[DcMotor::TEST_STEPS];
    assert!(
        end[0].abs() < 0.2 && end[1].abs() < 0.5,
        "{name}: after 0.8 s the state is {end:?}"
    );
    let value = greedy_return(system, q, [-PI, 0.0], 300);
    if let Some(reference) = reference {
        assert!(
            value >= reference * (1.0 + MARGIN),
            "{name}: return {value} vs reference {reference}"
        );
        println!("{name}: return {value:.3}, reference {reference:.3}");
    }
    value
}

#[test]
fn learned_policies_reach_the_reference() {
    let system = motor();
    let reference = reference(&system);
    let samples = Samples::uniform(&system, 15_000, 1).unwrap();

    let rbf = RbfGrid::uniform(&[-PI, -16.0 * PI], &[PI, 16.0 * PI], &[15, 9], 1.0).unwrap();
    let lspi = Lspi {
        initial_policy: InitialPolicy::Constant(0),
        ..Lspi::default()
    }
    .solve(&Batch::new(
        &samples,
        system.gamma(),
        LinearQ::zeros(rbf, 5),
    ))
    .unwrap();
    assert_eq!(lspi.termination, Termination::Converged);
    check_policy("LSPI", &system, &lspi.q, Some(reference));

    let llr = Llr::new(LlrSettings::new(10, vec![1.0 / PI, 1.0 / (16.0 * PI)], 5)).unwrap();
    let fitted = FittedQIteration {
        tolerance: 1e-3,
        max_iterations: 500,
        oscillation_window: 10,
        smoother_shortcut: true,
    }
    .solve(&Batch::new(&samples, system.gamma(), llr))
    .unwrap();
    assert_eq!(fitted.termination, Termination::Converged);
    check_policy("fitted QI with LLR", &system, &fitted.q, Some(reference));
}

#[test]
fn the_llr_shortcut_follows_the_generic_fitted_q_iteration() {
    let system = motor();
    let samples = Samples::uniform(&system, 2000, 4).unwrap();
    let llr = || Llr::new(LlrSettings::new(8, vec![1.0 / PI, 1.0 / (16.0 * PI)], 5)).unwrap();
    let settings = FittedQIteration {
        tolerance: 1e-3,
        max_iterations: 30,
        oscillation_window: 0,
        smoother_shortcut: true,
    };
    let fast = settings
        .solve(&Batch::new(&samples, system.gamma(), llr()))
        .unwrap();
    let generic = FittedQIteration {
        smoother_shortcut: false,
        ..settings
    }
    .solve(&Batch::new(&samples, system.gamma(), llr()))
    .unwrap();
    assert_eq!(fast.iterations, generic.iterations);
    for (a, b) in fast.residuals.iter().zip(&generic.residuals) {
        assert!((a - b).abs() <= 1e-9 * b.abs().max(1.0), "{a} vs {b}");
    }
}

/// LLR's safeguard (on by default): with few neighbours the plain affine fit extrapolates at
/// the saturated edges of the box and fitted Q-iteration diverges; clipped to the neighbours'
/// values every target stays within `max|r| / (1 − γ)` of zero, so it cannot.
#[test]
fn clipping_llr_to_its_neighbours_keeps_fitted_q_iteration_bounded() {
    let system = motor();
    let samples = Samples::uniform(&system, 4000, 1).unwrap();
    let weights = vec![1.0 / PI, 1.0 / (16.0 * PI)];
    let settings = FittedQIteration {
        tolerance: 1e-3,
        max_iterations: 200,
        oscillation_window: 10,
        smoother_shortcut: true,
    };
    let fit = |clip: bool| {
        let llr = Llr::new(LlrSettings::new(3, weights.clone(), 5).with_clip(clip)).unwrap();
        settings
            .solve(&Batch::new(&samples, system.gamma(), llr))
            .unwrap()
    };
    let plain = fit(false);
    assert_eq!(
        plain.termination,
        Termination::Diverged,
        "{:?}",
        plain.residuals
    );
    let clipped = fit(true);
    assert_ne!(clipped.termination, Termination::Diverged);
    // max|r| ≤ 5 π² + 0.01 (16 π)² + 0.01 · 10² on the box.
    let bound = (5.0 * PI * PI + 0.01 * (16.0 * PI).powi(2) + 1.0) / (1.0 - system.gamma());
    for i in 0..clipped.q.len() {
        let q = clipped.q.value(i).unwrap();
        assert!(q.abs() <= bound, "q_{i} = {q} beyond {bound}");
    }
    // (The generic loop follows this shortcut with the clip too: see
    // the_llr_shortcut_follows_the_generic_fitted_q_iteration, clipped by default.)
}
