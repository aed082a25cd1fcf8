//! The learning on the notes' maze (Ex. 6.1, 6.3, 6.4): fixed trajectories fed, transition by
//! transition, to the library's Q-learning, Q(λ) and experience-replay agents with α = 1 (the
//! notes' choice "to propagate the maximum amount of information"), and the Q-values they
//! leave along each trajectory.

use crate::error::Result;
use crate::explore::{Exploration, Schedule};
use crate::learning::TabularAgent;
use crate::mdp::{FiniteMdp, Transition};
use crate::systems::Gridworld;
use crate::tabular::QTable;
use crate::td::{ExperienceReplay, QLambda, QLearning, ReplayOrder, ReplayUnit, ReplayWhen};

/// The maze of Ex. 6.1: `S` start, `G` goal, `#` walls. The notes draw it without describing
/// its walls; this layout has what their text says: `G` above `S`, a trajectory of six
/// transitions from `S` to `G` (Ex. 6.3), and room for two trajectories that meet (Ex. 6.4).
pub(super) const MAZE: [&str; 5] = ["....G.", ".##.#.", "....#.", ".##...", "..S.#."];

/// The discount factor: the library's gridworld default (the notes give none for the maze).
pub(super) const MAZE_GAMMA: f64 = crate::systems::GRIDWORLD_GAMMA;

/// The trajectory of Figs. 6.1 and 6.3, six transitions from `S` to `G`.
pub(super) const SHORT: &str = "right up up up up right";
/// Fig. 6.4's first (dashed) trajectory: a detour through the gray square.
pub(super) const DETOUR: &str = "left left up up right right right down right right up up up left";
/// The gray square of Fig. 6.4, on the dashed trajectory.
pub(super) const GRAY: (usize, usize) = (2, 0);

/// The maze as the library's gridworld and its finite MDP.
pub(super) struct NotesMaze {
    pub mdp: FiniteMdp,
    pub walls: Vec<Vec<bool>>,
    pub start: (usize, usize),
    pub goal: (usize, usize),
    /// The `(row, column)` of each state.
    pub cells: Vec<(usize, usize)>,
}

pub(super) fn notes_maze() -> Result<NotesMaze> {
    let text = MAZE.join("\n");
    let world = Gridworld::parse(&text)?;
    let mdp = world.to_mdp(1.0, MAZE_GAMMA)?;
    let find = |symbol: u8| {
        MAZE.iter()
            .enumerate()
            .find_map(|(r, line)| line.bytes().position(|b| b == symbol).map(|c| (r, c)))
            .unwrap_or((0, 0))
    };
    let walls = MAZE
        .iter()
        .map(|l| l.bytes().map(|b| b == b'#').collect())
        .collect::<Vec<Vec<bool>>>();
    let cells = (0..MAZE.len())
        .flat_map(|r| (0..MAZE[0].len()).map(move |c| (r, c)))
        .filter(|&(r, c)| !walls[r][c])
        .collect();
    Ok(NotesMaze {
        mdp,
        walls,
        start: find(b'S'),
        goal: find(b'G'),
        cells,
    })
}

/// A trajectory: its transitions and the cells it visits (`cells.len() = transitions + 1`).
pub(super) struct Walk {
    pub transitions: Vec<Transition<usize, usize>>,
    pub cells: Vec<(usize, usize)>,
}

impl NotesMaze {
    pub fn state(&self, cell: (usize, usize)) -> usize {
        self.cells.iter().position(|&c| c == cell).unwrap_or(0)
    }

