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

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::mdp::{Space, System};
use crate::memory::{self, Size};
use crate::numeric::first_argmax;
use crate::observe::Observer;
use crate::random::{Rng, seeded};
use crate::solver::{Solver, Termination};
use crate::validate::{self, Settings};

/// Steps of a closed loop on a finite system when none are given (a continuous system's
/// default is its preset's test trajectory, `ContinuousPreset::test_steps`, with the preset's
/// `planning_actions`).
pub const FINITE_CLOSED_LOOP_STEPS: usize = 100;

/// Settings of optimistic planning (Alg. 3.6): at every step, `n` expansions of the b-greedy
/// leaf, then `u = argmax_u [ρ(x_0,u) + γ V(f(x_0,u))]`.
///
/// ```
/// use rlcontrol::prelude::*;
/// use rlcontrol::dp::ClosedLoop;
/// let robot = rlcontrol::systems::cleaning_robot();
/// let planner = OptimisticPlanning { expansions: 20, hold: 1 };
/// assert_eq!(planner.decide(&robot, &2).unwrap().action, 1); // go right towards 5
/// assert_eq!(planner.decide(&robot, &1).unwrap().action, 0); // take the 1 on the left
/// let run = planner.solve(&ClosedLoop { system: &robot, initial: 2, steps: 10 }).unwrap();
/// assert_eq!((run.steps.len(), run.final_state, run.terminated), (3, 5, true));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct OptimisticPlanning {
    /// Number of expansions `n` per decision (≥ 1).
    pub expansions: usize,
    /// Steps each action is held, in the tree and when applied (≥ 1; 1 is Alg. 3.6; the
    /// pendulum needs about 10).
    pub hold: usize,
}

impl Default for OptimisticPlanning {
    fn default() -> Self {
        OptimisticPlanning {
            expansions: 100,
            hold: 1,
        }
    }
}

impl Settings for OptimisticPlanning {
    fn check(&self) -> Result<()> {
        validate::at_least("expansions", self.expansions, 1)?;
        validate::at_least("hold", self.hold, 1)?;
        // γ^hold is computed with an i32 exponent.
        if self.hold > i32::MAX as usize {
            return Err(Error::setting(
                "hold",
                self.hold,
                &format!("at most {} steps", i32::MAX),
            ));
        }
        Ok(())
    }
}

/// The problem of receding-horizon control: a deterministic system with discrete actions,
/// the state to start from and the number of steps to take.
#[derive(Debug, Clone)]
pub struct ClosedLoop<'a, S: System> {
    /// The system (the planner's model and the controlled plant).
    pub system: &'a S,
    /// The initial state `x_0`.
    pub initial: S::State,
    /// Steps to take at most (fewer when a terminal state is reached).
    pub steps: usize,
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

/// The values a planner's decision reports for the root actions: the deterministic
/// planner's `r_u + γ V(child_u)`, the stochastic planner's lower bounds `L(x_0, u)` — one
/// value per action, what a receding-horizon trajectory records at every step.
pub trait RootValues {
    /// One value per root action.
    fn root_values(&self) -> &[f64];
}

impl RootValues for PlanDecision {
    fn root_values(&self) -> &[f64] {
        &self.values
    }
}

/// One step of a planned trajectory; `D` is the planner's decision type ([`PlanDecision`] for
/// the deterministic planner, [`StochasticDecision`](super::StochasticDecision) for the
/// stochastic one).
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedStep<X, D = PlanDecision> {
    /// The state `x_k`.
    pub state: X,
    /// The applied action index `u_k`.
    pub action: usize,
    /// The reward `r_{k+1}` (original scale).
    pub reward: f64,
    /// The planner's decision at `x_k`.
    pub decision: D,
}

/// The trajectory of receding-horizon control.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct PlannedTrajectory<X, D = PlanDecision> {
    /// The steps taken.
    pub steps: Vec<PlannedStep<X, D>>,
    /// The state reached after the last step.
    pub final_state: X,
    /// `Σ_k γ^k r_{k+1}` over the steps taken.
    pub discounted_return: f64,
    /// Whether a terminal state ended the trajectory early.
    pub terminated: bool,
    /// Total cost of all decisions.
    pub evaluations: u64,
    /// [`Termination::Converged`] when the requested steps were taken or a terminal state was
    /// reached, [`Termination::Stopped`] when the observer stopped the run.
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
    fn check_system<S: System<Action = usize>>(&self, system: &S) -> Result<usize> {
        let settings = self.checked()?;
        if !system.is_deterministic() {
            return Err(Error::Unsupported(
                "optimistic planning needs a deterministic system".into(),
            ));
        }
        let actions = match system.action_space() {
            Space::Discrete { n } if n > 0 => n,
            _ => {
                return Err(Error::Unsupported(
                    "optimistic planning needs a finite, non-empty action set".into(),
                ));
            }
        };
        // The tree holds `expansions · |U| + 1` nodes.
        let node_bytes = std::mem::size_of::<Node<S::State>>();
        memory::ensure(
            "expansions",
            settings.expansions,
            Size::of(settings.expansions, actions)
                .times(node_bytes)
                .plus(Size::bytes(node_bytes)),
        )?;
        Ok(actions)
    }

    /// Plans at `state` and returns the action to apply.
    pub fn decide<S: System<Action = usize>>(
        &self,
        system: &S,
        state: &S::State,
    ) -> Result<PlanDecision> {
        let actions = self.check_system(system)?;
        Ok(self.grow(system, state, actions))
    }

    fn grow<S: System<Action = usize>>(
        &self,
        system: &S,
        state: &S::State,
        actions: usize,
    ) -> PlanDecision {
        let gamma = system.gamma();
        let rescaling = Rescaling::of(system);
        let rescale = |r: f64| rescaling.reward(r);
        let terminal_value = rescaling.terminal_value(gamma);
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
}

