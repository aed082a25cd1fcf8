//! Optimistic planning for deterministic systems (Alg. 3.6), used online with a receding
//! horizon.
//!
//! At the current state a look-ahead tree is grown by `n` expansions; an expansion creates the
//! `M = |U|` children of one leaf by simulating every action. Rewards are rescaled to `[0, 1]`
//! with the system's reward range. A leaf's b-value is `1/(1−γ)` (the best any continuation
//! can earn), an inner node's `b = max_u [r_u + γ b(child_u)]`; the leaf to expand is found by
//! descending from the root along actions greedy in b (ties to the first child). After `n`
//! expansions the V-values (leaves 0, inner `max_u [r_u + γ V(child_u)]`) give the action
//! `argmax_u [r_u + γ V(child_u)]` at the root. A terminal child is never expanded: its b- and
//! V-values are the exact value of staying there (rescaled reward 0 forever, which is 0 when
//! the smallest reward is 0). If the descent reaches a terminal node, the best path is known
//! exactly and planning stops early.
//!
//! With `hold > 1` every edge of the tree applies its action for `hold` steps (edge reward
//! `Σ_{k<hold} γ^k r_k`, discount `γ^hold` to the child), and the controller applies each
//! chosen action for `hold` steps: a deeper look-ahead in time for the same number of
//! expansions, which slow systems such as the pendulum swing-up need. `hold = 1` is Alg. 3.6.

use super::Termination;
use crate::error::{Error, Result};
use crate::mdp::{Space, System};
use crate::random::seeded;
use crate::tabular::first_argmax;

/// Settings of optimistic planning.
///
/// ```
/// use rlcontrol::dp::OptimisticPlanning;
/// let robot = rlcontrol::systems::cleaning_robot();
/// let planner = OptimisticPlanning { expansions: 20, hold: 1 };
/// assert_eq!(planner.decide(&robot, &2).unwrap().action, 1); // go right towards 5
/// assert_eq!(planner.decide(&robot, &1).unwrap().action, 0); // take the 1 on the left
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OptimisticPlanning {
    /// Number of expansions `n` per decision.
    pub expansions: usize,
    /// Steps each action is held, in the tree and when applied (1: Alg. 3.6).
    pub hold: usize,
}

/// One decision of the planner.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanDecision {
    /// The chosen action index.
    pub action: usize,
    /// `r_u + γ V(child_u)` of each root action, in rescaled rewards (lower bounds of `Q`).
    pub values: Vec<f64>,
    /// Expansions performed (fewer than requested when a terminal path was proven best).
    pub expansions: usize,
    /// Depth of the deepest node of the tree.
    pub depth: usize,
    /// The notes' cost: one evaluation of `f` and of `ρ` per created node.
    pub evaluations: u64,
}

/// One step of a planned trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedStep<X> {
    /// The state `x_k`.
    pub state: X,
    /// The applied action index `u_k`.
    pub action: usize,
    /// The reward `r_{k+1}` (original scale).
    pub reward: f64,
    /// The planner's decision at `x_k`.
    pub decision: PlanDecision,
}

/// The trajectory of receding-horizon control.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedTrajectory<X> {
    /// The steps taken.
    pub steps: Vec<PlannedStep<X>>,
    /// The state reached after the last step.
    pub final_state: X,
    /// `Σ_k γ^k r_{k+1}` over the steps taken.
    pub discounted_return: f64,
    /// Whether a terminal state ended the trajectory early.
    pub terminated: bool,
    /// Total cost of all decisions.
    pub evaluations: u64,
    /// Always [`Termination::Converged`] (the requested steps were taken or a terminal state reached).
    pub termination: Termination,
}

struct Node<X> {
    state: X,
    /// Rescaled reward of the edge from the parent.
    reward: f64,
    terminal: bool,
    parent: usize,
    /// Index of the first of the `M` children; 0 while the node is a leaf.
    children: usize,
    depth: usize,
    b: f64,
    v: f64,
}

impl OptimisticPlanning {
    fn check<S: System<Action = usize>>(&self, system: &S) -> Result<usize> {
        if self.expansions == 0 {
            return Err(Error::setting("expansions", 0, "at least 1"));
        }
        if self.hold == 0 {
            return Err(Error::setting("hold", 0, "at least 1 step"));
        }
        if !system.is_deterministic() {
            return Err(Error::Unsupported(
                "optimistic planning needs a deterministic system".into(),
            ));
        }
        match system.action_space() {
            Space::Discrete { n } if n > 0 => Ok(n),
            _ => Err(Error::Unsupported(
                "optimistic planning needs a finite, non-empty action set".into(),
            )),
        }
    }

    /// Plans at `state` and returns the action to apply.
    pub fn decide<S: System<Action = usize>>(
        &self,
        system: &S,
        state: &S::State,
    ) -> Result<PlanDecision> {
        let actions = self.check(system)?;
        Ok(self.grow(system, state, actions))
    }

