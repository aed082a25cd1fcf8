//! Plots for the experiment commands: learning curves (line charts with confidence bands),
//! heat maps over 2-D grids and stacked time series, each written as SVG or PNG.
//!
//! The file extension chooses the format (`.svg` or `.png`). Text is drawn with the bundled
//! DejaVu Sans (`assets/DejaVuSans.ttf`, license in `assets/DejaVuSans-LICENSE.txt`), so PNGs
//! need no system fonts. Non-finite values are skipped (lines break there); every problem with
//! the input is an error with a one-line message, never a panic.
//!
//! PNG text is laid out glyph by glyph (plotters' ab_glyph support has no shaping and drops
//! glyphs' left side bearings), so combining marks such as the dot of `α̇` (α + U+0307) land
//! beside their letter rather than above it; SVG text is laid out by the viewer.

use std::fmt::Display;
use std::ops::Range;
use std::path::Path;
use std::sync::OnceLock;

use anyhow::{Result, anyhow, bail};
use plotters::coord::Shift;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::register_font;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// One curve: mean over runs with an optional confidence band.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// The legend entry (no entry when empty).
    pub label: String,
    /// The x coordinates, one per point.
    pub x: Vec<f64>,
    /// The mean over runs at each x.
    pub mean: Vec<f64>,
    /// The band's lower and upper bounds at each x (e.g. a 95 % confidence interval).
    pub band: Option<(Vec<f64>, Vec<f64>)>,
}

/// A line chart.
#[derive(Debug, Clone, PartialEq)]
pub struct LineChart {
    /// The title above the chart.
    pub title: String,
    /// The x axis label.
    pub x_label: String,
    /// The y axis label.
    pub y_label: String,
    /// The curves, drawn in palette colours in this order.
    pub series: Vec<Series>,
    /// A logarithmic y axis (non-positive values are skipped).
    pub log_y: bool,
}

/// A heat map of values on a grid (for 2-D state spaces: policy h(α, α̇) or Q slices).
#[derive(Debug, Clone, PartialEq)]
pub struct HeatMap {
    /// The title above the map.
    pub title: String,
    /// The x axis label.
    pub x_label: String,
    /// The y axis label.
    pub y_label: String,
    /// The column centres, strictly increasing or strictly decreasing.
    pub x: Vec<f64>,
    /// The row centres, strictly increasing or strictly decreasing.
    pub y: Vec<f64>,
    /// The values, `values[row][column]`; non-finite cells are drawn grey.
    pub values: Vec<Vec<f64>>,
    /// The label of the colour bar.
    pub colorbar_label: String,
}

/// Stacked time series sharing one time axis (e.g. α, α̇, u, r against time).
#[derive(Debug, Clone, PartialEq)]
pub struct TimeSeries {
    /// The title above the panels.
    pub title: String,
    /// The time of each sample.
    pub time: Vec<f64>,
    /// The time axis label, shown under the bottom panel.
    pub time_label: String,
    /// One panel per entry, top to bottom: its y label and one value per sample.
    pub panels: Vec<(String, Vec<f64>)>,
}

/// Writes a line chart to `path` (`.svg` or `.png`).
pub fn write_line_chart(chart: &LineChart, path: &Path) -> Result<()> {
    let format = format_of(path)?;
    let plan = plan_line_chart(chart)?;
    write_figure(&plan, format, path)
}

/// Writes a heat map with a colour bar to `path` (`.svg` or `.png`).
pub fn write_heat_map(map: &HeatMap, path: &Path) -> Result<()> {
    let format = format_of(path)?;
    let plan = plan_heat_map(map)?;
    write_figure(&plan, format, path)
}

/// Writes stacked time series to `path` (`.svg` or `.png`).
pub fn write_time_series(series: &TimeSeries, path: &Path) -> Result<()> {
    let format = format_of(path)?;
    let plan = plan_time_series(series)?;
    write_figure(&plan, format, path)
}

// ---------------------------------------------------------------------------------------------
// Output

/// The family name the bundled font is registered under (plotters' default family).
const FONT_FAMILY: &str = "sans-serif";
/// DejaVu Sans 2.37.
const FONT_BYTES: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

const TITLE_SIZE: u32 = 24;
const DESC_SIZE: u32 = 17;
const TICK_SIZE: u32 = 14;
const LEGEND_SIZE: u32 = 15;

const LINE_CHART_SIZE: (u32, u32) = (900, 600);
const HEAT_MAP_SIZE: (u32, u32) = (900, 600);
const TIME_SERIES_WIDTH: u32 = 900;
const PANEL_HEIGHT: u32 = 220;
const TITLE_HEIGHT: u32 = 40;
const TIME_AXIS_HEIGHT: u32 = 50;
/// Keeps the image (and its memory) bounded.
const MAX_PANELS: usize = 24;

