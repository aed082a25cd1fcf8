//! Line charts: curves with optional confidence bands, a legend in the emptiest corner and a
//! linear or logarithmic y axis.

use std::ops::Range;

use plotters::coord::Shift;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use crate::axes::{Bounds, pad_linear, pad_log, tick};
use crate::error::{Result, drawing, invalid, one_line};
use crate::lines::{draw_runs, runs};
use crate::output::Figure;
use crate::style::{DESC_SIZE, LEGEND_SIZE, LINE_CHART_SIZE, PALETTE, TICK_SIZE, font, start};
use crate::{LineChart, SeriesStyle};

/// A series reduced to what is drawn.
struct SeriesPlan {
    label: String,
    style: SeriesStyle,
    lines: Vec<Vec<(f64, f64)>>,
    /// Closed outlines: the upper bound left to right, then the lower bound back (not for
    /// markers).
    bands: Vec<Vec<(f64, f64)>>,
    /// The band at each point as `(x, lower, mean, upper)`, for markers' error bars.
    error_bars: Vec<(f64, f64, f64, f64)>,
}

/// The radius of a marker (pixels).
const MARKER_RADIUS: i32 = 5;
/// The dashes of a dashed line and the gaps between them (pixels).
const DASH: (u32, u32) = (10, 6);

/// A validated line chart: its curves split at missing values, the axes' ranges and the
/// legend's corner.
pub(crate) struct LinePlan<'a> {
    chart: &'a LineChart,
    series: Vec<SeriesPlan>,
    x_range: Range<f64>,
    y_range: Range<f64>,
    legend: SeriesLabelPosition,
}

/// Checks `chart` and works out what to draw; an error names the series and what is wrong.
pub(crate) fn plan_line_chart(chart: &LineChart) -> Result<LinePlan<'_>> {
    if chart.series.is_empty() {
        invalid!("line chart {:?} has no series", chart.title);
    }
    let log = chart.log_y;
    let usable = |v: f64| v.is_finite() && (!log || v > 0.0);
    let mut x_bounds = Bounds::EMPTY;
    let mut y_bounds = Bounds::EMPTY;
    let mut series = Vec::with_capacity(chart.series.len());
    for s in &chart.series {
        let n = s.x.len();
        if s.mean.len() != n {
            invalid!(
                "series {:?}: x has {n} values but mean has {}",
                s.label,
                s.mean.len()
            );
        }
        let lines = runs(
            (0..n)
                .map(|i| (s.x[i].is_finite() && usable(s.mean[i])).then_some((s.x[i], s.mean[i]))),
        );
        let mut bands = Vec::new();
        let mut error_bars = Vec::new();
        if let Some((lower, upper)) = &s.band {
            for (bound, values) in [("lower", lower), ("upper", upper)] {
                if values.len() != n {
                    invalid!(
                        "series {:?}: x has {n} values but the band's {bound} bound has {}",
                        s.label,
                        values.len()
                    );
                }
            }
            let band_runs = runs((0..n).map(|i| {
                (s.x[i].is_finite() && usable(lower[i]) && usable(upper[i]))
                    .then_some((s.x[i], lower[i], upper[i]))
            }));
            for run in band_runs {
                for &(x, lo, hi) in &run {
                    x_bounds.add(x);
                    y_bounds.add(lo);
                    y_bounds.add(hi);
                }
                if run.len() >= 2 && s.style != SeriesStyle::Markers {
                    let mut outline: Vec<(f64, f64)> =
                        run.iter().map(|&(x, _, hi)| (x, hi)).collect();
                    outline.extend(run.iter().rev().map(|&(x, lo, _)| (x, lo)));
                    bands.push(outline);
                }
            }
            if s.style == SeriesStyle::Markers {
                error_bars = (0..n)
                    .map(|i| (s.x[i], lower[i], s.mean[i], upper[i]))
                    .filter(|&(x, lo, mean, hi)| {
                        x.is_finite() && [lo, mean, hi].into_iter().all(usable)
                    })
                    .collect();
            }
        }
        for &(x, y) in lines.iter().flatten() {
            x_bounds.add(x);
            y_bounds.add(y);
        }
        series.push(SeriesPlan {
            label: one_line(&s.label),
            style: s.style,
            lines,
            bands,
            error_bars,
        });
    }
    if x_bounds.is_empty() {
        if log {
            invalid!(
                "line chart {:?}: no positive finite values to plot on a logarithmic y axis",
                chart.title
            );
        }
        invalid!("line chart {:?}: no finite values to plot", chart.title);
    }
    let x_range = pad_linear(x_bounds, "x")?;
    let y_range = if log {
        pad_log(y_bounds)?
    } else {
        pad_linear(y_bounds, "y")?
    };
    let legend = legend_corner(&series, &x_range, &y_range, log);
    Ok(LinePlan {
        chart,
        series,
        x_range,
        y_range,
        legend,
    })
}