    fn grow<S: System<Action = usize>>(
        &self,
        system: &S,
        state: &S::State,
        actions: usize,
    ) -> PlanDecision {
        let gamma = system.gamma();
        let (low, high) = system.reward_range();
        let span = high - low;
        let rescale = |r: f64| {
            if span > 0.0 {
                ((r - low) / span).clamp(0.0, 1.0)
            } else {
                0.0
            }
        };
        let terminal_value = rescale(0.0) / (1.0 - gamma);
        let leaf_bound = 1.0 / (1.0 - gamma);
        let hold = self.hold.max(1);
        // The discount from a node to its children.
        let edge_discount = gamma.powi(hold as i32);
        let mut rng = seeded(0); // deterministic systems ignore it
        let root_terminal = system.is_terminal(state);
        let mut nodes = Vec::with_capacity(self.expansions * actions + 1);
        nodes.push(Node {
            state: state.clone(),
            reward: 0.0,
            terminal: root_terminal,
            parent: 0,
            children: 0,
            depth: 0,
            b: if root_terminal {
                terminal_value
            } else {
                leaf_bound
            },
            v: if root_terminal { terminal_value } else { 0.0 },
        });
        let mut expansions = 0;
        let mut depth = 0;
        let mut scores = vec![0.0; actions];
        while expansions < self.expansions {
            // Descend along b-greedy actions to a leaf.
            let mut i = 0;
            while nodes[i].children != 0 {
                let first = nodes[i].children;
                for (u, score) in scores.iter_mut().enumerate() {
                    let c = &nodes[first + u];
                    *score = c.reward + edge_discount * c.b;
                }
                i = first + first_argmax(&scores);
            }
            if nodes[i].terminal {
                break;
            }
            let first = nodes.len();
            for u in 0..actions {
                // Apply u for `hold` steps; the edge reward is their discounted sum.
                let mut state = nodes[i].state.clone();
                let (mut reward, mut discount, mut terminal) = (0.0, 1.0, false);
                for _ in 0..hold {
                    let step = system.step(&state, &u, &mut rng);
                    reward += discount * rescale(step.reward);
                    discount *= gamma;
                    state = step.next_state;
                    if step.terminated || system.is_terminal(&state) {
                        terminal = true;
                        break;
                    }
                }
                if terminal {
                    // The terminal continuation, exactly, inside the edge reward.
                    reward += discount * terminal_value;
                }
                nodes.push(Node {
                    state,
                    reward,
                    terminal,
                    parent: i,
                    children: 0,
                    depth: nodes[i].depth + 1,
                    b: if terminal { 0.0 } else { leaf_bound },
                    v: 0.0,
                });
            }
            nodes[i].children = first;
            depth = depth.max(nodes[i].depth + 1);
            expansions += 1;
            // Update b- and V-values from the expanded node back to the root.
            let mut j = i;
            loop {
                let first = nodes[j].children;
                let (mut b, mut v) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
                for c in &nodes[first..first + actions] {
                    b = b.max(c.reward + edge_discount * c.b);
                    v = v.max(c.reward + edge_discount * c.v);
                }
                nodes[j].b = b;
                nodes[j].v = v;
                if j == 0 {
                    break;
                }
                j = nodes[j].parent;
            }
        }
        let values: Vec<f64> = match nodes[0].children {
            0 => vec![0.0; actions],
            first => nodes[first..first + actions]
                .iter()
                .map(|c| c.reward + edge_discount * c.v)
                .collect(),
        };
        PlanDecision {
            action: first_argmax(&values),
            values,
            expansions,
            depth,
            evaluations: 2 * hold as u64 * (nodes.len() as u64 - 1),
        }
    }

    /// Receding-horizon control: plans and applies one action per step, for at most `steps`
    /// steps from `initial`, stopping early at a terminal state.
    pub fn control<S: System<Action = usize>>(
        &self,
        system: &S,
        initial: S::State,
        steps: usize,
    ) -> Result<PlannedTrajectory<S::State>> {
        let actions = self.check(system)?;
        let gamma = system.gamma();
        let mut rng = seeded(0);
        let mut state = initial;
        let mut trajectory = Vec::with_capacity(steps);
        let mut discounted_return = 0.0;
        let mut discount = 1.0;
        let mut evaluations = 0;
        let mut terminated = system.is_terminal(&state);
        while trajectory.len() < steps && !terminated {
            let decision = self.grow(system, &state, actions);
            evaluations += decision.evaluations;
            for _ in 0..self.hold.max(1) {
                if trajectory.len() >= steps || terminated {
                    break;
                }
                let step = system.step(&state, &decision.action, &mut rng);
                discounted_return += discount * step.reward;
                discount *= gamma;
                terminated = step.terminated || system.is_terminal(&step.next_state);
                trajectory.push(PlannedStep {
                    state: std::mem::replace(&mut state, step.next_state),
                    action: decision.action,
                    reward: step.reward,
                    decision: decision.clone(),
                });
            }
        }
        Ok(PlannedTrajectory {
            steps: trajectory,
            final_state: state,
            discounted_return,
            terminated,
            evaluations,
            termination: Termination::Converged,
        })
    }
}
