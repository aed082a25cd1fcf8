//! The task criteria on hand-made trajectories: spinning and balancing pendulums, motors that
//! end inside and outside their bounds, cars, poles, goals.

use std::f64::consts::PI;

use super::*;
use crate::systems::{
    Acrobot, CarOnHill, CartPole, DcMotor, DoubleIntegrator, MountainCar, Pendulum, RobotArm,
};

/// A record of the states `states` (each of `dimension` values), with zero actions and the
/// rewards given (zeros when empty).
fn record(dimension: usize, states: &[f64], rewards: &[f64]) -> TrajectoryRecord {
    let steps = states.len() / dimension - 1;
    TrajectoryRecord {
        dimension,
        states: states.to_vec(),
        actions: vec![0.0; steps],
        action_dimension: 1,
        rewards: if rewards.is_empty() {
            vec![0.0; steps]
        } else {
            rewards.to_vec()
        },
    }
}

/// 600 steps of the pendulum whose states are `f(k)`.
fn pendulum(f: impl Fn(usize) -> [f64; 2]) -> TrajectoryRecord {
    let states: Vec<f64> = (0..=600).flat_map(f).collect();
    record(2, &states, &[])
}

#[test]
fn a_pendulum_that_spins_through_the_top_fails_and_one_that_balances_passes() {
    let task = Pendulum::default().preset().task;
    assert_eq!(task.steps, 600);
    // Spinning at 40 rad/s: the angle passes 0 every 0.16 s.
    let spinning = pendulum(|k| [wrap_angle(-PI + 40.0 * 0.005 * k as f64), 40.0]);
    let outcome = task.judge(&spinning);
    assert!(!outcome.met, "{outcome:?}");
    assert!(outcome.detail.contains("|α̇| 40.0"), "{}", outcome.detail);
    // Through the top slowly, then down again in the last second.
    let falling = pendulum(|k| {
        let t = k as f64 * 0.005;
        if t < 2.5 {
            [-PI + t * 1.2, 1.2]
        } else {
            [(t - 2.5) * 1.5, 1.5]
        }
    });
    assert!(!task.judge(&falling).met);
    // Swung up within 2 s, then balanced near the reference's end (−0.22, 0.05).
    let balancing = pendulum(|k| {
        if k < 400 {
            [-PI + PI * k as f64 / 400.0, 8.0]
        } else {
            [-0.22 + 0.001 * (k % 3) as f64, 0.05]
        }
    });
    let outcome = task.judge(&balancing);
    assert!(outcome.met, "{outcome:?}");
    assert!(
        outcome.detail.starts_with("ends at (-0.22, 0.05)"),
        "{}",
        outcome.detail
    );
    // Unwrapped angles count as their wrapped values: 2π − 0.1 is −0.1 from upright.
    let unwrapped = pendulum(|_| [2.0 * PI - 0.1, 0.0]);
    assert!(task.judge(&unwrapped).met);
    // Up for the last 0.5 s only: not the whole second.
    let late = pendulum(|k| if k > 500 { [0.0, 0.0] } else { [-PI, 0.0] });
    assert!(!task.judge(&late).met);
    // A rollout shorter than the window fails, saying why.
    let short = record(2, &[0.0; 20], &[]);
    let outcome = task.judge(&short);
    assert!(
        !outcome.met && outcome.detail.contains("shorter than 1 s"),
        "{outcome:?}"
    );
    assert_eq!(
        task.thresholds(),
        "|wrapped α| < 0.3 rad and |α̇| < 2 rad/s at every step of the last 1 s"
    );
}

#[test]
fn a_motor_settles_within_the_bounds_at_the_end() {
    let task = DcMotor::default().preset().task;
    let ends = |x: [f64; 2]| task.judge(&record(2, &[-PI, 0.0, -1.0, 20.0, x[0], x[1]], &[]));
    let reference = ends([0.10, 0.007]);
    assert!(reference.met, "{reference:?}");
    assert_eq!(reference.detail, "ends at (0.10, 0.007)");
    let off = ends([0.16, 0.0]);
    assert!(!off.met);
    assert_eq!(off.detail, "ends at (0.16, 0); outside: |α| = 0.16");
    assert!(!ends([0.0, 0.6]).met && !ends([-0.2, -0.6]).met && ends([-0.14, -0.4]).met);
    // The motor's angle is no wrapped angle: −π is not near 0.
    assert!(!ends([PI, 0.0]).met);
    assert!(!ends([f64::NAN, 0.0]).met);
    assert!(!task.judge(&TrajectoryRecord::default()).met);
    assert_eq!(task.name, "settled near 0");
    assert_eq!(
        task.thresholds(),
        "|α| < 0.15 rad and |α̇| < 0.5 rad/s at the end of the rollout"
    );
}

