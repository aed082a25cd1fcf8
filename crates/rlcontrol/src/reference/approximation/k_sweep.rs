//! Ex. 8.1 swept over LLR's number of neighbours K, with and without the safeguard that clips
//! each prediction to its neighbours' values: fitted Q-iteration on the samples of
//! `experiments/dc_motor_fitted_llr.toml` (15000 uniform samples, precision 0.001), its
//! iterations, how it ends and the return of its policy from `[−π, 0]`. The notes report an
//! oscillation between two nearby solutions after 63 iterations; the plain affine fit
//! extrapolates beyond its neighbours at the saturated edges of the box and, with few
//! neighbours, the iterates diverge. About 20 fits: seconds in an optimized build, minutes in
//! a debug one.

use super::{FITTED, LLR_FILE};
use crate::approx::nonparametric::{Llr, LlrSettings};
use crate::data::Samples;
use crate::error::{Error, Result};
use crate::eval::greedy_return;
use crate::experiment::{Experiment, FitAlgorithm, FitExperiment};
use crate::mdp::{DiscreteActions, System, state_box};
use crate::numeric::compact as number;
use crate::offline::{Batch, FittedQIteration, FittedQResult};
use crate::reference::{Check, Content, Curve, Figure, Report, Source, experiment, wrong_kind};
use crate::solver::{Solver, Termination};
use crate::systems::{BuiltSystem, ContinuousSystem, DcMotor, build_system};

/// The numbers of neighbours swept.
const NEIGHBOURS: [usize; 9] = [3, 4, 5, 6, 8, 10, 12, 15, 20];

/// One fit of the sweep.
struct Point {
    neighbours: usize,
    clip: bool,
    result: FittedQResult<Llr>,
    value: f64,
}

/// The fit file, its fitted-Q-iteration settings, the DC motor with its actions.
fn setup() -> Result<(FitExperiment, FittedQIteration)> {
    let Experiment::Fit(config) = experiment(LLR_FILE)? else {
        return Err(wrong_kind(LLR_FILE.0, "a fit experiment"));
    };
    let FitAlgorithm::FittedQIteration(settings) = config.algorithm.clone() else {
        return Err(wrong_kind(LLR_FILE.0, "fitted Q-iteration"));
    };
    Ok((config, settings))
}

/// The fit of Ex. 8.1 on one sample set: the DC motor with its actions, the file's
/// settings, the samples and the distance weights.
pub(super) struct LlrFits {
    config: FitExperiment,
    settings: FittedQIteration,
    system: DiscreteActions<DcMotor>,
    samples: Samples,
    weights: Vec<f64>,
}

impl LlrFits {
    /// The file's fit on its samples, or on fresh ones from `seed` (same count).
    pub(super) fn new(seed: Option<u64>) -> Result<Self> {
        let (mut config, settings) = setup()?;
        if let Some(seed) = seed {
            config.samples = super::gaussian::with_seed(&config.samples, seed);
        }
        let BuiltSystem::Continuous(ContinuousSystem::DcMotor(motor)) =
            build_system(&config.system)?
        else {
            return Err(Error::Unsupported(format!(
                "experiments/{} is not on the DC motor",
                LLR_FILE.0
            )));
        };
        let system = DiscreteActions::from_list(motor, &config.actions)?;
        let samples = config.samples.collect(&system, &config.actions)?;
        let (low, high) = state_box(&system)?;
        // The experiment's distance: the state box scaled to [−1, 1]^D.
        let weights: Vec<f64> = low.iter().zip(&high).map(|(l, h)| 2.0 / (h - l)).collect();
        Ok(LlrFits {
            config,
            settings,
            system,
            samples,
            weights,
        })
    }

    /// Fitted Q-iteration with LLR of `neighbours` neighbours, `clip`ped or plain (both with
    /// the mean of the neighbours as the fallback of an ill-conditioned local fit), and the
    /// greedy return of its policy from `[−π, 0]`.
    pub(super) fn fit(&self, neighbours: usize, clip: bool) -> Result<(FittedQResult<Llr>, f64)> {
        let llr = Llr::new(
            LlrSettings::new(neighbours, self.weights.clone(), self.config.actions.len())
                .with_clip(clip),
        )?;
        let batch = Batch::new(&self.samples, self.system.gamma(), llr);
        let result = self.settings.solve(&batch)?;
        let value = greedy_return(
            &self.system,
            &result.q,
            self.system.test_state(),
            self.config.evaluation_steps,
        );
        Ok((result, value))
    }
}

/// Runs fitted Q-iteration with LLR for every K, clipped and plain.
fn sweep() -> Result<Vec<Point>> {
    let fits = LlrFits::new(None)?;
    let mut points = Vec::new();
    for neighbours in NEIGHBOURS {
        for clip in [true, false] {
            let (result, value) = fits.fit(neighbours, clip)?;
            points.push(Point {
                neighbours,
                clip,
                result,
                value,
            });
        }
    }
    Ok(points)
}