impl<S: System<Action = usize>> Solver<ClosedLoop<'_, S>> for OptimisticPlanning {
    type Output = PlannedTrajectory<S::State>;

    /// Receding-horizon control: plans and applies one action per step (or per `hold` steps),
    /// for at most `steps` steps from `initial`, stopping early at a terminal state. Every
    /// applied step is reported as a step of one trial.
    fn solve_observed(
        &self,
        problem: &ClosedLoop<'_, S>,
        observer: &mut dyn Observer,
    ) -> Result<PlannedTrajectory<S::State>> {
        let actions = self.check_system(problem.system)?;
        if self.hold > problem.steps.max(1) {
            return Err(Error::setting(
                "hold",
                self.hold,
                &format!("at most the {} steps to control", problem.steps),
            ));
        }
        receding_horizon(
            problem,
            self.hold,
            8 * actions,
            &mut seeded(0),
            observer,
            |state| {
                let decision = self.grow(problem.system, state, actions);
                (decision.action, decision.evaluations, decision)
            },
        )
    }
}

/// The rescaling of rewards to `[0, 1]` that the optimistic planners share:
/// `r ↦ (r − r_min)/(r_max − r_min)` with the system's reward range (0 for a constant reward).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Rescaling {
    low: f64,
    span: f64,
}

impl Rescaling {
    /// The rescaling of `system`'s reward range.
    pub(crate) fn of<S: System>(system: &S) -> Self {
        let (low, high) = system.reward_range();
        Rescaling {
            low,
            span: high - low,
        }
    }

    /// The rescaled reward, clamped to `[0, 1]`.
    pub(crate) fn reward(&self, r: f64) -> f64 {
        if self.span > 0.0 {
            ((r - self.low) / self.span).clamp(0.0, 1.0)
        } else {
            0.0
        }
    }

    /// The rescaled value of a terminal state: its reward 0, rescaled, forever.
    pub(crate) fn terminal_value(&self, gamma: f64) -> f64 {
        self.reward(0.0) / (1.0 - gamma)
    }

    /// A value of the original scale, rescaled: `(V − r_min/(1−γ))/(r_max − r_min)`, the value
    /// of the same policy under the rescaled rewards (terminal states included, since their
    /// reward 0 is rescaled too).
    #[cfg(test)]
    pub(crate) fn value(&self, v: f64, gamma: f64) -> f64 {
        if self.span > 0.0 {
            (v - self.low / (1.0 - gamma)) / self.span
        } else {
            0.0
        }
    }
}

/// The receding-horizon loop both optimistic planners run: `decide(x_k)` returns the action,
/// the decision's evaluation count and the decision, which is applied for `hold` steps on the
/// system (drawn with `rng` when it is stochastic), for at most `steps` steps from `initial`,
/// stopping early at a terminal state. Every applied step is reported as a step of one trial.
/// `decision_bytes` is the heap size of one decision, for the memory check of the steps kept.
pub(crate) fn receding_horizon<S: System<Action = usize>, D: Clone>(
    problem: &ClosedLoop<'_, S>,
    hold: usize,
    decision_bytes: usize,
    rng: &mut Rng,
    observer: &mut dyn Observer,
    mut decide: impl FnMut(&S::State) -> (usize, u64, D),
) -> Result<PlannedTrajectory<S::State, D>> {
    let ClosedLoop {
        system,
        initial,
        steps,
    } = problem;
    let (system, steps) = (*system, *steps);
    // Every applied step is kept, with its decision.
    let step_bytes = std::mem::size_of::<PlannedStep<S::State, D>>() + decision_bytes;
    memory::ensure("steps", steps, Size::of(steps, step_bytes))?;
    let gamma = system.gamma();
    let mut state = initial.clone();
    let mut trajectory = Vec::with_capacity(steps.min(1 << 20));
    let mut discounted_return = 0.0;
    let mut discount = 1.0;
    let mut evaluations = 0;
    let mut terminated = system.is_terminal(&state);
    let mut termination = Termination::Converged;
    'control: while trajectory.len() < steps && !terminated {
        let (action, cost, decision) = decide(&state);
        evaluations += cost;
        for _ in 0..hold {
            if trajectory.len() >= steps || terminated {
                break;
            }
            let step = system.step(&state, &action, rng);
            discounted_return += discount * step.reward;
            discount *= gamma;
            terminated = step.terminated || system.is_terminal(&step.next_state);
            let reward = step.reward;
            trajectory.push(PlannedStep {
                state: std::mem::replace(&mut state, step.next_state),
                action,
                reward,
                decision: decision.clone(),
            });
            if observer.on_step(trajectory.len() - 1, reward).is_break() {
                termination = Termination::Stopped;
                break 'control;
            }
        }
    }
    Ok(PlannedTrajectory {
        steps: trajectory,
        final_state: state,
        discounted_return,
        terminated,
        evaluations,
        termination,
    })
}
