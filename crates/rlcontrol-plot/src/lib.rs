//! # rlcontrol-plot
//!
//! Figures for experiments in reinforcement learning and control: learning curves (line charts
//! with confidence bands), heat maps over 2-D grids (policies, value functions) and stacked
//! time series (trajectories), and mazes with paths and arrows (the notes' pictures of traces and
//! replay), drawn from plain numbers and written as SVG or PNG.
//!
//! A figure is a plain struct ([`LineChart`], [`HeatMap`], [`TimeSeries`]); `write_*` draws it
//! to a file whose extension chooses the format (`.svg` or `.png`, in any case), and `*_svg`
//! returns the SVG document as text, e.g. for an HTML page. Text is drawn with the bundled
//! DejaVu Sans (`assets/DejaVuSans.ttf`, license in `assets/DejaVuSans-LICENSE.txt`), so PNGs
//! need no system fonts. Non-finite values are skipped (lines break there); every problem with
//! the input is a [`PlotError`] with a one-line message, never a panic.
//!
//! Files are written atomically: the figure is rendered in memory, written to a temporary file
//! in the target's directory (`.<name>.tmp-<process id>-<count>`) and renamed over the target,
//! so a reader never sees a half-written figure and a failure leaves the previous file (if
//! any) untouched. An existing file is replaced; callers that must not overwrite check first.
//!
//! PNG text is laid out glyph by glyph (plotters' ab_glyph support has no shaping and drops
//! glyphs' left side bearings), so combining marks such as the dot of `α̇` (α + U+0307) land
//! beside their letter rather than above it; SVG text is laid out by the viewer.
//!
//! ```
//! use rlcontrol_plot::{LineChart, Series, line_chart_svg, write_line_chart};
//!
//! let x: Vec<f64> = (0..20).map(f64::from).collect();
//! let chart = LineChart {
//!     title: "Learning curve".into(),
//!     x_label: "episode".into(),
//!     y_label: "return".into(),
//!     series: vec![Series {
//!         label: "Q-learning".into(),
//!         mean: x.iter().map(|e| 1.0 - (-e / 5.0).exp()).collect(),
//!         band: None,
//!         x,
//!         ..Default::default()
//!     }],
//!     log_y: false,
//! };
//! let svg = line_chart_svg(&chart)?;
//! assert!(svg.contains("Learning curve") && svg.contains("Q-learning"));
//!
//! let path = std::env::temp_dir().join(format!("rlcontrol-plot-doc-{}.png", std::process::id()));
//! write_line_chart(&chart, &path)?;
//! assert!(std::fs::metadata(&path)?.len() > 0);
//! std::fs::remove_file(&path)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![deny(missing_docs)]

mod axes;
mod error;
mod heat_map;
mod line_chart;
mod lines;
mod maze;
mod output;
mod style;
mod time_series;

#[cfg(test)]
mod picture_tests;
#[cfg(test)]
mod test_support;

use std::path::Path;

pub use error::{PlotError, Result};
pub use output::EXTENSIONS;

use heat_map::plan_heat_map;
use line_chart::plan_line_chart;
use maze::plan_maze;
use output::{format_of, render_svg, write_figure};
use time_series::plan_time_series;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum SeriesStyle {
    /// A solid line through the points, the band shaded around it.
    #[default]
    Line,
    /// A dashed line through the points (e.g. a reference level), the band shaded around it.
    Dashed,
    /// A marker at each point and the band as error bars, no line between the points: for
    /// discrete settings (a sweep's values), where a line would suggest values in between.
    Markers,
}

/// One curve: mean over runs with an optional confidence band.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Series {
    /// The legend entry (no entry when empty).
    pub label: String,
    /// The x coordinates, one per point.
    pub x: Vec<f64>,
    /// The mean over runs at each x.
    pub mean: Vec<f64>,
    /// The band's lower and upper bounds at each x (e.g. a 95 % confidence interval).
    pub band: Option<(Vec<f64>, Vec<f64>)>,
    /// How the series is drawn.
    pub style: SeriesStyle,
}

/// A line chart.
#[derive(Debug, Clone, Default, PartialEq)]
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

/// Text drawn centred in one cell of a [`HeatMap`]: a start or goal marker, an arrow.
#[derive(Debug, Clone, PartialEq)]
pub struct CellMark {
    /// The cell's row, an index into [`HeatMap::y`].
    pub row: usize,
    /// The cell's column, an index into [`HeatMap::x`].
    pub column: usize,
    /// The text (a letter or a symbol such as `→`), black or white, whichever stands out.
    pub text: String,
}

/// A heat map of values on a grid (for 2-D state spaces: policy h(α, α̇) or Q slices; for
/// mazes, with walls as missing cells, rows counted from the top and marks in the cells).
#[derive(Debug, Clone, Default, PartialEq)]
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
    /// The label of the colour bar, read from bottom to top like the y axis label.
    pub colorbar_label: String,
    /// The y axis points down: the first row at the top, as a maze's map or a matrix is read.
    pub y_downward: bool,
    /// Text drawn in single cells, after the colours.
    pub marks: Vec<CellMark>,
}

/// Stacked time series sharing one time axis (e.g. α, α̇, u, r against time).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TimeSeries {
    /// The title above the panels.
    pub title: String,
    /// The time of each sample.
    pub time: Vec<f64>,
    /// The time axis label, shown under the bottom panel.
    pub time_label: String,
    /// One panel per entry, top to bottom: its y label and one value per sample.
    pub panels: Vec<(String, Vec<f64>)>,
    /// The panels (indices into `panels`) that hold an angle in radians wrapped into one turn
    /// (the pendulum's α in [−π, π)): their line breaks where consecutive values jump by more
    /// than π, instead of crossing the panel. [`angle_panels`] finds them by their unit.
    pub angles: Vec<usize>,
}