/// Tableau 10: distinct, colour-blind friendly line colours.
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Viridis sampled at nine evenly spaced points; the colour map interpolates between them.
const COLOR_MAP: [(u8, u8, u8); 9] = [
    (68, 1, 84),
    (72, 40, 120),
    (62, 73, 137),
    (49, 104, 142),
    (38, 130, 142),
    (31, 158, 137),
    (53, 183, 121),
    (110, 206, 88),
    (253, 231, 37),
];

/// The colour of missing (non-finite) heat-map cells.
const MISSING_COLOR: RGBColor = RGBColor(200, 200, 200);

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Format {
    Svg,
    Png,
}

fn format_of(path: &Path) -> Result<Format> {
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match extension.as_deref() {
        Some("svg") => Ok(Format::Svg),
        Some("png") => Ok(Format::Png),
        _ => bail!(
            "cannot write plot {}: unknown file type (use a .svg or .png extension)",
            path.display()
        ),
    }
}

/// Registers the bundled font once; later calls return the first call's outcome.
fn ensure_font() -> Result<()> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let registered = *REGISTERED
        .get_or_init(|| register_font(FONT_FAMILY, FontStyle::Normal, FONT_BYTES).is_ok());
    if registered {
        Ok(())
    } else {
        bail!("the bundled DejaVu Sans font could not be loaded")
    }
}

/// A validated plot, ready to draw on any backend.
trait Figure {
    /// Width and height in pixels.
    fn size(&self) -> (u32, u32);
    /// Draws the whole figure on `root`.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>;
}

/// A drawing error as an `anyhow` error.
fn drawing<E: Display>(error: E) -> anyhow::Error {
    anyhow!("drawing failed: {}", one_line(&error.to_string()))
}

fn one_line(text: &str) -> String {
    text.lines().map(str::trim).collect::<Vec<_>>().join(" ")
}

fn write_figure(figure: &impl Figure, format: Format, path: &Path) -> Result<()> {
    let failed = |e: &dyn Display| anyhow!("cannot write plot {}: {}", path.display(), e);
    let size = figure.size();
    match format {
        Format::Svg => {
            let svg = render_svg(figure).map_err(|e| failed(&e))?;
            std::fs::write(path, svg).map_err(|e| failed(&e))
        }
        Format::Png => {
            // Drawn in memory first, so that a failed drawing leaves no partial file behind.
            let pixels = render_rgb(figure).map_err(|e| failed(&e))?;
            let mut backend = BitMapBackend::new(path, size);
            backend
                .blit_bitmap((0, 0), size, &pixels)
                .map_err(|e| failed(&one_line(&e.to_string())))?;
            backend
                .present()
                .map_err(|e| failed(&one_line(&e.to_string())))
        }
    }
}

fn render_svg(figure: &impl Figure) -> Result<String> {
    ensure_font()?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, figure.size()).into_drawing_area();
        figure.draw(&root)?;
        root.present().map_err(drawing)?;
    }
    Ok(svg)
}

/// The figure as 8-bit RGB pixels, row by row.
fn render_rgb(figure: &impl Figure) -> Result<Vec<u8>> {
    ensure_font()?;
    let (width, height) = figure.size();
    let mut pixels = vec![0u8; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, (width, height)).into_drawing_area();
        figure.draw(&root)?;
        root.present().map_err(drawing)?;
    }
    Ok(pixels)
}

// ---------------------------------------------------------------------------------------------
// Shared helpers

fn font(size: u32) -> TextStyle<'static> {
    TextStyle::from((FONT_FAMILY, size).into_font()).color(&BLACK)
}

/// Fills `root` white and draws `title` at its top; returns the area below the title.
fn start<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
) -> Result<DrawingArea<DB, Shift>> {
    root.fill(&WHITE).map_err(drawing)?;
    let title = one_line(title);
    if title.is_empty() {
        return Ok(root.clone());
    }
    root.titled(&title, font(TITLE_SIZE)).map_err(drawing)
}

/// A short tick label: at most four decimals, exponent notation for very large or small values.
fn tick(value: f64) -> String {
    let magnitude = value.abs();
    if value == 0.0 || !value.is_finite() {
        return if value.is_finite() {
            "0".into()
        } else {
            value.to_string()
        };
    }
    if !(1e-3..1e5).contains(&magnitude) {
        let text = format!("{value:.2e}");
        let (mantissa, exponent) = text.split_once('e').unwrap_or((&text, "0"));
        let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
        return format!("{mantissa}e{exponent}");
    }
    let text = format!("{value:.4}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    if text == "-0" {
        "0".into()
    } else {
        text.into()
    }
}

/// Running minimum and maximum.
#[derive(Debug, Clone, Copy)]
struct Bounds {
    lo: f64,
    hi: f64,
}

impl Bounds {
    const EMPTY: Bounds = Bounds {
        lo: f64::INFINITY,
        hi: f64::NEG_INFINITY,
    };

    fn add(&mut self, value: f64) {
        self.lo = self.lo.min(value);
        self.hi = self.hi.max(value);
    }

    fn is_empty(&self) -> bool {
        self.lo > self.hi
    }
}

/// The largest ratio of the ends of a logarithmic axis; plotters' tick placement needs it finite.
const MAX_LOG_RATIO: f64 = 1e300;

