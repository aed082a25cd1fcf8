//! The figures and tables of the literature, regenerated: plain numbers and text that a report
//! writer draws (`rlcontrol-report`'s page draws them with `rlcontrol-plot`), each with the
//! caption of what the notes state about it.
//!
//! A section computes its figures only when asked ([`Report::wants_figures`]), since some
//! need work the checks do not (a heat map evaluates a Q-function on a grid).
//!
//! [`Report::wants_figures`]: super::Report::wants_figures

use serde::Serialize;

use crate::eval::MeanInterval;

/// A regenerated figure or table of the literature.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Figure {
    /// A short identifier, unique within a report, usable as a file name
    /// (`fig-5-1-wrong-actions`).
    pub id: String,
    /// The title (`Fig. 5.1: Q-learning on the cleaning robot`).
    pub title: String,
    /// What the notes state about it, and how the regenerated one compares.
    pub caption: String,
    /// What is drawn.
    pub content: Content,
}

/// What a [`Figure`] shows.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Content {
    /// A table of text cells.
    Table {
        /// The column headings.
        header: Vec<String>,
        /// The rows, one cell per column.
        rows: Vec<Vec<String>>,
    },
    /// Curves against a common kind of x, with optional bands (learning curves).
    Curves {
        /// The x axis label.
        x_label: String,
        /// The y axis label.
        y_label: String,
        /// The curves.
        series: Vec<Curve>,
        /// A logarithmic y axis.
        log_y: bool,
    },
    /// Values on a 2-D grid (a policy `h(α, α̇)`, a Q slice, a fitted function).
    HeatMap {
        /// The x axis label.
        x_label: String,
        /// The y axis label.
        y_label: String,
        /// The column centres (increasing).
        x: Vec<f64>,
        /// The row centres (increasing).
        y: Vec<f64>,
        /// `values[row][column]`.
        values: Vec<Vec<f64>>,
        /// The label of the colour scale.
        colorbar_label: String,
    },
    /// Stacked signals against time (a controlled trajectory: α, α̇, u, r).
    Trajectory {
        /// The time axis label.
        time_label: String,
        /// The time of each sample.
        time: Vec<f64>,
        /// One panel per signal: its label and one value per sample.
        panels: Vec<(String, Vec<f64>)>,
    },
    /// A maze drawn as panels side by side (the notes' pictures of eligibility traces and
    /// experience replay, Figs. 6.1, 6.3 and 6.4, and the navigation example of Fig. 1.2).
    Maze {
        /// Rows of cells (row 0 at the top).
        rows: usize,
        /// Columns of cells.
        columns: usize,
        /// `walls[row][column]`: whether the cell is a wall or an obstacle.
        walls: Vec<Vec<bool>>,
        /// The start cell `(row, column)`.
        start: (usize, usize),
        /// The goal cell `(row, column)`.
        goal: (usize, usize),
        /// The panels, left to right.
        panels: Vec<MazePanel>,
    },
}

/// One panel of [`Content::Maze`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MazePanel {
    /// The label under the panel (`(b) normal update`).
    pub label: String,
    /// Cells drawn grey (Fig. 6.4's gray square).
    pub shaded: Vec<(usize, usize)>,
    /// Paths through cell centres (trajectories).
    pub paths: Vec<MazePath>,
    /// Arrows from a cell towards a neighbour, of a length in `[0, 1]` cells (how much
    /// information the state-action pair has received).
    pub arrows: Vec<MazeArrow>,
}

/// A path of a [`MazePanel`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MazePath {
    /// The cells `(row, column)` in order.
    pub cells: Vec<(usize, usize)>,
    /// Drawn dashed.
    pub dashed: bool,
    /// Drawn thick.
    pub thick: bool,
}

/// An arrow of a [`MazePanel`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MazeArrow {
    /// The cell it starts in.
    pub from: (usize, usize),
    /// The cell it points to.
    pub to: (usize, usize),
    /// Its length as a fraction of a cell, in `[0, 1]`.
    pub length: f64,
}

/// One curve of [`Content::Curves`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Curve {
    /// The legend entry.
    pub label: String,
    /// The x coordinates.
    pub x: Vec<f64>,
    /// The value (a mean over runs) at each x.
    pub mean: Vec<f64>,
    /// The lower and upper bounds of a band (a 95% confidence interval) at each x.
    pub band: Option<(Vec<f64>, Vec<f64>)>,
}

impl Curve {
    /// A learning curve over trials `1 … n` with its 95% band.
    pub fn learning(label: impl Into<String>, curve: &[MeanInterval]) -> Self {
        Curve {
            label: label.into(),
            x: (1..=curve.len()).map(|t| t as f64).collect(),
            mean: curve.iter().map(|m| m.mean).collect(),
            band: Some((
                curve.iter().map(|m| m.lower).collect(),
                curve.iter().map(|m| m.upper).collect(),
            )),
        }
    }

    /// A horizontal line at `value` over `x` (a reference), without a band.
    pub fn level(label: impl Into<String>, x: &[f64], value: f64) -> Self {
        Curve {
            label: label.into(),
            x: x.to_vec(),
            mean: vec![value; x.len()],
            band: None,
        }
    }
}

impl Figure {
    /// A table.
    pub fn table(
        id: impl Into<String>,
        title: impl Into<String>,
        caption: impl Into<String>,
        header: &[&str],
        rows: Vec<Vec<String>>,
    ) -> Self {
        Figure {
            id: id.into(),
            title: title.into(),
            caption: caption.into(),
            content: Content::Table {
                header: header.iter().map(|h| h.to_string()).collect(),
                rows,
            },
        }
    }

    /// Curves against trials (`x_label` "trial").
    pub fn curves(
        id: impl Into<String>,
        title: impl Into<String>,
        caption: impl Into<String>,
        y_label: impl Into<String>,
        series: Vec<Curve>,
    ) -> Self {
        Figure {
            id: id.into(),
            title: title.into(),
            caption: caption.into(),
            content: Content::Curves {
                x_label: "trial".into(),
                y_label: y_label.into(),
                series,
                log_y: false,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn learning_curves_count_trials_from_one() {
        let at = |mean, lower, upper| MeanInterval {
            mean,
            lower,
            upper,
            std_dev: 0.0,
            n: 30,
        };
        let curve = [at(2.0, 1.0, 3.0), at(0.0, 0.0, 0.0)];
        let c = Curve::learning("Q-learning", &curve);
        assert_eq!(c.x, [1.0, 2.0]);
        assert_eq!(c.mean, [2.0, 0.0]);
        assert_eq!(c.band, Some((vec![1.0, 0.0], vec![3.0, 0.0])));
        let level = Curve::level("reference", &c.x, -5.0);
        assert_eq!((level.mean, level.band), (vec![-5.0, -5.0], None));
    }
}
