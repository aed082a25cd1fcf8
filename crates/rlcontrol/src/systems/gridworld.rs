//! A gridworld maze read from a text map.
//!
//! The map has one character per cell: `S` the start cell, `G` a goal cell, `#` a wall, `.` a
//! free cell; every line is one row of equal length (blank lines and lines starting with `;`
//! are ignored). The robot moves `up`, `down`, `right`, `left` (this action order); a move into
//! a wall or off the map leaves it in place. Reaching a goal earns `goal_reward` (1 by default)
//! and ends the episode: goals are terminal. States are the non-wall cells in row-major order.

use std::path::Path;

use crate::error::{Error, Result};
use crate::mdp::{ActionLabel, FiniteMdp, TransitionTable};
use crate::memory::{self, Size};

/// The Dyna maze of Sutton and Barto (9 × 6): the default map.
pub const DYNA_MAZE: &str = "\
.......#G
..#....#.
S.#....#.
..#......
.....#...
.........
";

/// Default discount factor of the gridworld.
pub const GRIDWORLD_GAMMA: f64 = 0.95;

/// A parsed map.
#[derive(Debug, Clone, PartialEq)]
pub struct Gridworld {
    width: usize,
    height: usize,
    /// `true` for walls, row-major.
    walls: Vec<bool>,
    start: (usize, usize),
    goals: Vec<(usize, usize)>,
}

/// Bytes a cell takes besides its state's share of the model: the wall flag, the state index,
/// the goal flag and the state name `(row,column)`.
const BYTES_PER_CELL: usize = 1 + 8 + 1 + 48;

/// Row and column offsets of `up`, `down`, `right`, `left`.
const MOVES: [(i64, i64); 4] = [(-1, 0), (1, 0), (0, 1), (0, -1)];

impl Gridworld {
    /// Parses a map; errors name the line and column of the problem.
    ///
    /// ```
    /// let world = rlcontrol::systems::Gridworld::parse("S.#\n..G\n").unwrap();
    /// let mdp = world.to_mdp(1.0, 0.9).unwrap();
    /// assert_eq!(mdp.num_states(), 5);
    /// assert_eq!(mdp.num_actions(), 4);
    /// ```
    pub fn parse(text: &str) -> Result<Self> {
        // A byte-order mark (what some editors write first) is not a cell.
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut walls = Vec::new();
        let mut start = None;
        let mut goals = Vec::new();
        let mut width = None;
        let mut height = 0;
        for (line_index, line) in text.lines().enumerate() {
            let line = line.trim_end();
            if line.is_empty() || line.starts_with(';') {
                continue;
            }
            let cells: Vec<char> = line.chars().collect();
            match width {
                None => width = Some(cells.len()),
                Some(w) if w != cells.len() => {
                    return Err(Error::Format(format!(
                        "line {}: {} cells, but the first row has {w}",
                        line_index + 1,
                        cells.len()
                    )));
                }
                Some(_) => {}
            }
            for (column, c) in cells.iter().enumerate() {
                match c {
                    '#' => walls.push(true),
                    '.' => walls.push(false),
                    'S' => {
                        if start.is_some() {
                            return Err(Error::Format(format!(
                                "line {}, column {}: a second start cell 'S'",
                                line_index + 1,
                                column + 1
                            )));
                        }
                        start = Some((height, column));
                        walls.push(false);
                    }
                    'G' => {
                        goals.push((height, column));
                        walls.push(false);
                    }
                    other => {
                        return Err(Error::Format(format!(
                            "line {}, column {}: unknown cell '{other}' (expected S, G, # or .)",
                            line_index + 1,
                            column + 1
                        )));
                    }
                }
            }
            height += 1;
        }
        let width = width.ok_or_else(|| Error::Format("the map is empty".into()))?;
        let start = start.ok_or_else(|| Error::Format("the map has no start cell 'S'".into()))?;
        if goals.is_empty() {
            return Err(Error::Format("the map has no goal cell 'G'".into()));
        }
        Ok(Gridworld {
            width,
            height,
            walls,
            start,
            goals,
        })
    }

