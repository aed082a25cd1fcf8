//! Chapters 1–2: the navigation example (Fig. 1.2) as a gridworld solved by Q-iteration, the
//! discounted return along its optimal trajectory (Fig. 1.3), Ex. 2.2's trajectory and
//! discounting (Figs. 2.2–2.3) and the stochastic robot's dynamics (Table 2.1).

use super::agrees;
use crate::dp::QIteration;
use crate::error::Result;
use crate::eval::{discounted_return, gamma_for_settling};
use crate::mdp::{FiniteMdp, TransitionTable};
use crate::numeric::compact as number;
use crate::reference::{Content, Curve, Figure, MazePanel, MazePath, Report};
use crate::solver::Solver;
use crate::systems::stochastic_cleaning_robot;

/// The navigation example's surface: `#` the obstacle, `S` the robot, `G` the goal.
const NAVIGATION: [&str; 5] = ["......G", "..##...", "..##...", "..##...", "S......"];
/// The notes' example rewards: 10 on reaching the goal, −1 for a collision with the obstacle.
const GOAL_REWARD: f64 = 10.0;
const COLLISION_REWARD: f64 = -1.0;
/// A discount factor in the notes' range of good ones, `[0.9, 1)` (§2.2).
const NAVIGATION_GAMMA: f64 = 0.9;
/// Row and column steps of `up`, `down`, `right`, `left`.
const STEPS: [(i64, i64); 4] = [(-1, 0), (1, 0), (0, 1), (0, -1)];
const STEP_NAMES: [&str; 4] = ["up", "down", "right", "left"];

/// The navigation example's cells and MDP: states are the free cells in row-major order.
struct Navigation {
    mdp: FiniteMdp,
    cells: Vec<(usize, usize)>,
    walls: Vec<Vec<bool>>,
    start: (usize, usize),
    goal: (usize, usize),
}

fn find(symbol: u8) -> (usize, usize) {
    NAVIGATION
        .iter()
        .enumerate()
        .find_map(|(r, line)| line.bytes().position(|b| b == symbol).map(|c| (r, c)))
        .unwrap_or((0, 0))
}

/// The gridworld of the notes' navigation example: a step moves the robot to the next cell;
/// off the surface or into the obstacle it stays, the collision costs −1; the goal pays 10 and
/// ends the task; every other transition earns 0.
fn navigation() -> Result<Navigation> {
    let walls: Vec<Vec<bool>> = NAVIGATION
        .iter()
        .map(|l| l.bytes().map(|b| b == b'#').collect())
        .collect();
    let (rows, columns) = (walls.len(), walls[0].len());
    let cells: Vec<(usize, usize)> = (0..rows)
        .flat_map(|r| (0..columns).map(move |c| (r, c)))
        .filter(|&(r, c)| !walls[r][c])
        .collect();
    let index = |cell: (usize, usize)| cells.iter().position(|&c| c == cell);
    let (start, goal) = (find(b'S'), find(b'G'));
    let mut table = TransitionTable::new(cells.len(), STEPS.len());
    for &(r, c) in &cells {
        for (dr, dc) in STEPS {
            if (r, c) == goal {
                table.push_row([(index(goal).unwrap_or(0), 1.0, 0.0)]);
                continue;
            }
            let (nr, nc) = (r as i64 + dr, c as i64 + dc);
            let on_surface = nr >= 0 && nc >= 0 && (nr as usize) < rows && (nc as usize) < columns;
            let target = (nr.max(0) as usize, nc.max(0) as usize);
            let (next, reward) = if !on_surface {
                ((r, c), 0.0)
            } else if walls[target.0][target.1] {
                ((r, c), COLLISION_REWARD)
            } else if target == goal {
                (target, GOAL_REWARD)
            } else {
                (target, 0.0)
            };
            table.push_row([(index(next).unwrap_or(0), 1.0, reward)]);
        }
    }
    let mdp = FiniteMdp::new(table, NAVIGATION_GAMMA)?
        .with_terminal_states(&[index(goal).unwrap_or(0)])?;
    Ok(Navigation {
        mdp,
        cells,
        walls,
        start,
        goal,
    })
}

/// Figs. 1.2–1.3, 2.2–2.3 and Table 2.1.
pub(in crate::reference) fn figures(report: &mut Report<'_>) -> Result<()> {
    navigation_figures(report)?;
    discounting_figures(report)?;
    dynamics_table(report);
    Ok(())
}