/// The corner of the plot that the fewest points fall into, for the legend.
fn legend_corner(
    series: &[SeriesPlan],
    x_range: &Range<f64>,
    y_range: &Range<f64>,
    log: bool,
) -> SeriesLabelPosition {
    let scale_y = |y: f64| if log { y.ln() } else { y };
    let (y0, y1) = (scale_y(y_range.start), scale_y(y_range.end));
    // Upper right, upper left, lower right, lower left: the counts of points in each box.
    let mut counts = [0usize; 4];
    let points = series
        .iter()
        .flat_map(|s| s.lines.iter().chain(&s.bands))
        .flatten();
    for &(x, y) in points {
        let u = (x - x_range.start) / (x_range.end - x_range.start);
        let v = (scale_y(y) - y0) / (y1 - y0);
        let (right, left) = (u > 0.6, u < 0.4);
        let (top, bottom) = (v > 0.6, v < 0.4);
        counts[0] += usize::from(right && top);
        counts[1] += usize::from(left && top);
        counts[2] += usize::from(right && bottom);
        counts[3] += usize::from(left && bottom);
    }
    let best = (0..4).min_by_key(|&i| counts[i]).unwrap_or(0);
    [
        SeriesLabelPosition::UpperRight,
        SeriesLabelPosition::UpperLeft,
        SeriesLabelPosition::LowerRight,
        SeriesLabelPosition::LowerLeft,
    ][best]
        .clone()
}

impl Figure for LinePlan<'_> {
    fn size(&self) -> (u32, u32) {
        LINE_CHART_SIZE
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        let area = start(root, &self.chart.title)?;
        let mut builder = ChartBuilder::on(&area);
        builder
            .margin(15)
            .x_label_area_size(55)
            .y_label_area_size(80);
        let x = self.x_range.clone();
        if self.chart.log_y {
            let y = self.y_range.clone().log_scale();
            let mut chart = builder.build_cartesian_2d(x, y).map_err(drawing)?;
            self.draw_body(&mut chart)
        } else {
            let y = self.y_range.clone();
            let mut chart = builder.build_cartesian_2d(x, y).map_err(drawing)?;
            self.draw_body(&mut chart)
        }
    }
}