    /// Reads and parses a map file. A file larger than the largest maze that fits in memory
    /// is refused before it is read whole, and so is one that is not text.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let limit = memory::available() / (BYTES_PER_CELL as u64);
        let text =
            memory::read_bounded_text(path, limit, "more cells than a maze in memory can hold")?;
        Self::parse(&text).map_err(|e| e.in_file(path))
    }

    /// An open `size × size` room: start in the top-left corner, goal in the bottom-right.
    pub fn open_room(size: usize) -> Result<Self> {
        if size < 2 {
            return Err(Error::setting("size", size, "at least 2"));
        }
        let cells = size.saturating_mul(size);
        ensure_maze_fits("size", size, cells, cells)?;
        Ok(Gridworld {
            width: size,
            height: size,
            walls: vec![false; size * size],
            start: (0, 0),
            goals: vec![(size - 1, size - 1)],
        })
    }

    /// Width (columns) of the map.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height (rows) of the map.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The finite MDP of the maze with reward `goal_reward` on reaching a goal.
    pub fn to_mdp(&self, goal_reward: f64, gamma: f64) -> Result<FiniteMdp> {
        if !goal_reward.is_finite() {
            return Err(Error::setting("reward", goal_reward, "a finite number"));
        }
        let free = self.walls.iter().filter(|&&wall| !wall).count();
        let size = format!("{} × {}", self.height, self.width);
        ensure_maze_fits("map", size, self.walls.len(), free)?;
        // Index of each free cell, row-major.
        let mut index = vec![usize::MAX; self.walls.len()];
        let mut names = Vec::with_capacity(free);
        for (cell, wall) in self.walls.iter().enumerate() {
            if !wall {
                index[cell] = names.len();
                names.push(format!("({},{})", cell / self.width, cell % self.width));
            }
        }
        let cell = |(row, column): (usize, usize)| index[row * self.width + column];
        let goal: Vec<bool> = {
            let mut g = vec![false; names.len()];
            for &p in &self.goals {
                g[cell(p)] = true;
            }
            g
        };
        // States are the free cells in row-major order, so rows are filled in their order.
        let mut table = TransitionTable::new(names.len(), MOVES.len());
        table.row_start.reserve(free * MOVES.len());
        table.next.reserve(free * MOVES.len());
        table.probability.reserve(free * MOVES.len());
        table.reward.reserve(free * MOVES.len());
        for row in 0..self.height {
            for column in 0..self.width {
                if self.walls[row * self.width + column] {
                    continue;
                }
                let x = cell((row, column));
                for (dr, dc) in MOVES {
                    if goal[x] {
                        table.push_row([(x, 1.0, 0.0)]);
                        continue;
                    }
                    let (r, c) = (row as i64 + dr, column as i64 + dc);
                    let inside =
                        r >= 0 && c >= 0 && (r as usize) < self.height && (c as usize) < self.width;
                    let next = if inside && !self.walls[r as usize * self.width + c as usize] {
                        cell((r as usize, c as usize))
                    } else {
                        x
                    };
                    let reward = if goal[next] { goal_reward } else { 0.0 };
                    table.push_row([(next, 1.0, reward)]);
                }
            }
        }
        let terminal: Vec<usize> = (0..names.len()).filter(|&x| goal[x]).collect();
        let start = cell(self.start);
        FiniteMdp::new(table, gamma)?
            .with_terminal_states(&terminal)?
            .with_initial_states(vec![start])?
            .with_state_names(names)?
            .with_action_labels(
                ["up", "down", "right", "left"]
                    .map(|n| ActionLabel::Name(n.to_string()))
                    .to_vec(),
            )
    }
}

/// Checks that a maze of `cells` cells, `free` of them states, and its MDP fit in memory; the
/// error names `name = value`.
fn ensure_maze_fits(
    name: &str,
    value: impl std::fmt::Display,
    cells: usize,
    free: usize,
) -> Result<()> {
    let moves = MOVES.len();
    let entries = free.saturating_mul(moves);
    TransitionTable::ensure_fits(name, &value, free, moves, entries)?;
    let need =
        TransitionTable::model_size(free, moves, entries).plus(Size::of(cells, BYTES_PER_CELL));
    memory::ensure(name, value, need)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn walls_and_edges_block_moves() {
        let world = Gridworld::parse("S#\n.G\n").unwrap();
        let mdp = world.to_mdp(2.0, 0.9).unwrap();
        // States: (0,0)=0, (1,0)=1, (1,1)=2.
        assert_eq!(mdp.row(0, 2).next, &[0]); // right into the wall
        assert_eq!(mdp.row(0, 0).next, &[0]); // up off the map
        assert_eq!(mdp.row(0, 1).next, &[1]); // down
        assert_eq!(mdp.row(1, 2).next, &[2]); // right into the goal
        assert_eq!(mdp.expected_reward(1, 2), 2.0);
        assert_eq!(mdp.terminal_states(), &[false, false, true]);
        assert_eq!(mdp.initial_states(), &[0]);
    }

    #[test]
    fn the_default_maze_parses() {
        let world = Gridworld::parse(DYNA_MAZE).unwrap();
        assert_eq!((world.width(), world.height()), (9, 6));
        assert_eq!(
            world.to_mdp(1.0, GRIDWORLD_GAMMA).unwrap().num_states(),
            54 - 7
        );
    }

    #[test]
    fn bad_maps_are_rejected_with_a_position() {
        let err = Gridworld::parse("S.\n.x\n").unwrap_err().to_string();
        assert!(err.contains("line 2, column 2"), "{err}");
        assert!(Gridworld::parse("S..\n..\n").is_err());
        assert!(Gridworld::parse("...\n..G\n").is_err());
        assert!(Gridworld::parse("S..\n...\n").is_err());
    }
}
