//! Picture tests: figures rendered to in-memory RGB pixels and checked where a defect shows
//! (text orientation, rows' order, marks in cells, lines across a panel, markers, dashes).

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::heat_map::{MISSING_COLOR, plan_heat_map};
use crate::line_chart::plan_line_chart;
use crate::output::{Figure, render_rgb};
use crate::style::{DESC_SIZE, PALETTE, font};
use crate::test_support::heat_map;
use crate::time_series::plan_time_series;
use crate::{CellMark, HeatMap, LineChart, Series, SeriesStyle, TimeSeries};

/// Rendered pixels with their width.
struct Picture {
    width: usize,
    height: usize,
    rgb: Vec<u8>,
}

impl Picture {
    fn of(figure: &impl Figure) -> Picture {
        let (width, height) = figure.size();
        Picture {
            width: width as usize,
            height: height as usize,
            rgb: render_rgb(figure).unwrap(),
        }
    }

    fn pixel(&self, x: usize, y: usize) -> (u8, u8, u8) {
        let i = (y * self.width + x) * 3;
        (self.rgb[i], self.rgb[i + 1], self.rgb[i + 2])
    }

    /// Whether `(x, y)` is dark ink (text, axes).
    fn ink(&self, x: usize, y: usize) -> bool {
        let (r, g, b) = self.pixel(x, y);
        u32::from(r) + u32::from(g) + u32::from(b) < 3 * 110
    }

    fn is(&self, x: usize, y: usize, color: RGBColor) -> bool {
        self.pixel(x, y) == (color.0, color.1, color.2)
    }

    /// The bounding box `(left, top, right, bottom)` (inclusive) of the pixels of `color` in
    /// columns `columns`.
    fn bounds_of(
        &self,
        color: RGBColor,
        columns: std::ops::Range<usize>,
    ) -> Option<(usize, usize, usize, usize)> {
        let mut found = None;
        for y in 0..self.height {
            for x in columns.clone() {
                if self.is(x, y, color) {
                    let (l, t, r, b) = found.unwrap_or((x, y, x, y));
                    found = Some((l.min(x), t.min(y), r.max(x), b.max(y)));
                }
            }
        }
        found
    }

    /// The bounding box of the rows and columns (in `columns`) that hold at least 100 pixels
    /// of `color`: a filled region, not the odd pixel of anti-aliased text.
    fn region_of(
        &self,
        color: RGBColor,
        columns: std::ops::Range<usize>,
    ) -> (usize, usize, usize, usize) {
        let count_row = |y: usize| columns.clone().filter(|&x| self.is(x, y, color)).count();
        let count_column = |x: usize| (0..self.height).filter(|&y| self.is(x, y, color)).count();
        let rows: Vec<usize> = (0..self.height).filter(|&y| count_row(y) >= 100).collect();
        let full: Vec<usize> = columns
            .clone()
            .filter(|&x| count_column(x) >= 100)
            .collect();
        assert!(
            !rows.is_empty() && !full.is_empty(),
            "no region of {color:?}"
        );
        (full[0], rows[0], full[full.len() - 1], rows[rows.len() - 1])
    }
}

/// An ink mask, cropped to its bounding box: `rows[y][x]`.
#[derive(Debug, Clone, PartialEq)]
struct Mask {
    rows: Vec<Vec<bool>>,
}

impl Mask {
    /// The ink of `picture` in `columns` × `lines`, cropped to its bounding box.
    fn crop(
        picture: &Picture,
        columns: std::ops::Range<usize>,
        lines: std::ops::Range<usize>,
    ) -> Mask {
        let inked: Vec<(usize, usize)> = lines
            .flat_map(|y| columns.clone().map(move |x| (x, y)))
            .filter(|&(x, y)| picture.ink(x, y))
            .collect();
        assert!(!inked.is_empty(), "no ink in the region");
        let left = inked.iter().map(|p| p.0).min().unwrap();
        let right = inked.iter().map(|p| p.0).max().unwrap();
        let top = inked.iter().map(|p| p.1).min().unwrap();
        let bottom = inked.iter().map(|p| p.1).max().unwrap();
        let mut rows = vec![vec![false; right - left + 1]; bottom - top + 1];
        for (x, y) in inked {
            rows[y - top][x - left] = true;
        }
        Mask { rows }
    }

