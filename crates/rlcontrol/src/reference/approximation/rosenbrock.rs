//! Ex. 7.1–7.2: 200 uniform samples of the slightly modified Rosenbrock function fitted by
//! 6 × 6 pyramidal BFs, 6 × 6 normalized RBFs and LLR (K = 5, `W = diag(1/2, 1/1.5)`), the
//! mean squared errors on the 31 × 31 grid, and the fits as heat maps. The notes' MSEs are one
//! draw of the samples each (Matlab), so the checks locate them in the toolbox's distribution
//! over 300 draws. The notes' LLR is the plain affine fit; the toolbox's default clips each
//! prediction to its neighbours' values, whose distribution is reported beside it.

use rand::RngExt;

use super::ROSENBROCK;
use crate::approx::basis::{RbfGrid, TriangularGrid};
use crate::approx::least_squares::LeastSquaresFit;
use crate::approx::nonparametric::{LlrRegressor, LlrScratch, LlrSettings};
use crate::approx::{Features, SparseFeatures};
use crate::error::Result;
use crate::random::seeded;
use crate::reference::distribution::{replicate, replications};
use crate::reference::{Check, Content, Distribution, Figure, Report, Source};

/// The slightly modified Rosenbrock function of Ex. 7.1,
/// `g(x) = (1 − x1)² + 100 ((x2 + 1.5) − x1²)²`.
pub(super) fn rosenbrock(x: &[f64]) -> f64 {
    (1.0 - x[0]).powi(2) + 100.0 * ((x[1] + 1.5) - x[0] * x[0]).powi(2)
}

/// The 31 points per dimension of the evaluation grid of `[−2, 2] × [−1.5, 1.5]`.
fn axes() -> (Vec<f64>, Vec<f64>) {
    (
        (0..31).map(|i| -2.0 + 4.0 * i as f64 / 30.0).collect(),
        (0..31).map(|j| -1.5 + 3.0 * j as f64 / 30.0).collect(),
    )
}

/// `predict` on the 31 × 31 grid, `values[j][i]` at `(x1_i, x2_j)`.
fn on_grid(predict: &mut dyn FnMut(&[f64]) -> f64) -> Vec<Vec<f64>> {
    let (x1, x2) = axes();
    x2.iter()
        .map(|&b| x1.iter().map(|&a| predict(&[a, b])).collect())
        .collect()
}

/// The mean squared error of grid values against the function.
fn grid_mse(values: &[Vec<f64>]) -> f64 {
    let truth = on_grid(&mut |x| rosenbrock(x));
    let total: f64 = values
        .iter()
        .flatten()
        .zip(truth.iter().flatten())
        .map(|(v, g)| (v - g).powi(2))
        .sum();
    total / 961.0
}

/// The least-squares fit of `features` to the samples, on the grid.
fn linear_fit<F: Features>(features: &F, states: &[f64], targets: &[f64]) -> Result<Vec<Vec<f64>>> {
    let theta = LeastSquaresFit::default().fit_features(features, states, targets)?;
    let mut phi = SparseFeatures::default();
    Ok(on_grid(&mut |x| {
        features.eval(x, &mut phi);
        phi.dot(&theta, 0)
    }))
}

/// LLR (K = 5, `W = diag(1/2, 1/1.5)`) fitted to the samples, on the grid.
fn llr_fit(states: &[f64], targets: &[f64], clip: bool) -> Result<Vec<Vec<f64>>> {
    let settings = LlrSettings::new(5, vec![0.5, 1.0 / 1.5], 1).with_clip(clip);
    let mut llr = LlrRegressor::with_settings(settings)?;
    llr.fit(states, targets)?;
    let mut scratch = LlrScratch::default();
    Ok(on_grid(&mut |x| llr.predict(x, &mut scratch)))
}

/// Replications of the 200-sample draw (each from `derive_seed(SEED, i)`): a fraction of a
/// second in an optimized build (a tenth of them in a debug one).
const REPLICATIONS: usize = replications(300);
/// The seed of the draw the figures show.
const SEED: u64 = 7;

/// 200 uniform samples of the function over `[−2, 2] × [−1.5, 1.5]` from `seed`.
fn draw(seed: u64) -> (Vec<f64>, Vec<f64>) {
    let mut rng = seeded(seed);
    let mut states = Vec::with_capacity(400);
    for _ in 0..200 {
        states.push(rng.random_range(-2.0..2.0));
        states.push(rng.random_range(-1.5..1.5));
    }
    let targets: Vec<f64> = states.chunks(2).map(rosenbrock).collect();
    (states, targets)
}