/// `lo..hi`, or a range of its own around a (numerically) constant value, and whether it was
/// widened that way; an error when the span overflows.
fn tight_range(bounds: Bounds, what: &str) -> Result<(Range<f64>, bool)> {
    let Bounds { lo, hi } = bounds;
    let span = hi - lo;
    if !span.is_finite() {
        bail!("the {what} values span too wide a range to plot ({lo:e} to {hi:e})");
    }
    let scale = lo.abs().max(hi.abs());
    if span <= scale * 1e-9 {
        let half = if scale == 0.0 { 1.0 } else { scale * 0.1 };
        return Ok((clamp_finite(lo - half)..clamp_finite(hi + half), true));
    }
    Ok((lo..hi, false))
}

fn clamp_finite(value: f64) -> f64 {
    value.clamp(-f64::MAX, f64::MAX)
}

/// `lo..hi` widened by 5 % on each side (see [`tight_range`] for constant values).
fn pad_linear(bounds: Bounds, what: &str) -> Result<Range<f64>> {
    let (range, widened) = tight_range(bounds, what)?;
    if widened {
        return Ok(range);
    }
    let margin = (range.end - range.start) * 0.05;
    let padded = clamp_finite(range.start - margin)..clamp_finite(range.end + margin);
    Ok(if (padded.end - padded.start).is_finite() {
        padded
    } else {
        range
    })
}

/// `lo..hi` (both positive) widened by 5 % of its decades on each side (a factor of 2 for a
/// constant value); an error when it spans more than [`MAX_LOG_RATIO`].
fn pad_log(bounds: Bounds) -> Result<Range<f64>> {
    let Bounds { lo, hi } = bounds;
    let ratio = hi / lo;
    if !ratio.is_finite() || ratio > MAX_LOG_RATIO {
        bail!("the positive y values span too many decades to plot ({lo:e} to {hi:e})");
    }
    let factor = if ratio <= 1.0 + 1e-9 {
        2.0
    } else {
        ratio.powf(0.05)
    };
    let start = lo / factor;
    let end = (hi * factor).min(f64::MAX);
    let padded_ratio = end / start;
    Ok(
        if start > 0.0 && padded_ratio.is_finite() && padded_ratio <= MAX_LOG_RATIO * 1e4 {
            start..end
        } else {
            lo..hi
        },
    )
}

