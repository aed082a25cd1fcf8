//! Maze pictures: panels side by side, each the same maze (walls, start `S`, goal `G`) with
//! shaded cells, paths through cell centres (solid or dashed, thin or thick) and arrows from a
//! cell towards a neighbour whose length is a fraction of a cell (how much information a state
//! has received, as in the lecture notes' illustrations of traces and replay).

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::error::{Result, drawing, invalid, one_line};
use crate::output::Figure;
use crate::style::{DESC_SIZE, PALETTE, TITLE_SIZE, font, start};
use crate::{Maze, MazePanel};

/// The width of one panel and the height of a panel's label, in pixels.
const PANEL_WIDTH: u32 = 300;
/// The narrowest figure (a title fits).
const MIN_WIDTH: u32 = 720;
/// The largest cell, in pixels.
const MAX_CELL: i32 = 48;
const LABEL_HEIGHT: u32 = 56;
const MARGIN: i32 = 12;
/// At most this many panels side by side (the image stays bounded).
const MAX_MAZE_PANELS: usize = 8;
/// At most this many cells per side.
const MAX_CELLS: usize = 64;

const WALL: RGBColor = RGBColor(70, 70, 70);
const SHADE: RGBColor = RGBColor(185, 185, 185);
const GRID: RGBColor = RGBColor(215, 215, 215);

/// A validated maze picture.
pub(crate) struct MazePlan<'a> {
    maze: &'a Maze,
    /// Pixels per cell.
    cell: i32,
    /// The grid's left edge in a panel (centred).
    left: i32,
}

fn inside(maze: &Maze, (row, column): (usize, usize)) -> bool {
    row < maze.rows && column < maze.columns
}

/// Checks the maze (sizes, walls, every cell named inside the maze) and sizes the cells.
pub(crate) fn plan_maze(maze: &Maze) -> Result<MazePlan<'_>> {
    if maze.rows == 0 || maze.columns == 0 || maze.rows > MAX_CELLS || maze.columns > MAX_CELLS {
        invalid!(
            "maze {:?}: {} × {} cells (1 to {MAX_CELLS} per side)",
            maze.title,
            maze.rows,
            maze.columns
        );
    }
    if maze.panels.is_empty() || maze.panels.len() > MAX_MAZE_PANELS {
        invalid!(
            "maze {:?}: {} panels (1 to {MAX_MAZE_PANELS})",
            maze.title,
            maze.panels.len()
        );
    }
    if maze.walls.len() != maze.rows || maze.walls.iter().any(|r| r.len() != maze.columns) {
        invalid!(
            "maze {:?}: the walls are not {} rows of {} cells",
            maze.title,
            maze.rows,
            maze.columns
        );
    }
    for (what, cell) in [("start", maze.start), ("goal", maze.goal)] {
        if !inside(maze, cell) {
            invalid!("maze {:?}: the {what} {cell:?} is outside", maze.title);
        }
    }
    for panel in &maze.panels {
        let cells = panel
            .shaded
            .iter()
            .chain(panel.paths.iter().flat_map(|p| &p.cells))
            .chain(panel.arrows.iter().flat_map(|a| [&a.from, &a.to]));
        if let Some(cell) = cells.copied().find(|&c| !inside(maze, c)) {
            invalid!(
                "maze {:?}, panel {:?}: cell {cell:?} is outside",
                maze.title,
                panel.label
            );
        }
        if let Some(a) = panel
            .arrows
            .iter()
            .find(|a| !(a.length.is_finite() && (0.0..=1.0).contains(&a.length)))
        {
            invalid!(
                "maze {:?}, panel {:?}: arrow length {} is not in [0, 1]",
                maze.title,
                panel.label,
                a.length
            );
        }
    }
    let cell =
        ((PANEL_WIDTH as i32 - 2 * MARGIN) / maze.columns.max(maze.rows) as i32).clamp(4, MAX_CELL);
    let panel_width =
        (PANEL_WIDTH * maze.panels.len() as u32).max(MIN_WIDTH) as i32 / maze.panels.len() as i32;
    let left = ((panel_width - cell * maze.columns as i32) / 2).max(MARGIN);
    Ok(MazePlan { maze, cell, left })
}