/// The panels whose label gives the unit `(rad)`: the angles, for [`TimeSeries::angles`]
/// (angular velocities, `(rad/s)`, are not angles).
pub fn angle_panels(panels: &[(String, Vec<f64>)]) -> Vec<usize> {
    panels
        .iter()
        .enumerate()
        .filter(|(_, (label, _))| label.trim_end().ends_with("(rad)"))
        .map(|(k, _)| k)
        .collect()
}

/// A maze drawn as panels side by side (the lecture notes' pictures of eligibility traces
/// and experience replay): walls, start `S` and goal `G`, and per panel shaded cells, paths and
/// arrows.
#[derive(Debug, Clone, PartialEq)]
pub struct Maze {
    /// The title above the panels.
    pub title: String,
    /// Rows of cells (row 0 at the top).
    pub rows: usize,
    /// Columns of cells (column 0 at the left).
    pub columns: usize,
    /// `walls[row][column]`: whether the cell is a wall (drawn dark).
    pub walls: Vec<Vec<bool>>,
    /// The start cell `(row, column)`, marked `S`.
    pub start: (usize, usize),
    /// The goal cell `(row, column)`, marked `G`.
    pub goal: (usize, usize),
    /// The panels, left to right.
    pub panels: Vec<MazePanel>,
}

/// One panel of a [`Maze`].
#[derive(Debug, Clone, PartialEq)]
pub struct MazePanel {
    /// The label under the panel (`(b) normal update`).
    pub label: String,
    /// Cells drawn grey.
    pub shaded: Vec<(usize, usize)>,
    /// Paths through cell centres, in palette colours in this order.
    pub paths: Vec<MazePath>,
    /// Arrows from a cell towards another.
    pub arrows: Vec<MazeArrow>,
}

/// A path of a [`MazePanel`] through the centres of its cells.
#[derive(Debug, Clone, PartialEq)]
pub struct MazePath {
    /// The cells `(row, column)` in order.
    pub cells: Vec<(usize, usize)>,
    /// Drawn dashed.
    pub dashed: bool,
    /// Drawn thick.
    pub thick: bool,
}

/// An arrow of a [`MazePanel`]: from the centre of `from` towards the centre of `to`.
#[derive(Debug, Clone, PartialEq)]
pub struct MazeArrow {
    /// The cell it starts in.
    pub from: (usize, usize),
    /// The cell it points to.
    pub to: (usize, usize),
    /// Its length as a fraction of a cell, in `[0, 1]` (0 draws nothing).
    pub length: f64,
}

/// Writes a line chart to `path` (`.svg` or `.png`), atomically, replacing an existing file.
pub fn write_line_chart(chart: &LineChart, path: &Path) -> Result<()> {
    let format = format_of(path)?;
    let plan = plan_line_chart(chart)?;
    write_figure(&plan, format, path)
}

/// Writes a heat map with a colour bar to `path` (`.svg` or `.png`), atomically, replacing an
/// existing file.
pub fn write_heat_map(map: &HeatMap, path: &Path) -> Result<()> {
    let format = format_of(path)?;
    let plan = plan_heat_map(map)?;
    write_figure(&plan, format, path)
}

/// Writes stacked time series to `path` (`.svg` or `.png`), atomically, replacing an existing
/// file.
pub fn write_time_series(series: &TimeSeries, path: &Path) -> Result<()> {
    let format = format_of(path)?;
    let plan = plan_time_series(series)?;
    write_figure(&plan, format, path)
}

/// Writes a maze picture to `path` (`.svg` or `.png`), atomically, replacing an existing file.
pub fn write_maze(maze: &Maze, path: &Path) -> Result<()> {
    let format = format_of(path)?;
    let plan = plan_maze(maze)?;
    write_figure(&plan, format, path)
}

/// A maze picture as an SVG document: the text [`write_maze`] writes to a `.svg` file.
pub fn maze_svg(maze: &Maze) -> Result<String> {
    render_svg(&plan_maze(maze)?)
}

/// A line chart as an SVG document: the text [`write_line_chart`] writes to a `.svg` file.
pub fn line_chart_svg(chart: &LineChart) -> Result<String> {
    render_svg(&plan_line_chart(chart)?)
}

/// A heat map as an SVG document: the text [`write_heat_map`] writes to a `.svg` file.
pub fn heat_map_svg(map: &HeatMap) -> Result<String> {
    render_svg(&plan_heat_map(map)?)
}

/// Stacked time series as an SVG document: the text [`write_time_series`] writes to a `.svg`
/// file.
pub fn time_series_svg(series: &TimeSeries) -> Result<String> {
    render_svg(&plan_time_series(series)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::*;

    #[test]
    fn svg_text_matches_the_files() {
        let dir = TempDir::new("svg-text");
        let path = dir.path("figure.svg");
        write_heat_map(&heat_map(), &path).unwrap();
        let file = std::fs::read_to_string(&path).unwrap();
        assert_eq!(file, heat_map_svg(&heat_map()).unwrap());
        write_time_series(&time_series(), &path).unwrap();
        let file = std::fs::read_to_string(&path).unwrap();
        assert_eq!(file, time_series_svg(&time_series()).unwrap());
        let mut map = heat_map();
        map.values.pop();
        let message = heat_map_svg(&map).unwrap_err().to_string();
        assert!(message.contains("19 rows"), "{message}");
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
                ..Default::default()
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
                ..Default::default()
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
}
