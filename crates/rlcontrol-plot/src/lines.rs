//! Broken lines: points split into runs at missing (non-finite) values, drawn as lines, with
//! isolated points drawn as dots. Line charts and time series draw their data this way.

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use crate::error::{Result, drawing};

/// Splits a sequence of optional points into runs of consecutive present points.
pub(crate) fn runs<T>(points: impl IntoIterator<Item = Option<T>>) -> Vec<Vec<T>> {
    let mut runs = Vec::new();
    let mut current = Vec::new();
    for point in points {
        match point {
            Some(point) => current.push(point),
            None if !current.is_empty() => runs.push(std::mem::take(&mut current)),
            None => {}
        }
    }
    if !current.is_empty() {
        runs.push(current);
    }
    runs
}

/// Draws connected runs as lines and isolated points as dots.
pub(crate) fn draw_runs<DB, Y>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, Y>>,
    runs: &[Vec<(f64, f64)>],
    color: RGBColor,
) -> Result<()>
where
    DB: DrawingBackend,
    Y: Ranged<ValueType = f64>,
{
    for run in runs {
        if run.len() == 1 {
            chart
                .draw_series(std::iter::once(Circle::new(run[0], 3, color.filled())))
                .map_err(drawing)?;
        } else {
            chart
                .draw_series(LineSeries::new(run.iter().copied(), color.stroke_width(2)))
                .map_err(drawing)?;
        }
    }
    Ok(())
}
