//! The value plot of a maze: V on the map's cells, rows counted from the top as the text
//! output counts them, walls grey (the whole map, its outer walls included), the start and the
//! goals marked and the greedy action of every other cell as an arrow.

use rlcontrol::mdp::{ActionLabel, FiniteMdp};
use rlcontrol_plot::{CellMark, HeatMap};

use crate::target::FiniteTarget;

/// Grid coordinates `(row, column)` of every state when all state names have that form.
fn grid_cells(mdp: &FiniteMdp) -> Option<Vec<(usize, usize)>> {
    let names = mdp.state_names()?;
    names
        .iter()
        .map(|name| {
            let inner = name.strip_prefix('(')?.strip_suffix(')')?;
            let (row, column) = inner.split_once(',')?;
            Some((row.trim().parse().ok()?, column.trim().parse().ok()?))
        })
        .collect()
}

/// The arrow of a move named `up`, `down`, `right` or `left`.
fn arrow(label: &ActionLabel) -> Option<&'static str> {
    match label {
        ActionLabel::Name(name) => match name.as_str() {
            "up" => Some("↑"),
            "down" => Some("↓"),
            "right" => Some("→"),
            "left" => Some("←"),
            _ => None,
        },
        ActionLabel::Value(_) => None,
    }
}

/// The greedy action of every state by one step of look-ahead on `values` (the first of
/// actions within rounding of the best, as the text's h(x) takes the first maximum).
fn greedy_actions(mdp: &FiniteMdp, values: &[f64]) -> Vec<usize> {
    (0..mdp.num_states())
        .map(|x| {
            let q: Vec<f64> = (0..mdp.num_actions())
                .map(|a| {
                    let row = mdp.row(x, a);
                    let next: f64 = row
                        .next
                        .iter()
                        .zip(row.probability)
                        .map(|(&y, p)| p * values[y as usize])
                        .sum();
                    mdp.expected_reward(x, a) + mdp.gamma() * next
                })
                .collect();
            let best = q.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let tolerance = 1e-9 * best.abs().max(1.0);
            q.iter().position(|&v| v >= best - tolerance).unwrap_or(0)
        })
        .collect()
}

/// V of a maze on its map, or `None` when the states are not named `(row,column)`. The map's
/// size is the gridworld's own when `target` names one (its outer walls hold no state), else
/// the states' extent.
pub(super) fn maze_map(target: &FiniteTarget, values: &[f64]) -> Option<HeatMap> {
    let mdp = &target.mdp;
    let cells = grid_cells(mdp)?;
    let world = if target.built_in {
        rlcontrol::systems::gridworld_map(&target.name)
            .ok()
            .flatten()
    } else {
        None
    };
    let extent = |pick: fn(&(usize, usize)) -> usize| cells.iter().map(pick).max().unwrap_or(0) + 1;
    let (rows, columns) = match &world {
        Some(world) => (world.height(), world.width()),
        None => (extent(|c| c.0), extent(|c| c.1)),
    };
    let mut grid = vec![vec![f64::NAN; columns]; rows];
    for (&(r, c), &v) in cells.iter().zip(values) {
        grid[r][c] = v;
    }
    let greedy = greedy_actions(mdp, values);
    let arrows: Option<Vec<&str>> = mdp
        .action_labels()
        .map(|labels| labels.iter().map(arrow).collect())
        .unwrap_or(None);
    let start: &[usize] = mdp.initial_states();
    let marks = cells
        .iter()
        .enumerate()
        .filter_map(|(x, &(row, column))| {
            let text = if mdp.terminal_states()[x] {
                "G"
            } else if start.len() == 1 && start[0] == x {
                "S"
            } else {
                arrows.as_ref()?[greedy[x]]
            };
            Some(CellMark {
                row,
                column,
                text: text.into(),
            })
        })
        .collect();
    let legend = if arrows.is_some() {
        "column (grey: wall, S: start, G: goal, arrows: greedy action)"
    } else {
        "column (grey: no state, S: start, G: goal)"
    };
    Some(HeatMap {
        title: format!("V of {}", target.name),
        x_label: legend.into(),
        y_label: "row".into(),
        x: (0..columns).map(|c| c as f64).collect(),
        y: (0..rows).map(|r| r as f64).collect(),
        values: grid,
        colorbar_label: "V(x)".into(),
        y_downward: true,
        marks,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::target::finite_target;

    fn four_rooms() -> FiniteTarget {
        let map = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../examples/maps/four_rooms.txt"
        );
        finite_target(&format!("gridworld:map={map}"), None, "solve").unwrap()
    }

    #[test]
    fn the_four_rooms_map_has_its_outer_walls_and_counts_rows_from_the_top() {
        let target = four_rooms();
        let values: Vec<f64> = (0..target.mdp.num_states()).map(|x| x as f64).collect();
        let map = maze_map(&target, &values).unwrap();
        // The map file is 12 rows of 13 cells, walls all around.
        assert_eq!((map.y.len(), map.x.len()), (12, 13));
        assert!(map.y_downward);
        let (last_row, last_column) = (map.y.len() - 1, map.x.len() - 1);
        for (r, row) in map.values.iter().enumerate() {
            for (c, &v) in row.iter().enumerate() {
                let border = r == 0 || c == 0 || r == last_row || c == last_column;
                if border {
                    assert!(v.is_nan(), "border cell ({r},{c}) is not a wall");
                }
            }
        }
        // State (1,1), the first, sits in row 1 from the top.
        assert_eq!(map.values[1][1], 0.0);
        let mark = |text: &str| {
            map.marks
                .iter()
                .filter(|m| m.text == text)
                .map(|m| (m.row, m.column))
                .collect::<Vec<_>>()
        };
        assert_eq!(mark("S"), [(1, 1)]);
        assert_eq!(mark("G"), [(10, 11)]);
        let arrows = map
            .marks
            .iter()
            .filter(|m| ["↑", "↓", "→", "←"].contains(&m.text.as_str()))
            .count();
        assert_eq!(arrows, target.mdp.num_states() - 2);
    }

    #[test]
    fn arrows_follow_the_optimal_values() {
        let target = four_rooms();
        let solver = rlcontrol::dp::QIteration::default();
        let q = rlcontrol::Solver::solve(&solver, &target.mdp).unwrap();
        let values: Vec<f64> = (0..target.mdp.num_states()).map(|x| q.q.max(x)).collect();
        let map = maze_map(&target, &values).unwrap();
        let at = |row, column| {
            map.marks
                .iter()
                .find(|m| (m.row, m.column) == (row, column))
                .map(|m| m.text.as_str())
        };
        // Beside the goal (10,11): from (9,11) down, from (10,10) right.
        assert_eq!(at(9, 11), Some("↓"));
        assert_eq!(at(10, 10), Some("→"));
    }
}
