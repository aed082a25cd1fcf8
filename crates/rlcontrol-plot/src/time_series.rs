//! Stacked time series: one panel per signal, sharing the time axis under the bottom panel.

use std::ops::Range;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::TimeSeries;
use crate::axes::{Bounds, pad_linear, tick, tight_range};
use crate::error::{Result, drawing, invalid, one_line};
use crate::lines::{draw_runs, runs};
use crate::output::Figure;
use crate::style::{
    DESC_SIZE, MAX_PANELS, PALETTE, PANEL_HEIGHT, TICK_SIZE, TIME_AXIS_HEIGHT, TIME_SERIES_WIDTH,
    TITLE_HEIGHT, TITLE_SIZE, font,
};

/// One panel reduced to what is drawn.
struct PanelPlan {
    label: String,
    runs: Vec<Vec<(f64, f64)>>,
    y_range: Range<f64>,
}

/// Validated time series: the panels' runs and ranges and the shared time range.
pub(crate) struct TimePlan<'a> {
    series: &'a TimeSeries,
    panels: Vec<PanelPlan>,
    time_range: Range<f64>,
}

/// Checks `series` (lengths, panel count, something finite in every panel) and works out
/// what to draw.
pub(crate) fn plan_time_series(series: &TimeSeries) -> Result<TimePlan<'_>> {
    if series.panels.is_empty() {
        invalid!("time series {:?} has no panels", series.title);
    }
    if series.panels.len() > MAX_PANELS {
        invalid!(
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
    if let Some(&k) = series.angles.iter().find(|&&k| k >= series.panels.len()) {
        invalid!(
            "time series {:?}: angle panel {k} of {} panels",
            series.title,
            series.panels.len()
        );
    }
    let mut panels = Vec::with_capacity(series.panels.len());
    for (index, (label, values)) in series.panels.iter().enumerate() {
        if values.len() != n {
            invalid!(
                "panel {label:?} has {} values but time has {n}",
                values.len()
            );
        }
        let mut runs = runs((0..n).map(|i| {
            let (t, v) = (series.time[i], values[i]);
            (t.is_finite() && v.is_finite()).then_some((t, v))
        }));
        if series.angles.contains(&index) {
            runs = split_at_wraps(runs);
        }
        let mut bounds = Bounds::EMPTY;
        runs.iter().flatten().for_each(|&(_, v)| bounds.add(v));
        if bounds.is_empty() {
            invalid!("panel {label:?}: no finite values to plot");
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

/// Runs split where consecutive values jump by more than π: where a wrapped angle passes
/// from one end of its turn to the other (a line there would cross the whole panel).
fn split_at_wraps(runs: Vec<Vec<(f64, f64)>>) -> Vec<Vec<(f64, f64)>> {
    let mut split = Vec::with_capacity(runs.len());
    for run in runs {
        let mut current: Vec<(f64, f64)> = Vec::with_capacity(run.len());
        for point in run {
            if let Some(&(_, last)) = current.last() {
                if (point.1 - last).abs() > std::f64::consts::PI {
                    split.push(std::mem::take(&mut current));
                }
            }
            current.push(point);
        }
        split.push(current);
    }
    split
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::render_rgb;
    use crate::test_support::*;
    use crate::write_time_series;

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
}
