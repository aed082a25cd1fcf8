//! Heat maps: values on a 2-D grid of cell centres, coloured with viridis, and a colour bar.

use std::ops::Range;

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::HeatMap;
use crate::axes::{Bounds, tick, tight_range};
use crate::error::{Result, drawing, invalid, one_line};
use crate::output::Figure;
use crate::style::{DESC_SIZE, HEAT_MAP_SIZE, TICK_SIZE, draw_upward_text, font, start};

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
pub(crate) const MISSING_COLOR: RGBColor = RGBColor(200, 200, 200);

/// The colour bar's pixels right of its plotting area: the tick labels, then the label.
const BAR_LABEL_AREA: u32 = 75;
/// The margin right of the colour bar's label.
const BAR_MARGIN_RIGHT: u32 = 8;

/// A validated heat map: the cells' edges and the colour scale.
pub(crate) struct HeatPlan<'a> {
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
        invalid!("heat map: {axis} has no centres");
    }
    if let Some(i) = centres.iter().position(|c| !c.is_finite()) {
        invalid!("heat map: {axis} centre {i} is not finite ({})", centres[i]);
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
        invalid!("heat map: the {axis} centres are not strictly increasing or decreasing");
    }
    let n = centres.len();
    let mut edges = Vec::with_capacity(n + 1);
    edges.push(centres[0] - (centres[1] - centres[0]) / 2.0);
    edges.extend(centres.windows(2).map(|w| w[0] + (w[1] - w[0]) / 2.0));
    edges.push(centres[n - 1] + (centres[n - 1] - centres[n - 2]) / 2.0);
    let (lo, hi) = (edges[0].min(edges[n]), edges[0].max(edges[n]));
    if !(hi - lo).is_finite() {
        invalid!("heat map: the {axis} centres span too wide a range to plot");
    }
    // plotters' tick placement needs a span well above the values' rounding error.
    if hi - lo <= lo.abs().max(hi.abs()) * 1e-9 {
        invalid!("heat map: the {axis} centres are too close together to plot");
    }
    Ok(edges)
}

/// Checks `map` (monotonic centres, a value for every cell, something finite) and works out
/// the cells' edges.
pub(crate) fn plan_heat_map(map: &HeatMap) -> Result<HeatPlan<'_>> {
    let x_edges = cell_edges(&map.x, "x")?;
    let mut y_edges = cell_edges(&map.y, "y")?;
    if map.y_downward {
        // Drawn on an upward axis of −y, labelled with y.
        y_edges.iter_mut().for_each(|edge| *edge = -*edge);
    }
    for mark in &map.marks {
        if mark.row >= map.y.len() || mark.column >= map.x.len() {
            invalid!(
                "heat map: the mark {:?} is in cell (row {}, column {}) of a {} × {} grid",
                mark.text,
                mark.row,
                mark.column,
                map.y.len(),
                map.x.len()
            );
        }
    }
    if map.values.len() != map.y.len() {
        invalid!(
            "heat map: values has {} rows but y has {} centres",
            map.values.len(),
            map.y.len()
        );
    }
    let mut values = Bounds::EMPTY;
    for (r, row) in map.values.iter().enumerate() {
        if row.len() != map.x.len() {
            invalid!(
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
        invalid!("heat map {:?}: no finite values to plot", map.title);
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
        let y_sign = if self.map.y_downward { -1.0 } else { 1.0 };
        let y_tick = |v: &f64| tick(y_sign * *v);
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(one_line(&self.map.x_label))
            .y_desc(one_line(&self.map.y_label))
            .x_label_formatter(&|v| tick(*v))
            .y_label_formatter(&y_tick)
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
        self.draw_marks(&chart)?;

        // The colour bar: the map's gradient over the values' range, labelled on the right.
        let bar_range = self.bar_range.clone();
        let mut bar = ChartBuilder::on(&bar_area)
            .margin_top(15)
            .margin_bottom(15 + 55)
            .margin_left(15)
            .margin_right(BAR_MARGIN_RIGHT)
            .right_y_label_area_size(BAR_LABEL_AREA)
            .build_cartesian_2d(0.0..1.0, bar_range.clone())
            .map_err(drawing)?;
        // plotters turns a right-hand axis label clockwise (read top to bottom, upside down
        // beside the map's own y label); it is drawn here turned the other way.
        let (_, bar_rows) = bar.plotting_area().get_pixel_range();
        let (_, area_top) = bar_area.get_base_pixel();
        let label_x =
            bar_area.dim_in_pixel().0 as i32 - BAR_MARGIN_RIGHT as i32 - (DESC_SIZE as i32 * 3) / 4;
        let label_y = (bar_rows.start + bar_rows.end) / 2 - area_top;
        draw_upward_text(
            &bar_area,
            &one_line(&self.map.colorbar_label),
            font(DESC_SIZE),
            (label_x, label_y),
        )?;
        bar.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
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

impl HeatPlan<'_> {
    /// The marks' texts, centred in their cells, in black or white against the cell's colour,
    /// sized to the cell.
    fn draw_marks<DB: DrawingBackend>(
        &self,
        chart: &ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    ) -> Result<()> {
        let Bounds { lo, hi } = self.values;
        for mark in &self.map.marks {
            let (r, c) = (mark.row, mark.column);
            let corner = chart.backend_coord(&(self.x_edges[c], self.y_edges[r]));
            let opposite = chart.backend_coord(&(self.x_edges[c + 1], self.y_edges[r + 1]));
            let cell = (corner.0 - opposite.0)
                .abs()
                .min((corner.1 - opposite.1).abs());
            let size = (cell as f64 * 0.7).clamp(8.0, 32.0);
            let value = self.map.values[r][c];
            let background = if value.is_finite() {
                color_map(fraction(value, lo, hi))
            } else {
                MISSING_COLOR
            };
            let centre = (
                (self.x_edges[c] + self.x_edges[c + 1]) / 2.0,
                (self.y_edges[r] + self.y_edges[r + 1]) / 2.0,
            );
            let color = contrasting(background);
            let style = TextStyle::from((crate::style::FONT_FAMILY, size).into_font())
                .color(&color)
                .pos(Pos::new(HPos::Center, VPos::Center));
            chart
                .plotting_area()
                .draw(&Text::new(one_line(&mark.text), centre, style))
                .map_err(drawing)?;
        }
        Ok(())
    }
}

/// Black on light colours, white on dark ones.
fn contrasting(background: RGBColor) -> RGBColor {
    let RGBColor(r, g, b) = background;
    let luminance = 0.299 * f64::from(r) + 0.587 * f64::from(g) + 0.114 * f64::from(b);
    if luminance > 140.0 { BLACK } else { WHITE }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::*;
    use crate::{TimeSeries, write_heat_map, write_time_series};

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
