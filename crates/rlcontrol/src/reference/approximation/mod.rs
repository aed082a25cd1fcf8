//! Chapters 7–8: the Rosenbrock fits of Ex. 7.1–7.2 (pyramidal BFs, normalized RBFs, local
//! linear regression; in `rosenbrock.rs`), and on the DC motor the near-optimal reference of
//! fuzzy Q-iteration (Alg. 8.1) on a fine grid, fitted Q-iteration with LLR (Alg. 8.2,
//! Ex. 8.1) and LSPI (Alg. 8.4, Ex. 8.2), with the chattering of their control signals. The
//! DC-motor fits are [`FitExperiment`](crate::experiment::FitExperiment)s run from the same
//! files as `experiments/`; the learned policies are compared with the reference's return.
//! The sweep over LLR's K with and without its safeguard is its own section
//! ([`k_sweep_checks`], in `k_sweep.rs`): it takes too long for a debug build.

mod dc_motor;
mod gaussian;
mod k_sweep;
mod rosenbrock;
mod thorough;

pub use k_sweep::k_sweep_checks;

use super::{Check, Report, Source, experiment, number, wrong_kind};
use crate::error::{Error, Result};
use crate::experiment::{Experiment, FitResult};
use crate::observe::NoObserver;
use crate::solver::Termination;

const ROSENBROCK: &str = "§7 Rosenbrock fits (Ex. 7.1-7.2)";
const FUZZY: &str = "§8 fuzzy QI reference";
const FITTED: &str = "§8 fitted QI, LLR (Ex. 8.1)";
const LSPI: &str = "§8 LSPI (Ex. 8.2)";

const FUZZY_FILE: (&str, &str) = experiment_file!("dc_motor_fuzzy_q_iteration.toml");
const LSPI_FILE: (&str, &str) = experiment_file!("dc_motor_lspi.toml");
const LLR_FILE: (&str, &str) = experiment_file!("dc_motor_fitted_llr.toml");

/// Learned policies must have a return within this fraction of the reference's (the
/// toolbox's own margin).
const RETURN_MARGIN: f64 = 0.02;
/// LLR's neighbours in the experiment file of Ex. 8.1 (the notes do not give K).
const LLR_NEIGHBOURS: usize = 10;

/// Ex. 7.1–7.2: 200 uniform samples of the Rosenbrock function fitted by 6 × 6 pyramidal BFs,
/// 6 × 6 normalized RBFs and LLR (K = 5). Statistical (the MSE depends on the samples); runs
/// in a fraction of a second.
pub fn rosenbrock_checks(progress: &mut dyn FnMut(&Check)) -> Result<Vec<Check>> {
    let mut report = Report::new(progress);
    rosenbrock::fits(&mut report)?;
    Ok(report.finish())
}