impl LinePlan<'_> {
    fn draw_body<'a, DB, Y>(
        &self,
        chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, Y>>,
    ) -> Result<()>
    where
        DB: DrawingBackend + 'a,
        Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
    {
        let x_label = one_line(&self.chart.x_label);
        let y_label = one_line(&self.chart.y_label);
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .x_label_formatter(&|v| tick(*v))
            .y_label_formatter(&|v| tick(*v))
            .label_style(font(TICK_SIZE))
            .axis_desc_style(font(DESC_SIZE))
            .light_line_style(RGBColor(0, 0, 0).mix(0.04))
            .bold_line_style(RGBColor(0, 0, 0).mix(0.12))
            .draw()
            .map_err(drawing)?;
        for (i, series) in self.series.iter().enumerate() {
            let color = PALETTE[i % PALETTE.len()];
            for band in &series.bands {
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        band.clone(),
                        color.mix(0.2).filled(),
                    )))
                    .map_err(drawing)?;
            }
        }
        let mut any_label = false;
        for (i, series) in self.series.iter().enumerate() {
            let color = PALETTE[i % PALETTE.len()];
            match series.style {
                SeriesStyle::Line => draw_runs(chart, &series.lines, color)?,
                SeriesStyle::Dashed => draw_dashed(chart, &series.lines, color)?,
                SeriesStyle::Markers => draw_markers(chart, series, color)?,
            }
            if !series.label.is_empty() {
                any_label = true;
                let has_band = !series.bands.is_empty();
                let style = series.style;
                // An empty series that only carries the legend entry.
                chart
                    .draw_series(LineSeries::new(std::iter::empty(), color.stroke_width(2)))
                    .map_err(drawing)?
                    .label(series.label.clone())
                    .legend(move |point| {
                        // The series' line (solid or dashed) over its band's colour, or a
                        // marker with an error bar; unused parts are transparent.
                        let band = if has_band {
                            color.mix(0.2)
                        } else {
                            TRANSPARENT
                        };
                        let (first, second, marker) = match style {
                            SeriesStyle::Line => (vec![(0, 0), (24, 0)], vec![], TRANSPARENT),
                            SeriesStyle::Dashed => {
                                (vec![(0, 0), (9, 0)], vec![(15, 0), (24, 0)], TRANSPARENT)
                            }
                            SeriesStyle::Markers => {
                                (vec![(12, -8), (12, 8)], vec![], color.to_rgba())
                            }
                        };
                        EmptyElement::at(point)
                            + Rectangle::new([(0, -6), (24, 6)], band.filled())
                            + PathElement::new(first, color.stroke_width(2))
                            + PathElement::new(second, color.stroke_width(2))
                            + Circle::new((12, 0), MARKER_RADIUS, marker.filled())
                    });
            }
        }
        if any_label {
            chart
                .configure_series_labels()
                .position(self.legend.clone())
                .margin(12)
                .legend_area_size(30)
                .label_font(font(LEGEND_SIZE))
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(0, 0, 0).mix(0.4))
                .draw()
                .map_err(drawing)?;
        }
        Ok(())
    }
}

/// Draws runs as dashed lines and isolated points as dots.
fn draw_dashed<DB, Y>(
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
            draw_runs(chart, std::slice::from_ref(run), color)?;
        } else {
            chart
                .draw_series(DashedLineSeries::new(
                    run.iter().copied(),
                    DASH.0,
                    DASH.1,
                    color.stroke_width(2),
                ))
                .map_err(drawing)?;
        }
    }
    Ok(())
}