/// Fig. 1.2 (the optimal trajectory of the navigation example and its first transition) and
/// Fig. 1.3 (the discounted return along it).
fn navigation_figures(report: &mut Report<'_>) -> Result<()> {
    let world = navigation()?;
    let qi = QIteration::default().solve(&world.mdp)?;
    let policy = qi.q.greedy_policy();
    let state_of = |cell| world.cells.iter().position(|&c| c == cell).unwrap_or(0);
    // The greedy trajectory from the start to the goal.
    let (mut x, goal) = (state_of(world.start), state_of(world.goal));
    let (mut path, mut rewards, mut actions) = (vec![world.cells[x]], Vec::new(), Vec::new());
    while x != goal && path.len() <= world.cells.len() {
        let row = world.mdp.row(x, policy[x]);
        actions.push(policy[x]);
        rewards.push(row.reward[0]);
        x = row.next[0] as usize;
        path.push(world.cells[x]);
    }
    let value = discounted_return(&rewards, NAVIGATION_GAMMA);
    let v_start = qi.q.max(state_of(world.start));
    let (x1, r1) = (path.get(1).copied().unwrap_or(world.start), rewards[0]);
    let rows = world.walls.len();
    report.figure(Figure {
        id: "fig-1-2-navigation".into(),
        title: "Fig. 1.2: the navigation example, solved".into(),
        caption: format!(
            "The notes' robot on a surface with an obstacle and a goal, as a {rows} x {} grid: \
             a step moves it one cell (stays at the edge or at the obstacle), reward 10 on \
             reaching the goal, -1 for hitting the obstacle, 0 otherwise (the notes' example \
             values), gamma = {NAVIGATION_GAMMA}. The notes draw one transition; here \
             Q-iteration ({} iterations) gives the optimal trajectory from S in {} steps, its \
             first transition x0 = {:?}, u0 = {}, x1 = {x1:?}, r1 = {} (the arrow).",
            world.walls[0].len(),
            qi.iterations,
            rewards.len(),
            world.start,
            STEP_NAMES[actions[0]],
            number(r1)
        ),
        content: Content::Maze {
            rows,
            columns: world.walls[0].len(),
            walls: world.walls.clone(),
            start: world.start,
            goal: world.goal,
            panels: vec![MazePanel {
                label: "optimal trajectory from S".into(),
                shaded: Vec::new(),
                paths: vec![MazePath {
                    cells: path.clone(),
                    dashed: true,
                    thick: false,
                }],
                arrows: vec![crate::reference::MazeArrow {
                    from: world.start,
                    to: x1,
                    length: 1.0,
                }],
            }],
        },
    });
    let k: Vec<f64> = (0..rewards.len()).map(|k| k as f64).collect();
    let weights: Vec<f64> = (0..rewards.len())
        .map(|k| NAVIGATION_GAMMA.powi(k as i32))
        .collect();
    let discounted: Vec<f64> = rewards.iter().zip(&weights).map(|(r, w)| r * w).collect();
    let partial: Vec<f64> = discounted
        .iter()
        .scan(0.0, |sum, d| {
            *sum += d;
            Some(*sum)
        })
        .collect();
    let plain = |label: &str, mean: Vec<f64>| Curve {
        label: label.into(),
        x: k.clone(),
        mean,
        band: None,
    };
    report.figure(Figure {
        id: "fig-1-3-discounted-return".into(),
        title: "Fig. 1.3: the discounted return along the trajectory of Fig. 1.2".into(),
        caption: format!(
            "The weights gamma^k (the notes' decreasing gray bars), the discounted rewards \
             gamma^k r_(k+1) and their running sum (Eq. 1.1) along the optimal trajectory of \
             Fig. 1.2, gamma = {NAVIGATION_GAMMA}. The return is {} = 10 gamma^{}; Q-iteration's \
             V*(S) is {} ({}).",
            number(value),
            rewards.len() - 1,
            number(v_start),
            if (value - v_start).abs() <= 1e-9 * value.abs().max(1.0) {
                "the same"
            } else {
                "they DIFFER"
            }
        ),
        content: Content::Curves {
            x_label: "time step k".into(),
            y_label: "weight, reward".into(),
            series: vec![
                plain("gamma^k", weights),
                plain("gamma^k r_(k+1)", discounted),
                plain("return so far", partial),
            ],
            log_y: false,
        },
    });
    Ok(())
}

/// Ex. 2.2: the sampling time, the settling time and the weight the notes choose.
const SAMPLING_TIME: f64 = 0.25;
const SETTLED_AT: f64 = 15.0;
const HORIZON_SECONDS: f64 = 20.0;
const WEIGHT: f64 = 0.05;
const CHOSEN_GAMMA: f64 = 0.96;
/// The fraction of the initial state left at the settling time in the regenerated trajectory
/// (the notes give the trajectory's shape only).
const SETTLED_FRACTION: f64 = 0.02;