impl MazePlan<'_> {
    /// The pixel centre of a cell in a panel.
    fn centre(&self, (row, column): (usize, usize)) -> (i32, i32) {
        (
            self.left + self.cell * column as i32 + self.cell / 2,
            MARGIN + self.cell * row as i32 + self.cell / 2,
        )
    }

    fn draw_panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        panel: &MazePanel,
    ) -> Result<()> {
        let maze = self.maze;
        let c = self.cell;
        for row in 0..maze.rows {
            for column in 0..maze.columns {
                let (x, y) = (self.left + c * column as i32, MARGIN + c * row as i32);
                let fill = if maze.walls[row][column] {
                    WALL
                } else if panel.shaded.contains(&(row, column)) {
                    SHADE
                } else {
                    WHITE
                };
                area.draw(&Rectangle::new([(x, y), (x + c, y + c)], fill.filled()))
                    .map_err(drawing)?;
                area.draw(&Rectangle::new(
                    [(x, y), (x + c, y + c)],
                    GRID.stroke_width(1),
                ))
                .map_err(drawing)?;
            }
        }
        let (w, h) = (c * maze.columns as i32, c * maze.rows as i32);
        area.draw(&Rectangle::new(
            [(self.left, MARGIN), (self.left + w, MARGIN + h)],
            BLACK.stroke_width(2),
        ))
        .map_err(drawing)?;
        for (i, path) in panel.paths.iter().enumerate() {
            let color = PALETTE[i % PALETTE.len()];
            let style = color.stroke_width(if path.thick { 4 } else { 2 });
            let points: Vec<(i32, i32)> = path.cells.iter().map(|&p| self.centre(p)).collect();
            if path.dashed {
                for pair in points.windows(2) {
                    for piece in dashes(pair[0], pair[1], (c / 6).max(3)) {
                        area.draw(&PathElement::new(piece, style))
                            .map_err(drawing)?;
                    }
                }
            } else {
                area.draw(&PathElement::new(points, style))
                    .map_err(drawing)?;
            }
        }
        for arrow in &panel.arrows {
            let (x0, y0) = self.centre(arrow.from);
            let (x1, y1) = self.centre(arrow.to);
            let (dx, dy) = (f64::from(x1 - x0), f64::from(y1 - y0));
            let norm = (dx * dx + dy * dy).sqrt();
            if norm == 0.0 || arrow.length == 0.0 {
                continue;
            }
            let scale = arrow.length * f64::from(c) * 0.95 / norm;
            let tip = (x0 + (dx * scale) as i32, y0 + (dy * scale) as i32);
            let style = BLACK.stroke_width(3);
            area.draw(&PathElement::new(vec![(x0, y0), tip], style))
                .map_err(drawing)?;
            let head = f64::from(c) * 0.18;
            let (ux, uy) = (dx / norm, dy / norm);
            for side in [-1.0, 1.0] {
                let back = (
                    tip.0 - (head * (ux - side * 0.6 * uy)) as i32,
                    tip.1 - (head * (uy + side * 0.6 * ux)) as i32,
                );
                area.draw(&PathElement::new(vec![tip, back], style))
                    .map_err(drawing)?;
            }
        }
        let centred =
            font(((c * 2) / 5).clamp(10, 28) as u32).pos(Pos::new(HPos::Center, VPos::Center));
        for (text, cell) in [("S", maze.start), ("G", maze.goal)] {
            {
                let (x, y) = self.centre(cell);
                let r = c / 4;
                area.draw(&Rectangle::new(
                    [(x - r, y - r), (x + r, y + r)],
                    WHITE.filled(),
                ))
                .map_err(drawing)?;
                area.draw(&Text::new(text, (x, y), centred.clone()))
            }
            .map_err(drawing)?;
        }
        let label = font(DESC_SIZE).pos(Pos::new(HPos::Center, VPos::Top));
        let width = area.dim_in_pixel().0 as i32;
        area.draw(&Text::new(
            one_line(&panel.label),
            (width / 2, MARGIN + h + 8),
            label,
        ))
        .map_err(drawing)?;
        Ok(())
    }
}

/// The dashes of the segment from `a` to `b`: pieces of `length` pixels with gaps as long.
fn dashes(a: (i32, i32), b: (i32, i32), length: i32) -> Vec<Vec<(i32, i32)>> {
    let (dx, dy) = (f64::from(b.0 - a.0), f64::from(b.1 - a.1));
    let total = (dx * dx + dy * dy).sqrt();
    let step = f64::from(length.max(1));
    let mut pieces = Vec::new();
    let mut s = 0.0;
    while s < total {
        let e = (s + step).min(total);
        let at = |t: f64| {
            (
                a.0 + (dx * t / total).round() as i32,
                a.1 + (dy * t / total).round() as i32,
            )
        };
        pieces.push(vec![at(s), at(e)]);
        s += 2.0 * step;
    }
    pieces
}

impl Figure for MazePlan<'_> {
    fn size(&self) -> (u32, u32) {
        let rows = self.maze.rows as u32;
        let height = 2 * MARGIN as u32 + self.cell as u32 * rows + LABEL_HEIGHT + TITLE_SIZE + 16;
        let width = (PANEL_WIDTH * self.maze.panels.len() as u32).max(MIN_WIDTH);
        (width, height)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        let area = start(root, &self.maze.title)?;
        let panels = area.split_evenly((1, self.maze.panels.len()));
        for (panel_area, panel) in panels.iter().zip(&self.maze.panels) {
            self.draw_panel(panel_area, panel)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{MazeArrow, MazePath, maze_svg};

    fn maze() -> Maze {
        Maze {
            title: "a maze".into(),
            rows: 2,
            columns: 3,
            walls: vec![vec![false, true, false], vec![false; 3]],
            start: (1, 0),
            goal: (0, 2),
            panels: vec![MazePanel {
                label: "(a) trajectory".into(),
                shaded: vec![(1, 1)],
                paths: vec![MazePath {
                    cells: vec![(1, 0), (1, 1), (1, 2), (0, 2)],
                    dashed: true,
                    thick: false,
                }],
                arrows: vec![MazeArrow {
                    from: (1, 2),
                    to: (0, 2),
                    length: 0.5,
                }],
            }],
        }
    }

    #[test]
    fn a_maze_is_drawn_with_its_labels() {
        let svg = maze_svg(&maze()).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("(a) trajectory"));
        let texts = svg.matches("<text").count();
        assert!(texts >= 4, "S, G, the title and the label: {svg}");
    }

    #[test]
    fn cells_outside_and_bad_lengths_are_errors() {
        let mut m = maze();
        m.panels[0].paths[0].cells.push((2, 0));
        assert!(maze_svg(&m).unwrap_err().to_string().contains("outside"));
        let mut m = maze();
        m.panels[0].arrows[0].length = 1.5;
        assert!(maze_svg(&m).unwrap_err().to_string().contains("[0, 1]"));
        let mut m = maze();
        m.walls.pop();
        assert!(maze_svg(&m).is_err());
        assert_eq!(dashes((0, 0), (10, 0), 3).len(), 2);
    }
}