#[test]
fn the_car_must_reach_the_top() {
    let task = CarOnHill::default().preset().task;
    let top = record(2, &[-0.5, 0.0, 0.2, 1.0, 1.01, 2.0], &[0.0, 1.0]);
    let outcome = task.judge(&top);
    assert!(outcome.met, "{outcome:?}");
    assert_eq!(outcome.detail, "at step 2, ends at (1.01, 2.00)");
    let left = record(2, &[-0.5, 0.0, -1.01, -1.0], &[-1.0]);
    assert!(!task.judge(&left).met);
    let still = record(2, &[-0.5, 0.0, -0.5, 0.0], &[0.0]);
    assert!(!task.judge(&still).met);
}

#[test]
fn the_cart_pole_must_balance_500_steps() {
    let pole = CartPole::default();
    let task = pole.preset().task;
    assert_eq!(
        task.describe(),
        "balances 500 steps (|x| ≤ 2.4 m and |θ| ≤ 0.21 rad for 500 steps)"
    );
    let balanced: Vec<f64> = (0..=500).flat_map(|_| [0.1, 0.0, 0.01, 0.0]).collect();
    assert!(task.judge(&record(4, &balanced, &[])).met);
    // Falling at step 87: the rollout stops at the failing state.
    let mut falling: Vec<f64> = (0..87).flat_map(|_| [0.0, 0.0, 0.05, 0.0]).collect();
    falling.extend([0.0, 0.0, pole.theta_threshold + 0.01, 1.0]);
    let outcome = task.judge(&record(4, &falling, &[]));
    assert!(
        !outcome.met && outcome.detail.starts_with("fails at step 87"),
        "{outcome:?}"
    );
    // A rollout too short to tell.
    let short: Vec<f64> = (0..=100).flat_map(|_| [0.0; 4]).collect();
    assert!(!task.judge(&record(4, &short, &[])).met);
}

#[test]
fn mountain_car_and_acrobot_must_reach_their_goals_in_time() {
    let task = MountainCar::default().preset().task;
    let reaching: Vec<f64> = (0..=120)
        .flat_map(|k| [-0.5 + k as f64 / 120.0, 0.01])
        .collect();
    assert!(task.judge(&record(2, &reaching, &[])).met);
    let late: Vec<f64> = (0..=250)
        .flat_map(|k| [-0.5 + k as f64 / 250.0, 0.01])
        .collect();
    assert!(!task.judge(&record(2, &late, &[])).met);
    // At the goal's position but moving back: not the goal.
    assert!(!task.judge(&record(2, &[-0.5, 0.0, 0.55, -0.01], &[])).met);
    let task = Acrobot::default().preset().task;
    let up = record(4, &[0.0, 0.0, 0.0, 0.0, PI, 0.0, 0.0, 0.0], &[]);
    assert!(task.judge(&up).met);
    let down = record(4, &[0.0; 8], &[]);
    assert!(!task.judge(&down).met);
}

#[test]
fn arm_and_integrator_settle_near_zero() {
    let task = RobotArm::default().preset().task;
    let planned = [-PI, 0.0, -PI, 0.0, -0.006, 0.02, -0.03, -0.27];
    assert!(task.judge(&record(4, &planned, &[])).met);
    let fuzzy = [-PI, 0.0, -PI, 0.0, 1.66, -0.05, -0.13, -0.05];
    let outcome = task.judge(&record(4, &fuzzy, &[]));
    assert!(
        !outcome.met && outcome.detail.ends_with("|wrapped α₁| = 1.66"),
        "{outcome:?}"
    );
    let task = DoubleIntegrator::default().preset().task;
    assert!(task.judge(&record(2, &[-1.0, 0.0, -0.06, 0.0], &[])).met);
    assert!(!task.judge(&record(2, &[-1.0, 0.0, -0.06, 0.1], &[])).met);
    assert!(!task.judge(&record(2, &[-1.0, 0.0, 0.12, 0.0], &[])).met);
}

#[test]
fn every_preset_asks_for_a_rollout_its_evaluation_covers() {
    let systems = [
        DcMotor::default().preset(),
        Pendulum::default().preset(),
        CarOnHill::default().preset(),
        MountainCar::default().preset(),
        CartPole::default().preset(),
        Acrobot::default().preset(),
        DoubleIntegrator::default().preset(),
        RobotArm::default().preset(),
    ];
    for preset in systems {
        assert!(preset.task.steps >= 1 && preset.task.steps <= preset.evaluation_steps);
        assert!(!preset.task.name.is_empty() && !preset.task.thresholds().is_empty());
    }
    assert_eq!(short(0.007), "0.007");
    assert_eq!(short(-43.44), "-43.4");
    assert_eq!(
        [short(2.4e-5), short(-9e-15), short(f64::NAN)],
        ["0", "0", "NaN"]
    );
}