    /// Turned a quarter turn anticlockwise: the text's start goes to the bottom.
    fn turned_anticlockwise(&self) -> Mask {
        let (height, width) = (self.rows.len(), self.rows[0].len());
        let rows = (0..width)
            .map(|y| (0..height).map(|x| self.rows[x][width - 1 - y]).collect())
            .collect();
        Mask { rows }
    }

    /// Turned half a turn (upside down).
    fn turned_over(&self) -> Mask {
        let rows = self
            .rows
            .iter()
            .rev()
            .map(|row| row.iter().rev().copied().collect())
            .collect();
        Mask { rows }
    }

    /// Intersection over union of the ink, both masks aligned at their top left corners.
    fn overlap(&self, other: &Mask) -> f64 {
        let height = self.rows.len().max(other.rows.len());
        let width = self.rows[0].len().max(other.rows[0].len());
        let at = |m: &Mask, x: usize, y: usize| m.rows.get(y).and_then(|r| r.get(x)) == Some(&true);
        let (mut both, mut either) = (0usize, 0usize);
        for y in 0..height {
            for x in 0..width {
                let (a, b) = (at(self, x, y), at(other, x, y));
                both += usize::from(a && b);
                either += usize::from(a || b);
            }
        }
        both as f64 / either.max(1) as f64
    }
}

/// `text` drawn upright in the axis-label font by plotters' ordinary text routine.
struct Upright<'a>(&'a str);

impl Figure for Upright<'_> {
    fn size(&self) -> (u32, u32) {
        (300, 60)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> crate::Result<()> {
        root.fill(&WHITE).map_err(crate::error::drawing)?;
        root.draw(&Text::new(self.0.to_string(), (20, 15), font(DESC_SIZE)))
            .map_err(crate::error::drawing)
    }
}

/// The ink of the colour bar's label: the rightmost group of inked columns of the figure
/// (right of the tick labels, below the title).
fn colorbar_label(picture: &Picture) -> Mask {
    let inked = |x: usize| (45..picture.height).any(|y| picture.ink(x, y));
    let right = (0..picture.width).rev().find(|&x| inked(x)).unwrap();
    let mut left = right;
    while left > 0 && inked(left - 1) {
        left -= 1;
    }
    Mask::crop(picture, left..right + 1, 45..picture.height)
}

#[test]
fn colorbar_label_reads_from_bottom_to_top() {
    for label in ["u", "Q", "V(x)"] {
        let map = HeatMap {
            colorbar_label: label.into(),
            ..heat_map()
        };
        let drawn = colorbar_label(&Picture::of(&plan_heat_map(&map).unwrap()));
        let upright = Picture::of(&Upright(label));
        let expected =
            Mask::crop(&upright, 0..upright.width, 0..upright.height).turned_anticlockwise();
        let (right_way, upside_down) = (
            drawn.overlap(&expected),
            drawn.overlap(&expected.turned_over()),
        );
        assert!(
            right_way > 0.9 && upside_down < right_way - 0.1,
            "{label:?}: overlap with the label read upward {right_way:.2}, read downward \
             {upside_down:.2}"
        );
    }
}

/// A 4 × 5 maze: walls (missing values) around, values rising to the right, the start top
/// left and the goal bottom right.
fn maze() -> HeatMap {
    let (rows, columns) = (4, 5);
    let values = (0..rows)
        .map(|r| {
            (0..columns)
                .map(|c| {
                    let wall = r == 0 || c == 0 || r == rows - 1 || c == columns - 1;
                    if wall { f64::NAN } else { (r * 10 + c) as f64 }
                })
                .collect()
        })
        .collect();
    HeatMap {
        title: "maze".into(),
        x_label: "column".into(),
        y_label: "row".into(),
        x: (0..columns).map(|c| c as f64).collect(),
        y: (0..rows).map(|r| r as f64).collect(),
        values,
        colorbar_label: "V".into(),
        y_downward: true,
        marks: Vec::new(),
    }
}

/// The colour-map end colours' cells (bounding boxes in the map, left of the colour bar).
const LOWEST: RGBColor = RGBColor(68, 1, 84);
const HIGHEST: RGBColor = RGBColor(253, 231, 37);