/// A fit of an experiment file, run and evaluated from the test state `[−π, 0]`.
struct Evaluated {
    /// The experiment's title.
    title: String,
    /// The discrete action values.
    actions: Vec<f64>,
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
    Ok(Evaluated {
        title: experiment.title(),
        actions: experiment
            .actions
            .as_scalars()
            .ok_or_else(|| Error::Shape("the DC motor's actions are voltages".into()))?
            .to_vec(),
        result,
        end,
    })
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

/// Runs the reference fit and pushes its checks.
fn fuzzy_reference(report: &mut Report<'_>) -> Result<Evaluated> {
    let reference = run_fit(FUZZY_FILE)?;
    let r = &reference.result;
    let residual = r.residuals.last().copied().unwrap_or(f64::NAN);
    report.push(Check::new(
        FUZZY,
        Source::notes("§8.3"),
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
        Source::Toolbox,
        "reference return from [-pi, 0] (300 steps)",
        number(reference.value()),
        "its state after 0.8 s is near 0 (|alpha| < 0.2, |alpha'| < 0.5)",
        near_zero(reference.end),
    ));
    Ok(reference)
}

/// The learned policy's return against the reference's, and where it leaves the motor.
fn policy_checks(report: &mut Report<'_>, section: &'static str, run: &Evaluated, reference: f64) {
    report.push(Check::new(
        section,
        Source::Toolbox,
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
        Source::Toolbox,
        "state after 0.8 s from [-pi, 0]",
        format!("({}, {})", number(run.end[0]), number(run.end[1])),
        "near 0 (|alpha| < 0.2, |alpha'| < 0.5)",
        near_zero(run.end),
    ));
}

/// How much a control signal chatters: its total variation `Σ_k |u_{k+1} − u_k|` and the
/// number of switches `u_{k+1} ≠ u_k`.
pub(super) fn chattering(actions: &[f64]) -> (f64, usize) {
    actions.windows(2).fold((0.0, 0), |(total, switches), w| {
        let step = (w[1] - w[0]).abs();
        (total + step, switches + usize::from(step > 0.0))
    })
}

/// The termination in words, with the period of an oscillation.
pub(super) fn ending(result: &FitResult) -> String {
    match result.termination.period() {
        Some(p) => format!(
            "oscillating (period {p}) after {} iterations",
            result.iterations
        ),
        None => format!(
            "{} after {} iterations",
            result.termination, result.iterations
        ),
    }
}

/// The checks of chapters 7–8 (and, when wanted, the Rosenbrock fits, the policies, Q slices
/// and controlled trajectories of the DC motor), pushed into `report` one by one; with
/// [`Report::thorough`] also the distributions over fresh sample sets (`thorough.rs`).
pub fn checks(report: &mut Report<'_>) -> Result<()> {
    rosenbrock::fits(report)?;
    let reference = fuzzy_reference(report)?;

    // Ex. 8.1: fitted Q-iteration with LLR ends in a limit cycle; the file's LLR is clipped
    // (the toolbox's default), the notes' is plain; both fall back to the neighbours' mean
    // where the local fit is ill-conditioned (not in the notes).
    let llr = run_fit(LLR_FILE)?;
    let (plain, plain_value) = k_sweep::LlrFits::new(None)?.fit(LLR_NEIGHBOURS, false)?;
    for (reading, termination, iterations) in [
        (
            "clipped LLR (the toolbox's default)",
            llr.result.termination,
            llr.result.iterations,
        ),
        (
            "plain LLR (the notes')",
            plain.termination,
            plain.iterations,
        ),
    ] {
        report.push(Check::claim(
            FITTED,
            Source::notes("Ex. 8.1"),
            format!("{reading}, K = {LLR_NEIGHBOURS}, 15000 samples, precision 0.001"),
            termination_text(termination, iterations),
            "an oscillation between two nearby solutions (after 63 iterations, one draw)",
            termination.period() == Some(2),
        ));
    }
    policy_checks(report, FITTED, &llr, reference.value());
    // The other readings are reported, not required: a claim, not an exact check.
    report.push(Check::claim(
        FITTED,
        Source::Toolbox,
        "plain LLR: return from [-pi, 0] (300 steps)",
        number(plain_value),
        format!(
            "within {:.0}% of the reference {}",
            RETURN_MARGIN * 100.0,
            number(reference.value())
        ),
        plain_value >= reference.value() * (1.0 + RETURN_MARGIN),
    ));

    // Ex. 8.2: LSPI converges, in fewer iterations than fitted QI needs to reach its regime.
    let lspi = run_fit(LSPI_FILE)?;
    let (gaussian, gaussian_value) = gaussian::lspi_with_gaussian_rbfs(None)?;
    for (reading, termination, iterations) in [
        (
            "normalized RBFs (the file's)",
            lspi.result.termination,
            lspi.result.iterations,
        ),
        (
            "Gaussian RBFs (the notes' words)",
            gaussian.termination,
            gaussian.iterations,
        ),
    ] {
        report.push(Check::claim(
            LSPI,
            Source::notes("Ex. 8.2"),
            format!("{reading}, 15x9, 15000 samples: converges, faster than fitted QI"),
            format!(
                "{}; fitted QI (clipped) {}",
                termination_text(termination, iterations),
                termination_text(llr.result.termination, llr.result.iterations)
            ),
            "fully converges (12 iterations, one draw), fewer than fitted QI's 63",
            termination == Termination::Converged && iterations < llr.result.iterations,
        ));
    }
    policy_checks(report, LSPI, &lspi, reference.value());
    report.push(Check::claim(
        LSPI,
        Source::Toolbox,
        "Gaussian RBFs: return from [-pi, 0] (300 steps)",
        number(gaussian_value),
        format!(
            "within {:.0}% of the reference {}",
            RETURN_MARGIN * 100.0,
            number(reference.value())
        ),
        gaussian_value >= reference.value() * (1.0 + RETURN_MARGIN),
    ));

    // Ex. 8.2: fitted QI's policy chatters where LSPI's is smooth.
    let (fitted_variation, fitted_switches) = chattering(&llr.result.test_trajectory.actions);
    let (lspi_variation, lspi_switches) = chattering(&lspi.result.test_trajectory.actions);
    report.push(Check::claim(
        FITTED,
        Source::notes("Ex. 8.2, Fig. 8.2"),
        "chattering from [-pi, 0] (0.8 s): total variation of u",
        format!(
            "fitted QI {} V ({fitted_switches} switches), LSPI {} V ({lspi_switches} switches)",
            number(fitted_variation),
            number(lspi_variation)
        ),
        "fitted QI's control chatters, LSPI's is smooth (larger variation for fitted QI)",
        fitted_variation > lspi_variation,
    ));
    if report.thorough() {
        thorough::checks(report)?;
    }
    if report.wants_figures() {
        dc_motor::figures(report, &reference, &llr, &lspi)?;
        super::notes_figures::basis_shape_figures(report)?;
        let Experiment::Fit(fuzzy) = experiment(FUZZY_FILE)? else {
            return Err(wrong_kind(FUZZY_FILE.0, "a fit experiment"));
        };
        let times = super::notes_figures::FitTimes {
            fitted: (llr.result.fit_seconds, llr.result.iterations),
            lspi: (lspi.result.fit_seconds, lspi.result.iterations),
        };
        super::notes_figures::offline_cost_figures(report, times, &fuzzy, &reference.result)?;
    }
    Ok(())
}

/// `oscillating (period 2) after 63 iterations`, `converged after 12 iterations`.
fn termination_text(termination: Termination, iterations: usize) -> String {
    match termination.period() {
        Some(p) => format!("oscillating (period {p}) after {iterations} iterations"),
        None => format!("{termination} after {iterations} iterations"),
    }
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
        use rosenbrock::rosenbrock;
        assert_eq!(rosenbrock(&[1.0, -0.5]), 0.0);
        assert_eq!(rosenbrock(&[0.0, -1.5]), 1.0);
    }

    #[test]
    fn chattering_is_the_total_variation_and_the_switches() {
        assert_eq!(chattering(&[]), (0.0, 0));
        assert_eq!(chattering(&[5.0]), (0.0, 0));
        assert_eq!(chattering(&[-10.0, -10.0, 0.0, 5.0, -5.0]), (25.0, 3));
    }
}