/// `K = 3, 4 (after 17, 20)`: the values of K whose fit matches `pick`.
fn which(points: &[Point], clip: bool, pick: impl Fn(&Point) -> bool) -> String {
    let chosen: Vec<&Point> = points
        .iter()
        .filter(|p| p.clip == clip && pick(p))
        .collect();
    if chosen.is_empty() {
        return "none".into();
    }
    let ks: Vec<String> = chosen.iter().map(|p| p.neighbours.to_string()).collect();
    let iterations: Vec<String> = chosen
        .iter()
        .map(|p| p.result.iterations.to_string())
        .collect();
    format!(
        "K = {} (after {} iterations)",
        ks.join(", "),
        iterations.join(", ")
    )
}

fn period_two(p: &Point) -> bool {
    p.result.termination.period() == Some(2)
}

fn diverged(p: &Point) -> bool {
    p.result.termination == Termination::Diverged
}

/// The checks of the sweep (and, when wanted, its table and residual curves), pushed into
/// `report` one by one.
pub fn k_sweep_checks(report: &mut Report<'_>) -> Result<()> {
    let points = sweep()?;
    let ks = NEIGHBOURS.map(|k| k.to_string()).join(", ");
    report.push(Check::new(
        FITTED,
        Source::Toolbox,
        format!("K = {ks}, clipped to the neighbours' values: bounded"),
        format!("diverged: {}", which(&points, true, diverged)),
        "no K diverges (a clipped target stays within max|r|/(1 - gamma))",
        !points.iter().any(|p| p.clip && diverged(p)),
    ));
    for clip in [true, false] {
        let kind = if clip {
            "clipped LLR"
        } else {
            "plain affine LLR"
        };
        report.push(Check::claim(
            FITTED,
            Source::notes("Ex. 8.1"),
            format!("{kind}: where the notes' regime appears"),
            format!(
                "period-2 oscillation: {}; by K: {}",
                which(&points, clip, period_two),
                points
                    .iter()
                    .filter(|p| p.clip == clip)
                    .map(short)
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            "an oscillation between two nearby solutions after 63 iterations",
            points.iter().any(|p| p.clip == clip && period_two(p)),
        ));
    }
    if report.wants_figures() {
        figures(report, &points);
    }
    Ok(())
}

fn figures(report: &mut Report<'_>, points: &[Point]) {
    let rows = points
        .iter()
        .map(|p| {
            vec![
                p.neighbours.to_string(),
                if p.clip { "clipped" } else { "plain" }.to_string(),
                ending_of(p),
                number(p.result.residuals.last().copied().unwrap_or(f64::NAN)),
                number(p.value),
            ]
        })
        .collect();
    report.figure(Figure::table(
        "ex-8-1-k-sweep",
        "Ex. 8.1: fitted Q-iteration with LLR for every K, with and without the safeguard",
        "15000 uniform samples of the DC motor, 5 actions, precision 0.001 on the targets, a \
         limit cycle detected as max|q_l - q_(l-p)| <= 0.001 for some 2 <= p <= 10. The notes: \
         an oscillation between two nearby solutions after 63 iterations. The plain fit is the \
         notes' LLR; clipped, each prediction stays within its neighbours' values.",
        &[
            "K",
            "LLR",
            "termination",
            "last residual",
            "return from [-pi, 0]",
        ],
        rows,
    ));
    let series = points
        .iter()
        .filter(|p| [5, 10].contains(&p.neighbours))
        .map(|p| Curve {
            label: format!(
                "K = {}, {}",
                p.neighbours,
                if p.clip { "clipped" } else { "plain" }
            ),
            x: (1..=p.result.residuals.len()).map(|l| l as f64).collect(),
            mean: p.result.residuals.clone(),
            band: None,
        })
        .collect();
    report.figure(Figure {
        id: "ex-8-1-k-sweep-residuals".into(),
        title: "Ex. 8.1: the change of the targets per iteration, K = 5 and 10".into(),
        caption: "max_i |q_i^l - q_i^(l-1)| per iteration: the plain fit with few neighbours \
                  grows until the divergence bound; clipped it settles or cycles."
            .into(),
        content: Content::Curves {
            x_label: "iteration".into(),
            y_label: "max |q_l - q_(l-1)|".into(),
            series,
            log_y: true,
        },
    });
}

/// `5: converged at 108`, `3: period 4 at 37`, `4: diverged at 11`, `6: limit 500`.
fn short(p: &Point) -> String {
    let at = p.result.iterations;
    let how = match p.result.termination {
        Termination::Oscillating { period, .. } => format!("period {period} at {at}"),
        Termination::Converged => format!("converged at {at}"),
        Termination::Diverged => format!("diverged at {at}"),
        Termination::IterationLimit => format!("limit {at}"),
        other => format!("{other} at {at}"),
    };
    format!("{}: {how}", p.neighbours)
}

fn ending_of(p: &Point) -> String {
    match p.result.termination.period() {
        Some(period) => format!(
            "oscillating (period {period}) after {} iterations",
            p.result.iterations
        ),
        None => format!(
            "{} after {} iterations",
            p.result.termination, p.result.iterations
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sweep_runs_the_file_of_ex_8_1() {
        let (config, settings) = setup().unwrap();
        assert_eq!(config.system, "dc-motor");
        assert_eq!(settings.tolerance, 1e-3);
    }
}
