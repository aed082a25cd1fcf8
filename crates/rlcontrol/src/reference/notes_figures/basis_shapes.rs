//! Figs. 7.2 and 7.4: the shapes of the library's triangular, pyramidal and normalized
//! Gaussian RBF bases, evaluated on a grid, with the notes' claims about them measured.

use crate::approx::basis::{RbfGrid, TriangularGrid};
use crate::approx::{Features, SparseFeatures};
use crate::error::Result;
use crate::numeric::compact as number;
use crate::reference::{Content, Curve, Figure, Report};

/// The domain of the notes' figures, `[−2, 2]` per axis.
const LOW: f64 = -2.0;
const HIGH: f64 = 2.0;
/// Triangular BFs per axis in Fig. 7.2 (the notes' plot does not state it).
const TRIANGULAR: usize = 5;
/// RBFs per axis in Fig. 7.4: the notes' equidistant 4 × 4 grid.
const RBF: usize = 4;
/// Evaluation points per axis.
const POINTS: usize = 81;

fn axis(points: usize) -> Vec<f64> {
    (0..points)
        .map(|i| LOW + (HIGH - LOW) * i as f64 / (points - 1) as f64)
        .collect()
}

/// `φ(x)` as a dense vector.
fn dense(features: &impl Features, x: &[f64], scratch: &mut SparseFeatures) -> Vec<f64> {
    features.eval(x, scratch);
    let mut out = vec![0.0; features.len()];
    for (&i, &v) in scratch.indices.iter().zip(&scratch.values) {
        out[i] = v;
    }
    out
}

/// `max_i φ_i(x)` on the grid `[row = x₂][column = x₁]`, and each BF's largest value there.
fn envelope(features: &impl Features) -> (Vec<Vec<f64>>, Vec<f64>) {
    let grid = axis(POINTS);
    let mut scratch = SparseFeatures::default();
    let mut peaks = vec![0.0f64; features.len()];
    let values = grid
        .iter()
        .map(|&x2| {
            grid.iter()
                .map(|&x1| {
                    let phi = dense(features, &[x1, x2], &mut scratch);
                    for (peak, &v) in peaks.iter_mut().zip(&phi) {
                        *peak = peak.max(v);
                    }
                    phi.iter().copied().fold(0.0, f64::max)
                })
                .collect()
        })
        .collect();
    (values, peaks)
}

fn heat(values: Vec<Vec<f64>>, label: &str) -> Content {
    Content::HeatMap {
        x_label: "x1".into(),
        y_label: "x2".into(),
        x: axis(POINTS),
        y: axis(POINTS),
        values,
        colorbar_label: label.into(),
    }
}

/// Figs. 7.2(a), 7.2(b) and 7.4.
pub(in crate::reference) fn figures(report: &mut Report<'_>) -> Result<()> {
    // Fig. 7.2(a): single-dimensional triangular BFs.
    let line = TriangularGrid::uniform(&[LOW], &[HIGH], &[TRIANGULAR])?;
    let x = axis(4 * (POINTS - 1) + 1);
    let mut scratch = SparseFeatures::default();
    let phi: Vec<Vec<f64>> = x
        .iter()
        .map(|&v| dense(&line, &[v], &mut scratch))
        .collect();
    let centres: Vec<f64> = (0..TRIANGULAR).map(|i| line.centre(i)[0]).collect();
    // Where adjacent BFs cross: the midpoint of their centres, by the notes' 0.5.
    let crossings: Vec<f64> = centres
        .windows(2)
        .map(|c| {
            let p = dense(&line, &[(c[0] + c[1]) / 2.0], &mut scratch);
            p.iter().copied().fold(0.0, f64::max)
        })
        .collect();
    let worst_sum = phi
        .iter()
        .map(|p| (p.iter().sum::<f64>() - 1.0).abs())
        .fold(0.0, f64::max);
    report.figure(Figure {
        id: "fig-7-2a-triangular-bfs".into(),
        title: "Fig. 7.2(a): single-dimensional triangular BFs".into(),
        caption: format!(
            "{TRIANGULAR} triangular BFs of the library's basis with centres {} on [-2, 2] \
             (the notes' axis; their number of BFs is read from the plot). The notes: adjacent \
             BFs always intersect at 0.5. Measured at the midpoints: {}; the BFs sum to 1 \
             within {:.1e}.",
            centres
                .iter()
                .map(|&c| number(c))
                .collect::<Vec<_>>()
                .join(", "),
            crossings
                .iter()
                .map(|&c| number(c))
                .collect::<Vec<_>>()
                .join(", "),
            worst_sum
        ),
        content: Content::Curves {
            x_label: "x1".into(),
            y_label: "phi(x1)".into(),
            series: (0..TRIANGULAR)
                .map(|i| Curve {
                    label: format!("phi_{}", i + 1),
                    x: x.clone(),
                    mean: phi.iter().map(|p| p[i]).collect(),
                    band: None,
                })
                .collect(),
            log_y: false,
        },
    });

    // Fig. 7.2(b): their products, pyramidal BFs.
    let pyramids = TriangularGrid::uniform(&[LOW, LOW], &[HIGH, HIGH], &[TRIANGULAR; 2])?;
    let (values, peaks) = envelope(&pyramids);
    let lowest_peak = peaks.iter().copied().fold(f64::INFINITY, f64::min);
    report.figure(Figure {
        id: "fig-7-2b-pyramidal-bfs".into(),
        title: "Fig. 7.2(b): two-dimensional pyramidal BFs".into(),
        caption: format!(
            "The {} products of two sets of the BFs of Fig. 7.2(a), shown as max_i phi_i(x): \
             each pyramid peaks at 1 at its centre (lowest peak on the grid: {}) and falls to \
             0.25 where four meet (multilinear interpolation on the grid of centres).",
            pyramids.len(),
            number(lowest_peak)
        ),
        content: heat(values, "max_i phi_i(x)"),
    });

    // Fig. 7.4: normalized Gaussian RBFs on a 4 x 4 grid.
    let rbfs = RbfGrid::uniform(
        &[LOW, LOW],
        &[HIGH, HIGH],
        &[RBF; 2],
        RbfGrid::DEFAULT_WIDTH_FACTOR,
    )?;
    let (values, peaks) = envelope(&rbfs);
    // Row-major on the grid (first dimension slowest): corner 0, margin 1, interior RBF + 1.
    let (corner, margin, interior) = (peaks[0], peaks[1], peaks[RBF + 1]);
    report.figure(Figure {
        id: "fig-7-4-rbfs".into(),
        title: "Fig. 7.4: two-dimensional normalized RBFs".into(),
        caption: format!(
            "Spherical normalized Gaussian RBFs of the library on the notes' equidistant 4 x 4 \
             grid over [-2, 2]^2, widths {} times the grid step (the library's default; the \
             notes do not give theirs), shown as max_i phi_i(x). The notes: the RBFs along the \
             margins and in the corners reach larger values, due to the normalization. \
             Measured peaks: corner {}, margin {}, interior {} ({}).",
            number(RbfGrid::DEFAULT_WIDTH_FACTOR),
            number(corner),
            number(margin),
            number(interior),
            if corner > margin && margin > interior {
                "corner > margin > interior, as the notes say"
            } else {
                "NOT ordered as the notes say"
            }
        ),
        content: heat(values, "max_i phi_i(x)"),
    });
    Ok(())
}