/// Figs. 2.2 (a stable first-order trajectory) and 2.3 (the discounting γ^k for γ = 0.96).
fn discounting_figures(report: &mut Report<'_>) -> Result<()> {
    let settle_steps = (SETTLED_AT / SAMPLING_TIME).round() as usize;
    let steps = (HORIZON_SECONDS / SAMPLING_TIME).round() as usize;
    let time: Vec<f64> = (0..=steps).map(|k| k as f64 * SAMPLING_TIME).collect();
    // x_{k+1} = a x_k, x_0 = 1, with a the pole that leaves 2% at t = 15 s.
    let pole = SETTLED_FRACTION.powf(1.0 / settle_steps as f64);
    let mut state = Vec::with_capacity(steps + 1);
    let mut x = 1.0;
    for _ in 0..=steps {
        state.push(x);
        x *= pole;
    }
    report.figure(Figure {
        id: "fig-2-2-trajectory".into(),
        title: "Fig. 2.2: typical trajectory of a simple system (Ex. 2.2)".into(),
        caption: format!(
            "A stable linear first-order system x_(k+1) = a x_k sampled at Ts = {SAMPLING_TIME} \
             s, x_0 = 1. The notes give only the shape (stabilized over t in [15, 20] s); here a \
             = {} is the pole that leaves {}% of x_0 at t = 15 s (k = {settle_steps}), an \
             assumption of this regeneration.",
            number(pole),
            SETTLED_FRACTION * 100.0
        ),
        content: Content::Curves {
            x_label: "t = k Ts (s)".into(),
            y_label: "x".into(),
            series: vec![Curve {
                label: "x_k".into(),
                x: time.clone(),
                mean: state,
                band: None,
            }],
            log_y: false,
        },
    });
    let least = gamma_for_settling(WEIGHT, settle_steps)?;
    let at = |gamma: f64, k: usize| gamma.powi(k as i32);
    let curve = |gamma: f64| Curve {
        label: format!("gamma = {}", number(gamma)),
        x: time.clone(),
        mean: (0..=steps).map(|k| at(gamma, k)).collect(),
        band: None,
    };
    let chosen_at_60 = at(CHOSEN_GAMMA, settle_steps);
    let chosen_at_15 = at(CHOSEN_GAMMA, 15);
    report.figure(Figure {
        id: "fig-2-3-discounting".into(),
        title: "Fig. 2.3: the evolution of the discounting for gamma = 0.96 (Ex. 2.2)".into(),
        caption: format!(
            "gamma^k against t = k Ts. The notes: gamma^60 >= 0.05 needs gamma >= \
             exp(log 0.05 / 60) = 0.9513, and with gamma = 0.96, gamma^k > 0.05 \"for k = 15\" \
             (t = 15 s is k = {settle_steps}). Regenerated: the least gamma is {} ({}); \
             0.96^{settle_steps} = {} ({} 0.05) and 0.96^15 = {} ({} 0.05), so the claim holds \
             read either way. The line at 0.05 is the notes' threshold.",
            number(least),
            if format!("{least:.4}") == "0.9513" {
                "as in the notes"
            } else {
                "NOT the notes' 0.9513"
            },
            number(chosen_at_60),
            if chosen_at_60 > WEIGHT { ">" } else { "NOT >" },
            number(chosen_at_15),
            if chosen_at_15 > WEIGHT { ">" } else { "NOT >" },
        ),
        content: Content::Curves {
            x_label: "t = k Ts (s)".into(),
            y_label: "gamma^k".into(),
            series: vec![
                curve(CHOSEN_GAMMA),
                curve(least),
                Curve::level("0.05", &time, WEIGHT),
            ],
            log_y: false,
        },
    });
    Ok(())
}

/// Table 2.1 as the notes print it: `f̃(x, u, x')` for `u = −1`, then `u = +1`.
const TABLE_2_1: [&str; 12] = [
    "1 0 0 0 0 0",
    "0.8 0.15 0.05 0 0 0",
    "0 0.8 0.15 0.05 0 0",
    "0 0 0.8 0.15 0.05 0",
    "0 0 0 0.8 0.15 0.05",
    "0 0 0 0 0 1",
    "1 0 0 0 0 0",
    "0.05 0.15 0.8 0 0 0",
    "0 0.05 0.15 0.8 0 0",
    "0 0 0.05 0.15 0.8 0",
    "0 0 0 0.05 0.15 0.8",
    "0 0 0 0 0 1",
];

/// Table 2.1: the transition probabilities of the library's stochastic cleaning robot.
fn dynamics_table(report: &mut Report<'_>) {
    let robot = stochastic_cleaning_robot();
    let n = robot.num_states();
    let mut rows = Vec::new();
    let mut same = 0;
    for u in 0..robot.num_actions() {
        for x in 0..n {
            let row = robot.row(x, u);
            let mut dense = vec![0.0; n];
            for (&next, &p) in row.next.iter().zip(row.probability) {
                dense[next as usize] += p;
            }
            let cells: Vec<String> = dense.iter().map(|&p| number(p)).collect();
            let notes = TABLE_2_1.get(u * n + x).copied().unwrap_or("");
            let agree = cells.join(" ") == notes;
            same += usize::from(agree);
            let mut line = vec![format!("({x}, {})", robot.action_label(u))];
            line.extend(cells);
            line.push(agrees(agree));
            rows.push(line);
        }
    }
    let header: Vec<String> = std::iter::once("(x, u)".to_string())
        .chain((0..n).map(|x| format!("f(x, u, {x})")))
        .chain(["as in the notes".to_string()])
        .collect();
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    report.figure(Figure::table(
        "table-2-1-stochastic-dynamics",
        "Table 2.1: dynamics of the stochastic cleaning-robot MDP",
        format!(
            "The transition probabilities of the library's stochastic robot (Ex. 2.3: the \
             intended move with 0.8, staying with 0.15, the opposite move with 0.05; terminal \
             states loop). {same} of {} rows are the notes'.",
            rows.len()
        ),
        &header,
        rows,
    ));
}