/// Draws a marker at every point and the band as error bars.
fn draw_markers<DB, Y>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, Y>>,
    series: &SeriesPlan,
    color: RGBColor,
) -> Result<()>
where
    DB: DrawingBackend,
    Y: Ranged<ValueType = f64>,
{
    let stroke = color.stroke_width(2);
    for &(x, lo, _, hi) in &series.error_bars {
        let cap = |y| EmptyElement::at((x, y)) + PathElement::new(vec![(-6, 0), (6, 0)], stroke);
        chart
            .draw_series([PathElement::new(vec![(x, lo), (x, hi)], stroke)])
            .map_err(drawing)?;
        chart.draw_series([cap(lo), cap(hi)]).map_err(drawing)?;
    }
    chart
        .draw_series(
            series
                .lines
                .iter()
                .flatten()
                .map(|&point| Circle::new(point, MARKER_RADIUS, color.filled())),
        )
        .map_err(drawing)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use crate::test_support::*;
    use crate::{LineChart, Series, write_line_chart};

    #[test]
    fn line_chart_svg_and_png() {
        let dir = TempDir::new("line");
        let chart = line_chart();
        write_line_chart(&chart, &dir.path("curves.svg")).unwrap();
        check_svg(
            &dir.path("curves.svg"),
            &[
                "Learning curves",
                "Q-learning",
                "SARSA",
                "episode",
                "return",
            ],
        );
        write_line_chart(&chart, &dir.path("curves.png")).unwrap();
        check_png(&dir.path("curves.png"));
    }

    #[test]
    fn log_line_chart_skips_non_positive_values() {
        let dir = TempDir::new("log");
        let mut chart = line_chart();
        chart.log_y = true;
        chart.series[0].mean[3] = 0.0;
        chart.series[0].mean[4] = -1.0;
        chart.series[1].mean = (0..50).map(|i| 0.5f64.powi(i)).collect();
        for file in ["log.svg", "log.png"] {
            write_line_chart(&chart, &dir.path(file)).unwrap();
        }
        check_svg(&dir.path("log.svg"), &["Learning curves", "SARSA"]);
        check_png(&dir.path("log.png"));
        chart.series = vec![Series {
            label: "negative".into(),
            x: vec![0.0, 1.0],
            mean: vec![-1.0, 0.0],
            band: None,
            ..Default::default()
        }];
        let message = error(write_line_chart(&chart, &dir.path("none.svg")));
        assert!(message.contains("no positive finite values"), "{message}");
    }

    #[test]
    fn line_chart_tolerates_constant_and_non_finite_values() {
        let dir = TempDir::new("edge");
        let mut chart = line_chart();
        chart.series[0].mean = vec![2.0; 50];
        chart.series[0].band = None;
        chart.series[1].mean[10] = f64::NAN;
        chart.series[1].mean[20] = f64::INFINITY;
        chart.series[1].x[30] = f64::NEG_INFINITY;
        write_line_chart(&chart, &dir.path("edge.png")).unwrap();
        check_png(&dir.path("edge.png"));
        // One point, a single constant value, huge and tiny magnitudes.
        for (x, y) in [(0.0, 0.0), (5.0, 1e300), (-1e-300, 1e-300), (1e300, -1e300)] {
            let chart = LineChart {
                series: vec![Series {
                    label: "one".into(),
                    x: vec![x],
                    mean: vec![y],
                    band: None,
                    ..Default::default()
                }],
                ..line_chart()
            };
            write_line_chart(&chart, &dir.path("one.svg")).unwrap();
            check_svg(&dir.path("one.svg"), &["one"]);
        }
        // Extreme but finite ranges, linear and logarithmic.
        let extreme = [
            (vec![1e308, 1.7e308], vec![-1e-320, 1e-320], false),
            (vec![0.0, 1e-300], vec![1.0, 1.0 + 1e-15], false),
            (vec![0.0, 1.0], vec![1e-320, 1e-310], true),
            (vec![0.0, 1.0], vec![5e-324, 1e-30], true),
            (vec![0.0, 1.0], vec![1e-150, 1e149], true),
            (vec![0.0, 1.0], vec![f64::MAX, f64::MAX], true),
        ];
        for (x, mean, log_y) in extreme {
            let chart = LineChart {
                series: vec![Series {
                    label: "extreme".into(),
                    x,
                    mean,
                    band: None,
                    ..Default::default()
                }],
                log_y,
                ..line_chart()
            };
            write_line_chart(&chart, &dir.path("extreme.png")).unwrap();
            check_png(&dir.path("extreme.png"));
        }
        // A range too wide to draw is an error, not a panic.
        let chart = LineChart {
            series: vec![Series {
                label: "wide".into(),
                x: vec![0.0, 1.0],
                mean: vec![-f64::MAX, f64::MAX],
                band: None,
                ..Default::default()
            }],
            ..line_chart()
        };
        let message = error(write_line_chart(&chart, &dir.path("wide.png")));
        assert!(message.contains("too wide"), "{message}");
        let chart = LineChart {
            series: vec![Series {
                label: "decades".into(),
                x: vec![0.0, 1.0],
                mean: vec![1e-320, 1e300],
                band: None,
                ..Default::default()
            }],
            log_y: true,
            ..line_chart()
        };
        let message = error(write_line_chart(&chart, &dir.path("decades.png")));
        assert!(message.contains("too many decades"), "{message}");
    }
}