#[test]
fn a_downward_map_draws_its_first_row_at_the_top() {
    let mut map = maze();
    // Row 1 holds the lowest values (11, 12, 13), row 2 the highest (21, 22, 23).
    let map_columns = 0..700;
    let picture = Picture::of(&plan_heat_map(&map).unwrap());
    let lowest = picture.bounds_of(LOWEST, map_columns.clone()).unwrap();
    let highest = picture.bounds_of(HIGHEST, map_columns.clone()).unwrap();
    assert!(
        lowest.3 < highest.1,
        "row 1 {lowest:?} above row 2 {highest:?}"
    );
    // The border of walls is wall-coloured on all four sides, outside the cells.
    let (left, top, right, bottom) = picture.region_of(MISSING_COLOR, map_columns.clone());
    for x in left..=right {
        assert!(picture.is(x, top, MISSING_COLOR) && picture.is(x, bottom, MISSING_COLOR));
    }
    for y in top..=bottom {
        assert!(picture.is(left, y, MISSING_COLOR) && picture.is(right, y, MISSING_COLOR));
    }
    map.y_downward = false;
    let picture = Picture::of(&plan_heat_map(&map).unwrap());
    let lowest = picture.bounds_of(LOWEST, map_columns.clone()).unwrap();
    let highest = picture.bounds_of(HIGHEST, map_columns).unwrap();
    assert!(
        highest.3 < lowest.1,
        "upward: row 2 {highest:?} above row 1 {lowest:?}"
    );
}

#[test]
fn marks_are_drawn_in_their_cells_in_a_contrasting_colour() {
    let mut map = maze();
    let map_columns = 0..700;
    let count = |picture: &Picture, (l, t, r, b): (usize, usize, usize, usize), color| {
        (t..=b)
            .flat_map(|y| (l..=r).map(move |x| (x, y)))
            .filter(|&(x, y)| picture.is(x, y, color))
            .count()
    };
    let plain = Picture::of(&plan_heat_map(&map).unwrap());
    let dark_cell = plain.bounds_of(LOWEST, map_columns.clone()).unwrap();
    let light_cell = plain.bounds_of(HIGHEST, map_columns.clone()).unwrap();
    assert_eq!(count(&plain, dark_cell, WHITE), 0);
    assert_eq!(count(&plain, light_cell, BLACK), 0);
    // Row 1, column 1 is the darkest cell, row 2, column 3 the lightest.
    map.marks = vec![
        CellMark {
            row: 1,
            column: 1,
            text: "S".into(),
        },
        CellMark {
            row: 2,
            column: 3,
            text: "→".into(),
        },
    ];
    let marked = Picture::of(&plan_heat_map(&map).unwrap());
    assert!(
        count(&marked, dark_cell, WHITE) > 30,
        "no white S on the dark cell"
    );
    assert!(
        count(&marked, light_cell, BLACK) > 30,
        "no black arrow on the light cell"
    );
    map.marks[0].row = 4;
    let message = plan_heat_map(&map).err().unwrap().to_string();
    assert!(
        message.contains("row 4") && message.contains("4 × 5"),
        "{message}"
    );
}

/// The longest vertical stretch of `color` in any column, in pixels.
fn longest_vertical_run(picture: &Picture, color: RGBColor) -> usize {
    (0..picture.width)
        .map(|x| {
            let (mut longest, mut current) = (0, 0);
            for y in 0..picture.height {
                current = if picture.is(x, y, color) {
                    current + 1
                } else {
                    0
                };
                longest = longest.max(current);
            }
            longest
        })
        .max()
        .unwrap_or(0)
}

