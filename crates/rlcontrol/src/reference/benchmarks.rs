//! The further benchmark systems of the section beyond the notes, each solved by fuzzy
//! Q-iteration (Alg. 8.1) from its fit file: Gymnasium's cart-pole, mountain car and acrobot,
//! whose rewards are per step, so a return tells how many steps the policy lasted or took
//! (`Σ_{k<K} γ^k = (1 − γ^K)/(1 − γ)`), and the book's two-link robot arm over its 9 torque
//! pairs.

use super::{Check, Report, Source, experiment, wrong_kind};
use crate::experiment::{Experiment, FitResult};
use crate::observe::NoObserver;
use crate::systems::RobotArm;

const SECTION: &str = "benchmark systems";

const CART_POLE: (&str, &str) = experiment_file!("cart_pole_fuzzy_q_iteration.toml");
const MOUNTAIN_CAR: (&str, &str) = experiment_file!("mountain_car_fuzzy_q_iteration.toml");
const ACROBOT: (&str, &str) = experiment_file!("acrobot_fuzzy_q_iteration.toml");
const ARM: (&str, &str) = experiment_file!("robot_arm_fuzzy_q_iteration.toml");

fn fit(file: (&str, &str)) -> crate::Result<FitResult> {
    let Experiment::Fit(fit) = experiment(file)? else {
        return Err(wrong_kind(file.0, "a fit experiment"));
    };
    fit.run(&mut NoObserver)
}

/// The number of steps `K` whose rewards of `per_step` each, discounted by `gamma`, sum to
/// `value` (the closest integer).
fn steps_of(value: f64, per_step: f64, gamma: f64) -> f64 {
    (1.0 - (1.0 - gamma) * value / per_step).ln() / gamma.ln()
}

/// The checks, pushed into `report` one by one.
pub(super) fn checks(report: &mut Report<'_>) -> crate::Result<()> {
    let gamma: f64 = 0.99;
    let pole = fit(CART_POLE)?;
    let balanced = (1.0 - gamma.powi(500)) / (1.0 - gamma);
    report.push(Check::new(
        SECTION,
        Source::Toolbox,
        "cart-pole (Gymnasium), fuzzy QI 9^4: return from rest over the 500-step limit",
        format!("{:.6}", pole.return_from_x0),
        format!("{balanced:.6} (balanced all 500 steps)"),
        (pole.return_from_x0 - balanced).abs() < 1e-9,
    ));
    for (name, file, limit) in [
        (
            "mountain car (Gymnasium), fuzzy QI 101 x 101: steps from (-0.5, 0) to the flag",
            MOUNTAIN_CAR,
            200,
        ),
        (
            "acrobot (Gymnasium), fuzzy QI 11^4: steps from rest to the goal height",
            ACROBOT,
            500,
        ),
    ] {
        let result = fit(file)?;
        let steps = steps_of(result.return_from_x0, -1.0, gamma);
        report.push(Check::new(
            SECTION,
            Source::Toolbox,
            name,
            format!("{steps:.0} (return {:.6})", result.return_from_x0),
            format!("fewer than Gymnasium's limit of {limit}"),
            steps.round() < limit as f64 && (steps - steps.round()).abs() < 1e-6,
        ));
    }
    arm_checks(report)
}

fn arm_checks(report: &mut Report<'_>) -> crate::Result<()> {
    let gamma = RobotArm::default().gamma;
    let fuzzy = fit(ARM)?;
    // Held at rest at (−π, −π), the farthest from the goal, the arm earns −2π² per step.
    let held = -2.0 * std::f64::consts::PI.powi(2) * (1.0 - gamma.powi(300)) / (1.0 - gamma);
    report.push(Check::new(
        SECTION,
        Source::Toolbox,
        "two-link robot arm, fuzzy QI 11^4: return from (-pi, 0, -pi, 0) over 300 steps",
        format!("{:.4}", fuzzy.return_from_x0),
        format!("above {held:.4} (held at the start)"),
        fuzzy.return_from_x0 > held,
    ));
    Ok(())
}