    /// The moves of `moves` (action names) from `S`, stepped in the library's model; an error
    /// if a move hits a wall or the walk does not end in `G`.
    pub fn walk(&self, moves: &str) -> Result<Walk> {
        let names = ["up", "down", "right", "left"];
        let mut x = self.state(self.start);
        let mut walk = Walk {
            transitions: Vec::new(),
            cells: vec![self.start],
        };
        for name in moves.split_whitespace() {
            let u = names.iter().position(|&n| n == name).ok_or_else(|| {
                crate::Error::Unsupported(format!("the maze has no move {name:?}"))
            })?;
            let row = self.mdp.row(x, u);
            let next = row.next[0] as usize;
            if next == x {
                return Err(crate::Error::Unsupported(format!(
                    "the move {name} from {:?} hits a wall",
                    self.cells[x]
                )));
            }
            let terminated = self.mdp.terminal_states()[next];
            walk.transitions.push(Transition {
                state: x,
                action: u,
                reward: row.reward[0],
                next_state: next,
                terminated,
                truncated: false,
            });
            walk.cells.push(self.cells[next]);
            x = next;
        }
        if walk.cells.last() != Some(&self.goal) {
            return Err(crate::Error::Unsupported(format!(
                "the walk {moves:?} does not end in the goal"
            )));
        }
        Ok(walk)
    }
}

/// Greedy exploration (the agents never choose here; the trajectories are given).
fn greedy() -> Exploration {
    Exploration::Greedy { random_ties: false }
}

fn alpha_one() -> Schedule {
    Schedule::constant(1.0)
}

/// Feeds each walk as one trial to `agent` and returns its Q-table.
fn feed<A: TabularAgent>(mut agent: A, walks: &[&Walk]) -> QTable {
    for walk in walks {
        for t in &walk.transitions {
            agent.observe(t);
        }
        agent.end_trial();
    }
    agent.q().clone()
}

/// Q-learning (Alg. 5.1) with α = 1 over the walks.
pub(super) fn q_learning(maze: &NotesMaze, walks: &[&Walk]) -> Result<QTable> {
    let settings = QLearning {
        alpha: alpha_one(),
        exploration: greedy(),
        initial_q: 0.0,
    };
    Ok(feed(settings.agent(&maze.mdp, 0)?, walks))
}

/// Q(λ) (Alg. 6.1) with α = 1, replacing traces and no reset on exploration (Ex. 6.1 ignores
/// the resets).
pub(super) fn q_lambda(maze: &NotesMaze, walks: &[&Walk], lambda: f64) -> Result<QTable> {
    let settings = QLambda {
        alpha: alpha_one(),
        exploration: greedy(),
        lambda,
        watkins_reset: Some(false),
        trace_threshold: 0.0,
        ..QLambda::default()
    };
    Ok(feed(settings.agent(&maze.mdp, 0)?, walks))
}

/// Experience-replay Q-learning (Alg. 6.3) with α = 1: normal updates along each walk, then
/// `replays` samples replayed in `order` at the end of each trial.
pub(super) fn replay(
    maze: &NotesMaze,
    walks: &[&Walk],
    order: ReplayOrder,
    replays: usize,
    seed: u64,
) -> Result<QTable> {
    let settings = ExperienceReplay {
        alpha: alpha_one(),
        exploration: greedy(),
        replays,
        unit: ReplayUnit::Samples,
        order,
        when: ReplayWhen::TrialEnd,
        ..ExperienceReplay::default()
    };
    Ok(feed(settings.agent(&maze.mdp, seed)?, walks))
}

/// `Q(x_k, u_k)` along a walk.
pub(super) fn along(q: &QTable, walk: &Walk) -> Vec<f64> {
    walk.transitions
        .iter()
        .map(|t| q.get(t.state, t.action))
        .collect()
}

/// The cells from `cell` to the goal following the greedy actions among those with a positive
/// value: where the information `cell` received came from.
pub(super) fn information_path(
    maze: &NotesMaze,
    q: &QTable,
    cell: (usize, usize),
) -> Vec<(usize, usize)> {
    let mut path = vec![cell];
    let mut x = maze.state(cell);
    while !maze.mdp.terminal_states()[x] && path.len() <= maze.cells.len() && q.max(x) > 0.0 {
        let next = maze.mdp.row(x, q.greedy_action(x)).next[0] as usize;
        x = next;
        path.push(maze.cells[x]);
    }
    path
}