/// Splits a sequence of optional points into runs of consecutive present points.
fn runs<T>(points: impl IntoIterator<Item = Option<T>>) -> Vec<Vec<T>> {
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
fn draw_runs<DB, Y>(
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

// ---------------------------------------------------------------------------------------------
// Line chart

/// A series reduced to what is drawn.
struct SeriesPlan {
    label: String,
    lines: Vec<Vec<(f64, f64)>>,
    /// Closed outlines: the upper bound left to right, then the lower bound back.
    bands: Vec<Vec<(f64, f64)>>,
}

struct LinePlan<'a> {
    chart: &'a LineChart,
    series: Vec<SeriesPlan>,
    x_range: Range<f64>,
    y_range: Range<f64>,
    legend: SeriesLabelPosition,
}

fn plan_line_chart(chart: &LineChart) -> Result<LinePlan<'_>> {
    if chart.series.is_empty() {
        bail!("line chart {:?} has no series", chart.title);
    }
    let log = chart.log_y;
    let usable = |v: f64| v.is_finite() && (!log || v > 0.0);
    let mut x_bounds = Bounds::EMPTY;
    let mut y_bounds = Bounds::EMPTY;
    let mut series = Vec::with_capacity(chart.series.len());
    for s in &chart.series {
        let n = s.x.len();
        if s.mean.len() != n {
            bail!(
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
        if let Some((lower, upper)) = &s.band {
            for (bound, values) in [("lower", lower), ("upper", upper)] {
                if values.len() != n {
                    bail!(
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
                if run.len() >= 2 {
                    let mut outline: Vec<(f64, f64)> =
                        run.iter().map(|&(x, _, hi)| (x, hi)).collect();
                    outline.extend(run.iter().rev().map(|&(x, lo, _)| (x, lo)));
                    bands.push(outline);
                }
            }
        }
        for &(x, y) in lines.iter().flatten() {
            x_bounds.add(x);
            y_bounds.add(y);
        }
        series.push(SeriesPlan {
            label: one_line(&s.label),
            lines,
            bands,
        });
    }
    if x_bounds.is_empty() {
        if log {
            bail!(
                "line chart {:?}: no positive finite values to plot on a logarithmic y axis",
                chart.title
            );
        }
        bail!("line chart {:?}: no finite values to plot", chart.title);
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
            draw_runs(chart, &series.lines, color)?;
            if !series.label.is_empty() {
                any_label = true;
                let has_band = !series.bands.is_empty();
                // An empty series that only carries the legend entry.
                chart
                    .draw_series(LineSeries::new(std::iter::empty(), color.stroke_width(2)))
                    .map_err(drawing)?
                    .label(series.label.clone())
                    .legend(move |(x, y)| {
                        let band = if has_band {
                            color.mix(0.2)
                        } else {
                            TRANSPARENT
                        };
                        EmptyElement::at((x, y))
                            + Rectangle::new([(0, -6), (24, 6)], band.filled())
                            + PathElement::new(vec![(0, 0), (24, 0)], color.stroke_width(2))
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

// ---------------------------------------------------------------------------------------------
// Heat map

struct HeatPlan<'a> {
    map: &'a HeatMap,
    x_edges: Vec<f64>,
    y_edges: Vec<f64>,
    /// The finite values' range.
    values: Bounds,
    /// The colour bar's range: the values' range, widened if they are constant.
    bar_range: Range<f64>,
}

/// The cell edges around strictly monotonic centres (a single centre gets a cell of width 1, or
/// 10 % of its magnitude if that is more).
fn cell_edges(centres: &[f64], axis: &str) -> Result<Vec<f64>> {
    if centres.is_empty() {
        bail!("heat map: {axis} has no centres");
    }
    if let Some(i) = centres.iter().position(|c| !c.is_finite()) {
        bail!("heat map: {axis} centre {i} is not finite ({})", centres[i]);
    }
    if centres.len() == 1 {
        let (centre, half) = (centres[0], 0.5f64.max(centres[0].abs() * 0.05));
        return Ok(vec![centre - half, centre + half]);
    }
    let increasing = centres[1] > centres[0];
    let monotonic = centres
        .windows(2)
        .all(|w| if increasing { w[1] > w[0] } else { w[1] < w[0] });
    if !monotonic {
        bail!("heat map: the {axis} centres are not strictly increasing or decreasing");
    }
    let n = centres.len();
    let mut edges = Vec::with_capacity(n + 1);
    edges.push(centres[0] - (centres[1] - centres[0]) / 2.0);
    edges.extend(centres.windows(2).map(|w| w[0] + (w[1] - w[0]) / 2.0));
    edges.push(centres[n - 1] + (centres[n - 1] - centres[n - 2]) / 2.0);
    let (lo, hi) = (edges[0].min(edges[n]), edges[0].max(edges[n]));
    if !(hi - lo).is_finite() {
        bail!("heat map: the {axis} centres span too wide a range to plot");
    }
    // plotters' tick placement needs a span well above the values' rounding error.
    if hi - lo <= lo.abs().max(hi.abs()) * 1e-9 {
        bail!("heat map: the {axis} centres are too close together to plot");
    }
    Ok(edges)
}

fn plan_heat_map(map: &HeatMap) -> Result<HeatPlan<'_>> {
    let x_edges = cell_edges(&map.x, "x")?;
    let y_edges = cell_edges(&map.y, "y")?;
    if map.values.len() != map.y.len() {
        bail!(
            "heat map: values has {} rows but y has {} centres",
            map.values.len(),
            map.y.len()
        );
    }
    let mut values = Bounds::EMPTY;
    for (r, row) in map.values.iter().enumerate() {
        if row.len() != map.x.len() {
            bail!(
                "heat map: row {r} of values has {} entries but x has {} centres",
                row.len(),
                map.x.len()
            );
        }
        row.iter()
            .filter(|v| v.is_finite())
            .for_each(|&v| values.add(v));
    }
    if values.is_empty() {
        bail!("heat map {:?}: no finite values to plot", map.title);
    }
    let (bar_range, _) = tight_range(values, "heat map")?;
    Ok(HeatPlan {
        map,
        x_edges,
        y_edges,
        values,
        bar_range,
    })
}

/// The colour map at `t` in [0, 1] (clamped; NaN is the middle).
fn color_map(t: f64) -> RGBColor {
    let t = if t.is_nan() { 0.5 } else { t.clamp(0.0, 1.0) };
    let position = t * (COLOR_MAP.len() - 1) as f64;
    let i = (position.floor() as usize).min(COLOR_MAP.len() - 2);
    let f = position - i as f64;
    let (a, b) = (COLOR_MAP[i], COLOR_MAP[i + 1]);
    let mix = |a: u8, b: u8| (f64::from(a) + (f64::from(b) - f64::from(a)) * f).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Where `value` lies between `lo` and `hi` (0.5 when they are equal); overflow-safe.
fn fraction(value: f64, lo: f64, hi: f64) -> f64 {
    let span = hi / 2.0 - lo / 2.0;
    if span > 0.0 {
        (value / 2.0 - lo / 2.0) / span
    } else {
        0.5
    }
}

fn span_of(edges: &[f64]) -> Range<f64> {
    let (a, b) = (edges[0], edges[edges.len() - 1]);
    a.min(b)..a.max(b)
}

impl Figure for HeatPlan<'_> {
    fn size(&self) -> (u32, u32) {
        HEAT_MAP_SIZE
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        let area = start(root, &self.map.title)?;
        let (map_area, bar_area) = area.split_horizontally(area.dim_in_pixel().0 as i32 - 130);

        let mut chart = ChartBuilder::on(&map_area)
            .margin(15)
            .x_label_area_size(55)
            .y_label_area_size(80)
            .build_cartesian_2d(span_of(&self.x_edges), span_of(&self.y_edges))
            .map_err(drawing)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(one_line(&self.map.x_label))
            .y_desc(one_line(&self.map.y_label))
            .x_label_formatter(&|v| tick(*v))
            .y_label_formatter(&|v| tick(*v))
            .label_style(font(TICK_SIZE))
            .axis_desc_style(font(DESC_SIZE))
            .draw()
            .map_err(drawing)?;
        let Bounds { lo, hi } = self.values;
        let cells = self.map.values.iter().enumerate().flat_map(|(r, row)| {
            row.iter().enumerate().map(move |(c, &v)| {
                let color = if v.is_finite() {
                    color_map(fraction(v, lo, hi))
                } else {
                    MISSING_COLOR
                };
                Rectangle::new(
                    [
                        (self.x_edges[c], self.y_edges[r]),
                        (self.x_edges[c + 1], self.y_edges[r + 1]),
                    ],
                    color.filled(),
                )
            })
        });
        chart.draw_series(cells).map_err(drawing)?;

        // The colour bar: the map's gradient over the values' range, labelled on the right.
        let bar_range = self.bar_range.clone();
        let mut bar = ChartBuilder::on(&bar_area)
            .margin_top(15)
            .margin_bottom(15 + 55)
            .margin_left(15)
            .margin_right(8)
            .right_y_label_area_size(75)
            .build_cartesian_2d(0.0..1.0, bar_range.clone())
            .map_err(drawing)?;
        bar.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_desc(one_line(&self.map.colorbar_label))
            .y_label_formatter(&|v| tick(*v))
            .label_style(font(TICK_SIZE))
            .axis_desc_style(font(DESC_SIZE))
            .draw()
            .map_err(drawing)?;
        const STEPS: usize = 128;
        let step = (bar_range.end - bar_range.start) / STEPS as f64;
        let strips = (0..STEPS).map(|k| {
            let v0 = bar_range.start + step * k as f64;
            let v1 = if k + 1 == STEPS {
                bar_range.end
            } else {
                v0 + step
            };
            let color = color_map(fraction(v0 + step / 2.0, lo, hi));
            Rectangle::new([(0.0, v0), (1.0, v1)], color.filled())
        });
        bar.draw_series(strips).map_err(drawing)?;
        bar.draw_series(std::iter::once(Rectangle::new(
            [(0.0, bar_range.start), (1.0, bar_range.end)],
            BLACK.stroke_width(1),
        )))
        .map_err(drawing)?;
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------------
// Time series

struct PanelPlan {
    label: String,
    runs: Vec<Vec<(f64, f64)>>,
    y_range: Range<f64>,
}

struct TimePlan<'a> {
    series: &'a TimeSeries,
    panels: Vec<PanelPlan>,
    time_range: Range<f64>,
}

fn plan_time_series(series: &TimeSeries) -> Result<TimePlan<'_>> {
    if series.panels.is_empty() {
        bail!("time series {:?} has no panels", series.title);
    }
    if series.panels.len() > MAX_PANELS {
        bail!(
            "time series {:?} has {} panels; at most {MAX_PANELS} fit in one figure",
            series.title,
            series.panels.len()
        );
    }
    let n = series.time.len();
    let mut time_bounds = Bounds::EMPTY;
    series
        .time
        .iter()
        .filter(|t| t.is_finite())
        .for_each(|&t| time_bounds.add(t));
    let mut panels = Vec::with_capacity(series.panels.len());
    for (label, values) in &series.panels {
        if values.len() != n {
            bail!(
                "panel {label:?} has {} values but time has {n}",
                values.len()
            );
        }
        let runs = runs((0..n).map(|i| {
            let (t, v) = (series.time[i], values[i]);
            (t.is_finite() && v.is_finite()).then_some((t, v))
        }));
        let mut bounds = Bounds::EMPTY;
        runs.iter().flatten().for_each(|&(_, v)| bounds.add(v));
        if bounds.is_empty() {
            bail!("panel {label:?}: no finite values to plot");
        }
        panels.push(PanelPlan {
            label: one_line(label),
            runs,
            y_range: pad_linear(bounds, &format!("panel {label:?}"))?,
        });
    }
    // Some panel has a finite point, so some time is finite.
    let (time_range, _) = tight_range(time_bounds, "time")?;
    Ok(TimePlan {
        series,
        panels,
        time_range,
    })
}

impl Figure for TimePlan<'_> {
    fn size(&self) -> (u32, u32) {
        let title = if one_line(&self.series.title).is_empty() {
            0
        } else {
            TITLE_HEIGHT
        };
        let height = title + PANEL_HEIGHT * self.panels.len() as u32 + TIME_AXIS_HEIGHT;
        (TIME_SERIES_WIDTH, height)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        root.fill(&WHITE).map_err(drawing)?;
        let title = one_line(&self.series.title);
        let area = if title.is_empty() {
            root.clone()
        } else {
            let (top, rest) = root.split_vertically(TITLE_HEIGHT as i32);
            top.draw(&Text::new(
                title,
                (TIME_SERIES_WIDTH as i32 / 2, TITLE_HEIGHT as i32 / 2),
                font(TITLE_SIZE).pos(Pos::new(HPos::Center, VPos::Center)),
            ))
            .map_err(drawing)?;
            rest
        };
        let breaks: Vec<i32> = (1..self.panels.len())
            .map(|k| (PANEL_HEIGHT as usize * k) as i32)
            .collect();
        let areas = area.split_by_breakpoints::<i32, i32, _, _>([], breaks);
        let time_label = one_line(&self.series.time_label);
        for (k, (panel, panel_area)) in self.panels.iter().zip(&areas).enumerate() {
            let bottom = k + 1 == self.panels.len();
            let color = PALETTE[k % PALETTE.len()];
            let mut chart = ChartBuilder::on(panel_area)
                .margin_top(10)
                .margin_bottom(if bottom { 0 } else { 10 })
                .margin_left(15)
                .margin_right(25)
                .x_label_area_size(if bottom { TIME_AXIS_HEIGHT + 10 } else { 0 })
                .y_label_area_size(85)
                .build_cartesian_2d(self.time_range.clone(), panel.y_range.clone())
                .map_err(drawing)?;
            let mut mesh = chart.configure_mesh();
            mesh.y_desc(panel.label.clone())
                .x_label_formatter(&|v| tick(*v))
                .y_label_formatter(&|v| tick(*v))
                .y_labels(5)
                .label_style(font(TICK_SIZE))
                .axis_desc_style(font(DESC_SIZE))
                .light_line_style(RGBColor(0, 0, 0).mix(0.04))
                .bold_line_style(RGBColor(0, 0, 0).mix(0.12));
            if bottom {
                mesh.x_desc(time_label.clone());
            }
            mesh.draw().map_err(drawing)?;
            draw_runs(&mut chart, &panel.runs, color)?;
        }
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------------

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a];

    /// A fresh directory under the system's temporary directory, removed on drop.
    struct TempDir(PathBuf);

    impl TempDir {
        fn new(name: &str) -> TempDir {
            use std::sync::atomic::{AtomicUsize, Ordering};
            static COUNTER: AtomicUsize = AtomicUsize::new(0);
            let unique = format!(
                "rlcontrol-plot-{name}-{}-{}",
                std::process::id(),
                COUNTER.fetch_add(1, Ordering::Relaxed)
            );
            let dir = std::env::temp_dir().join(unique);
            std::fs::create_dir_all(&dir).unwrap();
            TempDir(dir)
        }

        fn path(&self, file: &str) -> PathBuf {
            self.0.join(file)
        }
    }

    impl Drop for TempDir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    fn series(label: &str, offset: f64, band: bool) -> Series {
        let x: Vec<f64> = (0..50).map(f64::from).collect();
        let mean: Vec<f64> = x.iter().map(|x| offset + (x / 10.0).tanh()).collect();
        let band = band.then(|| {
            (
                mean.iter().map(|m| m - 0.1).collect(),
                mean.iter().map(|m| m + 0.1).collect(),
            )
        });
        Series {
            label: label.into(),
            x,
            mean,
            band,
        }
    }

    fn line_chart() -> LineChart {
        LineChart {
            title: "Learning curves".into(),
            x_label: "episode".into(),
            y_label: "return".into(),
            series: vec![series("Q-learning", 0.0, true), series("SARSA", 0.5, false)],
            log_y: false,
        }
    }

    fn heat_map() -> HeatMap {
        let x: Vec<f64> = (0..30).map(|i| -3.0 + 0.2 * f64::from(i)).collect();
        let y: Vec<f64> = (0..20).map(|i| -2.0 + 0.2 * f64::from(i)).collect();
        let values = y
            .iter()
            .map(|y| x.iter().map(|x| x.sin() * y.cos()).collect())
            .collect();
        HeatMap {
            title: "Greedy policy".into(),
            x_label: "angle".into(),
            y_label: "velocity".into(),
            x,
            y,
            values,
            colorbar_label: "action".into(),
        }
    }

    fn time_series() -> TimeSeries {
        let time: Vec<f64> = (0..100).map(|i| 0.05 * f64::from(i)).collect();
        let panels = vec![
            ("angle".to_string(), time.iter().map(|t| t.cos()).collect()),
            (
                "velocity".to_string(),
                time.iter().map(|t| -t.sin()).collect(),
            ),
            ("input".to_string(), vec![3.0; time.len()]),
        ];
        TimeSeries {
            title: "Swing-up trajectory".into(),
            time,
            time_label: "time [s]".into(),
            panels,
        }
    }

    fn check_svg(path: &Path, texts: &[&str]) {
        let svg = std::fs::read_to_string(path).unwrap();
        assert!(
            svg.starts_with("<svg") || svg.starts_with("<?xml"),
            "{svg:.80}"
        );
        for text in texts {
            assert!(svg.contains(text), "{} lacks {text:?}", path.display());
        }
    }

    fn check_png(path: &Path) {
        let png = std::fs::read(path).unwrap();
        assert!(
            png.len() > PNG_SIGNATURE.len(),
            "{} is empty",
            path.display()
        );
        assert_eq!(png[..8], PNG_SIGNATURE, "{}", path.display());
    }

    /// Whether the pixels of rows `rows` are not all the same colour.
    fn varied(pixels: &[u8], width: u32, rows: Range<u32>) -> bool {
        let row_bytes = width as usize * 3;
        let strip = &pixels[rows.start as usize * row_bytes..rows.end as usize * row_bytes];
        let first = &strip[..3];
        strip.chunks(3).any(|p| p != first)
    }

    fn error(result: Result<()>) -> String {
        let message = result.unwrap_err().to_string();
        assert!(!message.contains('\n'), "{message:?}");
        message
    }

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
            }],
            log_y: true,
            ..line_chart()
        };
        let message = error(write_line_chart(&chart, &dir.path("decades.png")));
        assert!(message.contains("too many decades"), "{message}");
    }

    #[test]
    fn heat_map_and_time_series_tolerate_extreme_ranges() {
        let dir = TempDir::new("extreme");
        let path = dir.path("extreme.png");
        for (x, value) in [
            (vec![1.0, 1.0 + 4e-16, 1.0 + 8e-16], 1e300),
            (vec![1e10, 1e10 + 2e-6, 1e10 + 4e-6], 1.0),
            (vec![-8e307, 8e307 - 1e292], -f64::MAX),
            (vec![1e-310, 2e-310, 3e-310], 1e-320),
        ] {
            let map = HeatMap {
                values: vec![vec![value, value / 2.0, f64::NAN]; 2],
                x,
                y: vec![0.0, 1.0],
                ..heat_map()
            };
            match write_heat_map(&map, &path) {
                Ok(()) => check_png(&path),
                Err(e) => assert!(e.to_string().contains("too "), "{e}"),
            }
        }
        let map = HeatMap {
            values: vec![vec![-f64::MAX, f64::MAX]],
            x: vec![0.0, 1.0],
            y: vec![0.0],
            ..heat_map()
        };
        let message = error(write_heat_map(&map, &path));
        assert!(message.contains("too wide"), "{message}");
        for time in [vec![5.0, 5.0, 5.0], vec![-f64::MAX, 0.0, f64::MAX]] {
            let series = TimeSeries {
                time,
                panels: vec![("constant".into(), vec![1e300; 3])],
                ..time_series()
            };
            match write_time_series(&series, &path) {
                Ok(()) => check_png(&path),
                Err(e) => assert!(e.to_string().contains("too wide"), "{e}"),
            }
        }
    }

    #[test]
    fn png_text_is_drawn() {
        // The title strip holds only the title: if the font did not render, it would be blank.
        let chart = line_chart();
        let plan = plan_line_chart(&chart).unwrap();
        let (width, _) = plan.size();
        let pixels = render_rgb(&plan).unwrap();
        assert!(varied(&pixels, width, 0..TITLE_HEIGHT - 10));
        // The same without a title: the top rows stay white.
        let untitled = LineChart {
            title: String::new(),
            ..line_chart()
        };
        let plan = plan_line_chart(&untitled).unwrap();
        let pixels = render_rgb(&plan).unwrap();
        assert!(!varied(&pixels, width, 0..10));
    }

    #[test]
    fn heat_map_svg_and_png() {
        let dir = TempDir::new("heat");
        let mut map = heat_map();
        write_heat_map(&map, &dir.path("map.svg")).unwrap();
        check_svg(
            &dir.path("map.svg"),
            &["Greedy policy", "angle", "velocity", "action"],
        );
        map.values[3][4] = f64::NAN;
        map.y.reverse();
        write_heat_map(&map, &dir.path("map.png")).unwrap();
        check_png(&dir.path("map.png"));
        // A constant map of one cell.
        let single = HeatMap {
            x: vec![1.0],
            y: vec![2.0],
            values: vec![vec![7.0]],
            ..heat_map()
        };
        write_heat_map(&single, &dir.path("single.png")).unwrap();
        check_png(&dir.path("single.png"));
    }

    #[test]
    fn time_series_svg_and_png() {
        let dir = TempDir::new("time");
        let mut series = time_series();
        write_time_series(&series, &dir.path("trajectory.svg")).unwrap();
        check_svg(
            &dir.path("trajectory.svg"),
            &[
                "Swing-up trajectory",
                "angle",
                "velocity",
                "input",
                "time [s]",
            ],
        );
        series.panels[1].1[7] = f64::NAN;
        write_time_series(&series, &dir.path("trajectory.png")).unwrap();
        check_png(&dir.path("trajectory.png"));
        let pixels = render_rgb(&plan_time_series(&series).unwrap()).unwrap();
        assert!(varied(&pixels, TIME_SERIES_WIDTH, 0..TITLE_HEIGHT - 10));
    }

    #[test]
    fn unknown_extension_is_an_error() {
        let dir = TempDir::new("ext");
        for file in ["plot.pdf", "plot", "plot.svg.txt"] {
            let path = dir.path(file);
            let message = error(write_line_chart(&line_chart(), &path));
            assert!(message.contains(&path.display().to_string()), "{message}");
            assert!(
                message.contains(".svg") && message.contains(".png"),
                "{message}"
            );
            error(write_heat_map(&heat_map(), &path));
            error(write_time_series(&time_series(), &path));
            assert!(!path.exists());
        }
    }

    #[test]
    fn mismatched_lengths_are_errors() {
        let dir = TempDir::new("lengths");
        let path = dir.path("plot.svg");
        let mut chart = line_chart();
        chart.series[1].mean.pop();
        let message = error(write_line_chart(&chart, &path));
        assert!(
            message.contains("SARSA") && message.contains("mean has 49"),
            "{message}"
        );

        let mut chart = line_chart();
        if let Some((_, upper)) = &mut chart.series[0].band {
            upper.push(1.0);
        }
        let message = error(write_line_chart(&chart, &path));
        assert!(
            message.contains("Q-learning") && message.contains("upper"),
            "{message}"
        );

        let mut map = heat_map();
        map.values.pop();
        let message = error(write_heat_map(&map, &path));
        assert!(
            message.contains("19 rows") && message.contains("20"),
            "{message}"
        );
        let mut map = heat_map();
        map.values[5].push(0.0);
        let message = error(write_heat_map(&map, &path));
        assert!(message.contains("row 5"), "{message}");
        let mut map = heat_map();
        map.x.swap(0, 1);
        let message = error(write_heat_map(&map, &path));
        assert!(message.contains("x centres"), "{message}");

        let mut series = time_series();
        series.panels[2].1.push(0.0);
        let message = error(write_time_series(&series, &path));
        assert!(
            message.contains("input") && message.contains("101"),
            "{message}"
        );
        assert!(!path.exists());
    }

    #[test]
    fn empty_and_non_finite_data_are_errors() {
        let dir = TempDir::new("empty");
        let path = dir.path("plot.png");
        let mut chart = line_chart();
        chart.series.clear();
        let message = error(write_line_chart(&chart, &path));
        assert!(message.contains("no series"), "{message}");

        let chart = LineChart {
            series: vec![Series {
                label: "nan".into(),
                x: vec![0.0, 1.0, 2.0],
                mean: vec![f64::NAN; 3],
                band: Some((vec![f64::NAN; 3], vec![f64::INFINITY; 3])),
            }],
            ..line_chart()
        };
        let message = error(write_line_chart(&chart, &path));
        assert!(message.contains("no finite values"), "{message}");
        let chart = LineChart {
            series: vec![Series {
                label: "empty".into(),
                x: vec![],
                mean: vec![],
                band: None,
            }],
            ..line_chart()
        };
        error(write_line_chart(&chart, &path));

        let mut map = heat_map();
        map.values = vec![vec![f64::NAN; map.x.len()]; map.y.len()];
        let message = error(write_heat_map(&map, &path));
        assert!(message.contains("no finite values"), "{message}");
        let empty = HeatMap {
            x: vec![],
            y: vec![],
            values: vec![],
            ..heat_map()
        };
        error(write_heat_map(&empty, &path));

        let mut series = time_series();
        series.panels[0].1 = vec![f64::NAN; series.time.len()];
        let message = error(write_time_series(&series, &path));
        assert!(
            message.contains("angle") && message.contains("no finite"),
            "{message}"
        );
        let mut series = time_series();
        series.panels.clear();
        let message = error(write_time_series(&series, &path));
        assert!(message.contains("no panels"), "{message}");
        assert!(!path.exists());
    }

    #[test]
    fn unwritable_path_is_an_error_naming_it() {
        let dir = TempDir::new("unwritable");
        for file in ["missing/plot.svg", "missing/plot.png"] {
            let path = dir.path(file);
            let message = error(write_line_chart(&line_chart(), &path));
            assert!(message.contains(&path.display().to_string()), "{message}");
            error(write_heat_map(&heat_map(), &path));
            error(write_time_series(&time_series(), &path));
        }
    }

    #[test]
    fn color_map_runs_from_dark_purple_to_yellow() {
        assert_eq!(color_map(0.0), RGBColor(68, 1, 84));
        assert_eq!(color_map(1.0), RGBColor(253, 231, 37));
        assert_eq!(color_map(f64::NAN), color_map(0.5));
        assert_eq!(color_map(-3.0), color_map(0.0));
        assert_eq!(fraction(f64::MAX, -f64::MAX, f64::MAX), 1.0);
        assert_eq!(tick(0.30000000000000004), "0.3");
        assert_eq!(tick(125000.0), "1.25e5");
        assert_eq!(tick(-0.0), "0");
    }
}