#[test]
fn a_wrapped_angle_draws_no_line_across_its_panel() {
    use std::f64::consts::PI;
    let time: Vec<f64> = (0..300).map(|k| f64::from(k) * 0.01).collect();
    // A pendulum that keeps turning: α wrapped to [−π, π) jumps from π to −π every turn.
    let angle = time
        .iter()
        .map(|t| (4.0 * PI * t + PI).rem_euclid(2.0 * PI) - PI)
        .collect();
    let mut series = TimeSeries {
        title: String::new(),
        time,
        time_label: "t (s)".into(),
        panels: vec![("α (rad)".into(), angle)],
        angles: vec![],
    };
    series.angles = crate::angle_panels(&series.panels);
    assert_eq!(series.angles, [0]);
    let line = PALETTE[0];
    let broken = longest_vertical_run(&Picture::of(&plan_time_series(&series).unwrap()), line);
    series.angles.clear();
    let joined = longest_vertical_run(&Picture::of(&plan_time_series(&series).unwrap()), line);
    // The panel's plotting area is about 180 pixels high; the rising line is steep but short
    // in each column.
    assert!(
        joined > 120,
        "the unbroken line should cross the panel ({joined} px)"
    );
    assert!(
        broken < 40,
        "a line crosses the panel at a wrap ({broken} px)"
    );
}

/// The 4-connected groups of pixels of `color`, as their sizes.
fn components(picture: &Picture, color: RGBColor) -> Vec<usize> {
    let mut seen = vec![false; picture.width * picture.height];
    let mut sizes = Vec::new();
    for start in 0..seen.len() {
        let (x, y) = (start % picture.width, start / picture.width);
        if seen[start] || !picture.is(x, y, color) {
            continue;
        }
        let (mut stack, mut size) = (vec![start], 0);
        seen[start] = true;
        while let Some(i) = stack.pop() {
            size += 1;
            let (x, y) = (i % picture.width, i / picture.width);
            let neighbours = [
                (x > 0).then(|| i - 1),
                (x + 1 < picture.width).then(|| i + 1),
                (y > 0).then(|| i - picture.width),
                (y + 1 < picture.height).then(|| i + picture.width),
            ];
            for j in neighbours.into_iter().flatten() {
                let (jx, jy) = (j % picture.width, j / picture.width);
                if !seen[j] && picture.is(jx, jy, color) {
                    seen[j] = true;
                    stack.push(j);
                }
            }
        }
        sizes.push(size);
    }
    sizes
}

/// Four discrete settings (a sweep over λ) with their intervals.
fn sweep_chart(style: SeriesStyle) -> LineChart {
    let mean = vec![3.1, 2.5, 2.0, 1.6];
    LineChart {
        title: "sweep".into(),
        x_label: "λ".into(),
        y_label: "error".into(),
        series: vec![Series {
            label: String::new(),
            x: vec![0.0, 0.3, 0.6, 0.9],
            band: Some((
                mean.iter().map(|m| m - 0.2).collect(),
                mean.iter().map(|m| m + 0.2).collect(),
            )),
            mean,
            style,
        }],
        log_y: false,
    }
}

#[test]
fn discrete_points_are_markers_with_error_bars_and_no_line() {
    let color = PALETTE[0];
    let markers = components(
        &Picture::of(&plan_line_chart(&sweep_chart(SeriesStyle::Markers)).unwrap()),
        color,
    );
    assert_eq!(markers.len(), 4, "one marker per point: {markers:?}");
    assert!(markers.iter().all(|&size| size > 80), "{markers:?}");
    let line = components(
        &Picture::of(&plan_line_chart(&sweep_chart(SeriesStyle::Line)).unwrap()),
        color,
    );
    assert_eq!(line.len(), 1, "a line joins the points: {line:?}");
}

#[test]
fn a_dashed_reference_line_has_gaps() {
    let x: Vec<f64> = (0..50).map(f64::from).collect();
    let mut chart = LineChart {
        title: String::new(),
        x_label: "trial".into(),
        y_label: "return".into(),
        series: vec![
            crate::test_support::series("learner", 0.0, false),
            Series {
                label: "reference".into(),
                mean: vec![0.5; x.len()],
                x,
                band: None,
                style: SeriesStyle::Dashed,
            },
        ],
        log_y: false,
    };
    let reference = PALETTE[1];
    let dashes = components(&Picture::of(&plan_line_chart(&chart).unwrap()), reference);
    // The dashes of a line over about 770 pixels, and the legend's two.
    assert!(dashes.len() > 30, "{} dashes", dashes.len());
    chart.series[1].style = SeriesStyle::Line;
    let solid = components(&Picture::of(&plan_line_chart(&chart).unwrap()), reference);
    assert!(solid.len() <= 3, "{} pieces of a solid line", solid.len());
}