/// The four fits of one draw on the grid: pyramidal, normalized RBFs, plain LLR, clipped LLR.
fn fits_of(seed: u64) -> Result<[Vec<Vec<f64>>; 4]> {
    let (states, targets) = draw(seed);
    let (low, high) = ([-2.0, -1.5], [2.0, 1.5]);
    Ok([
        linear_fit(
            &TriangularGrid::uniform(&low, &high, &[6, 6])?,
            &states,
            &targets,
        )?,
        linear_fit(
            &RbfGrid::uniform(&low, &high, &[6, 6], 1.0)?,
            &states,
            &targets,
        )?,
        llr_fit(&states, &targets, false)?,
        llr_fit(&states, &targets, true)?,
    ])
}

/// The notes' fits: name, place, MSE.
const NOTES: [(&str, Source, f64); 3] = [
    (
        "MSE, 6x6 pyramidal BFs, 200 samples",
        Source::notes("Ex. 7.1, Fig. 7.3"),
        4035.0,
    ),
    (
        "MSE, 6x6 normalized RBFs, 200 samples",
        Source::notes("Ex. 7.1, Fig. 7.5"),
        4263.0,
    ),
    (
        "MSE, plain LLR K = 5, W = diag(1/2, 1/1.5)",
        Source::notes("Ex. 7.2, Fig. 7.6"),
        4018.0,
    ),
];

/// Pushes the three MSE checks (the notes' MSE located in the distribution over fresh
/// draws of the 200 samples) and, when wanted, the heat maps of the function and the fits.
pub(super) fn fits(report: &mut Report<'_>) -> Result<()> {
    let mse = replicate(REPLICATIONS, SEED, |_, seed| {
        Ok(fits_of(seed)?.map(|values| grid_mse(&values)))
    })?;
    let column = |k: usize| -> Vec<f64> { mse.iter().map(|m| m[k]).collect() };
    let clipped = Distribution::of(&column(3), SEED, 4018.0);
    let shown = fits_of(SEED)?;
    for (k, (name, source, literature)) in NOTES.iter().enumerate() {
        let note = match k {
            2 => format!(
                "; clipped to the neighbours' values (the toolbox's default, not the notes'): \
                 median {:.0}, the notes' 4018 at percentile {:.1}",
                clipped.median, clipped.percentile
            ),
            _ => String::new(),
        };
        report.push(Check::distribution(
            ROSENBROCK,
            *source,
            *name,
            format!("seed {SEED}: {:.0}{note}", grid_mse(&shown[k])),
            format!("{literature:.0} (one draw of the samples)"),
            Distribution::of(&column(k), SEED, *literature),
        ));
    }
    let [pyramidal, rbf, local, _] = &shown;
    let fits = [
        (&pyramidal, NOTES[0].2),
        (&rbf, NOTES[1].2),
        (&local, NOTES[2].2),
    ];
    if !report.wants_figures() {
        return Ok(());
    }
    let (x1, x2) = axes();
    let map = |id: &str, title: String, caption: String, values: Vec<Vec<f64>>| Figure {
        id: id.to_string(),
        title,
        caption,
        content: Content::HeatMap {
            x_label: "x1".into(),
            y_label: "x2".into(),
            x: x1.clone(),
            y: x2.clone(),
            values,
            colorbar_label: "g".into(),
        },
    };
    report.figure(map(
        "ex-7-1-rosenbrock",
        "Ex. 7.1: the modified Rosenbrock function".into(),
        "g(x) = (1 - x1)^2 + 100 ((x2 + 1.5) - x1^2)^2 on [-2, 2] x [-1.5, 1.5], the target of \
         the fits; 200 uniform random samples, errors measured on this 31 x 31 grid."
            .into(),
        on_grid(&mut |x| rosenbrock(x)),
    ));
    let captions = [
        (
            "ex-7-1-pyramidal",
            "Ex. 7.1: 6 x 6 pyramidal BFs",
            "least squares on the 200 samples",
        ),
        (
            "ex-7-1-rbf",
            "Ex. 7.1: 6 x 6 normalized Gaussian RBFs",
            "least squares on the 200 samples",
        ),
        (
            "ex-7-2-llr",
            "Ex. 7.2: local linear regression, K = 5",
            "the plain affine fit of the 5 nearest samples under W = diag(1/2, 1/1.5)",
        ),
    ];
    for ((id, title, how), (values, literature)) in captions.iter().zip(fits) {
        report.figure(map(
            id,
            title.to_string(),
            format!(
                "{how}. The notes (Matlab): MSE {literature:.0}, one draw of the samples; \
                 regenerated from seed {SEED}: {:.0} (rlcontrol reproduce locates the notes' \
                 MSE in the distribution over {REPLICATIONS} draws).",
                grid_mse(values)
            ),
            (*values).clone(),
        ));
    }
    Ok(())
}
