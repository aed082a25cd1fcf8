//! One LLR query: the K nearest neighbours of the query in an action's memory and the affine
//! least-squares fit to them, evaluated at the query and clipped to the neighbours' range
//! unless the settings say otherwise — as a value ([`predict`]) or as weights over the
//! neighbours' values ([`weights`], before the clip) — with the fallbacks of the
//! [module documentation](super); and [`LlrScratch`], the buffers that keep queries free of
//! allocations.

use super::qr::PivotedQr;
use super::{LlrSettings, Memory};
use crate::approx::nonparametric::kd_tree::{Neighbour, QueryStack};

/// How a query's value was obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LocalFit {
    /// The affine least-squares fit `[xᵀ, 1] β` of the neighbours.
    Affine,
    /// The local system was singular or ill-conditioned: the plain mean of the neighbours' values.
    Mean,
    /// The memory holds no sample of that action: `0`.
    NoSamples,
}

/// Buffers of one LLR query (the scaled query, the neighbour list and search stack, and the
/// local least-squares system with faer's QR workspace), so that queries allocate nothing once
/// the buffers have grown to the largest K of the memory. Keep one per thread.
#[derive(Debug, Clone, Default)]
pub struct LlrScratch {
    /// The scaled query `z = W x`.
    scaled: Vec<f64>,
    stack: QueryStack,
    neighbours: Vec<Neighbour>,
    /// The local system `[(z_i − z)/r, 1] β ≈ q_i − q̄` and its factorization.
    pub(super) qr: PivotedQr,
}

/// Scales the query, `z = W x`, and finds its K nearest samples in `memory`.
fn search(memory: &Memory, settings: &LlrSettings, x: &[f64], scratch: &mut LlrScratch) {
    scratch.scaled.clear();
    scratch
        .scaled
        .extend(x.iter().zip(&settings.weights).map(|(x, w)| w * x));
    memory.tree.nearest(
        &scratch.scaled,
        settings.neighbours,
        &mut scratch.stack,
        &mut scratch.neighbours,
    );
}

/// Sets up and factors the local system of the neighbours in `scratch.neighbours` (at least
/// one): the `n × (D+1)` matrix `[(z_i − z)/r, 1]` of the neighbours' scaled states centred on
/// the query and divided by the distance `r` of the farthest one, so the columns are of order 1
/// and the intercept (last column) is the prediction at the query.
///
/// Returns whether the affine fit is well posed: at least `D + 1` neighbours, `r` positive and
/// finite, and a factorization of full numerical rank (no pivot `|R_kk| ≤ rcond · |R_00|`).
fn factor(memory: &Memory, settings: &LlrSettings, scratch: &mut LlrScratch) -> bool {
    let LlrScratch {
        scaled,
        neighbours,
        qr,
        ..
    } = scratch;
    let n = neighbours.len();
    let dimension = scaled.len();
    let p = dimension + 1;
    let radius = neighbours[n - 1].distance2.sqrt();
    if n < p || !(radius > 0.0 && radius.is_finite()) {
        return false;
    }
    // Room for the largest neighbour count of this memory, so later queries do not grow it.
    let most = settings.neighbours.min(memory.values.len());
    let mut matrix = qr.matrix(n, p, most);
    for (i, nb) in neighbours.iter().enumerate() {
        let point = memory.tree.point(nb.slot);
        for d in 0..dimension {
            matrix[(i, d)] = (point[d] - scaled[d]) / radius;
        }
        matrix[(i, dimension)] = 1.0;
    }
    qr.factor(settings.rcond)
}

/// The local fit at `x` in `memory`: `q̄ + β_D` with `β` the least-squares solution of
/// `[(z_i − z)/r, 1] β ≈ q_i − q̄` (`q̄` the neighbours' mean, `β_D` the intercept), or a
/// fallback (see the [module documentation](super)).
pub(super) fn predict(
    memory: &Memory,
    settings: &LlrSettings,
    x: &[f64],
    scratch: &mut LlrScratch,
) -> (f64, LocalFit) {
    search(memory, settings, x, scratch);
    let n = scratch.neighbours.len();
    if n == 0 {
        return (0.0, LocalFit::NoSamples);
    }
    let value = |nb: &Neighbour| memory.values[nb.slot as usize];
    let mean = scratch.neighbours.iter().map(value).sum::<f64>() / n as f64;
    if !factor(memory, settings, scratch) {
        return (mean, LocalFit::Mean);
    }
    for (b, nb) in scratch.qr.rhs().iter_mut().zip(&scratch.neighbours) {
        *b = value(nb) - mean;
    }
    let intercept = scratch.qr.solve()[scratch.scaled.len()];
    let prediction = mean + intercept;
    if !prediction.is_finite() {
        return (mean, LocalFit::Mean);
    }
    if settings.clip {
        let (low, high) = range(scratch.neighbours.iter().map(value));
        return (prediction.clamp(low, high), LocalFit::Affine);
    }
    (prediction, LocalFit::Affine)
}

/// The smallest and largest of `values` (at least one).
pub(super) fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values.fold((f64::INFINITY, f64::NEG_INFINITY), |(low, high), v| {
        (low.min(v), high.max(v))
    })
}

/// The local fit at `x` in `memory` as weights over the neighbours' values, written into `out`
/// as `(i_k, w_k)` (`i_k` the index of the neighbour among the inputs of the last fit), such
/// that the affine prediction is `Σ_k w_k q_{i_k}` — and the prediction of [`predict`] that
/// sum clipped to the range of the `q_{i_k}` when the settings clip.
///
/// Affine fit: the prediction `q̄ + β_D` with `β_D = aᵀ (q − q̄ 1)` (`a` the row of the
/// pseudo-inverse of the local matrix for the intercept, from its factorization) gives
/// `w_k = 1/n + a_k − (Σ_l a_l)/n`, which sum to 1. Mean: `w_k = 1/n`. No samples: no weights.
pub(super) fn weights(
    memory: &Memory,
    settings: &LlrSettings,
    x: &[f64],
    scratch: &mut LlrScratch,
    out: &mut Vec<(u32, f64)>,
) -> LocalFit {
    out.clear();
    search(memory, settings, x, scratch);
    let n = scratch.neighbours.len();
    if n == 0 {
        return LocalFit::NoSamples;
    }
    let input = |nb: &Neighbour| memory.input[nb.slot as usize];
    let uniform = 1.0 / n as f64;
    if factor(memory, settings, scratch) {
        let intercept = scratch.scaled.len();
        let a = scratch.qr.coefficient_weights(intercept);
        let shift = uniform - a.iter().sum::<f64>() * uniform;
        if shift.is_finite() && a.iter().all(|a| a.is_finite()) {
            out.extend(
                scratch
                    .neighbours
                    .iter()
                    .zip(a)
                    .map(|(nb, a)| (input(nb), a + shift)),
            );
            return LocalFit::Affine;
        }
    }
    out.extend(scratch.neighbours.iter().map(|nb| (input(nb), uniform)));
    LocalFit::Mean
}
