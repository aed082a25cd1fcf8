//! Ex. 7.1–7.2: 200 uniform samples of the slightly modified Rosenbrock function fitted by
//! 6 × 6 pyramidal BFs, 6 × 6 normalized RBFs and LLR (K = 5, `W = diag(1/2, 1/1.5)`), the
//! mean squared errors on the 31 × 31 grid next to the notes' Matlab figures, and the fits as
//! heat maps. The notes' LLR is the plain affine fit; the toolbox's default clips each
//! prediction to its neighbours' values, whose MSE is reported beside it.

use rand::RngExt;

use super::ROSENBROCK;
use crate::approx::basis::{RbfGrid, TriangularGrid};
use crate::approx::least_squares::LeastSquaresFit;
use crate::approx::nonparametric::{LlrRegressor, LlrScratch, LlrSettings};
use crate::approx::{Features, SparseFeatures};
use crate::error::Result;
use crate::random::seeded;
use crate::reference::{Check, Content, Figure, Report};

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

/// "Same order as the literature": within a factor of 3 either way.
pub(super) fn same_order(computed: f64, literature: f64) -> bool {
    (literature / 3.0..=literature * 3.0).contains(&computed)
}

/// Pushes the three MSE checks and, when wanted, the heat maps of the function and the fits.
pub(super) fn fits(report: &mut Report<'_>) -> Result<()> {
    let mut rng = seeded(7);
    let mut states = Vec::with_capacity(400);
    for _ in 0..200 {
        states.push(rng.random_range(-2.0..2.0));
        states.push(rng.random_range(-1.5..1.5));
    }
    let targets: Vec<f64> = states.chunks(2).map(rosenbrock).collect();
    let (low, high) = ([-2.0, -1.5], [2.0, 1.5]);
    let pyramidal = linear_fit(
        &TriangularGrid::uniform(&low, &high, &[6, 6])?,
        &states,
        &targets,
    )?;
    let rbf = linear_fit(
        &RbfGrid::uniform(&low, &high, &[6, 6], 1.0)?,
        &states,
        &targets,
    )?;
    let local = llr_fit(&states, &targets, false)?;
    let clipped = llr_fit(&states, &targets, true)?;
    let clipped_mse = grid_mse(&clipped);
    let fits = [
        (
            "MSE, 6x6 pyramidal BFs, 200 samples",
            &pyramidal,
            4035.0,
            String::new(),
        ),
        (
            "MSE, 6x6 normalized RBFs, 200 samples",
            &rbf,
            4263.0,
            String::new(),
        ),
        (
            "MSE, LLR K = 5, W = diag(1/2, 1/1.5)",
            &local,
            4018.0,
            format!(" (clipped to the neighbours' values: {clipped_mse:.0})"),
        ),
    ];
    for (name, values, literature, note) in &fits {
        let mse = grid_mse(values);
        report.push(Check::statistical(
            ROSENBROCK,
            *name,
            format!("{mse:.0}{note}"),
            format!("about {literature:.0} (depends on the samples)"),
            same_order(mse, *literature),
        ));
    }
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
    for ((id, title, how), (_, values, literature, _)) in captions.iter().zip(fits) {
        report.figure(map(
            id,
            title.to_string(),
            format!(
                "{how}. The notes (Matlab): MSE about {literature:.0}; regenerated: {:.0} \
                 (the MSE depends on the samples; the same order is what to expect).",
                grid_mse(values)
            ),
            values.clone(),
        ));
    }
    Ok(())
}
