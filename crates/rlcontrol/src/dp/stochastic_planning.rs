//! Optimistic planning for stochastic finite MDPs, used online with a receding horizon.
//!
//! **Closed loop** ([`Lookahead::ClosedLoop`], the default) is OP-MDP of Buşoniu & Munos,
//! *Optimistic planning for Markov decision processes*, AISTATS 2012. The planning tree
//! alternates state nodes and chance (state-action) nodes; expanding a state leaf `x` creates,
//! for every action `u`, the chance node `(x,u)` and one state node per successor `x'` of
//! `f̃(x,u,·) > 0`. Rewards are rescaled to `[0, 1]` as in the deterministic planner
//! ([`OptimisticPlanning`](super::OptimisticPlanning)). Every node carries a lower bound `L`
//! and an upper bound `U` (the paper's ν- and b-values) of its optimal value:
//!
//! - a state leaf: `L = 0`, `U = 1/(1−γ)`; a terminal state: `L = U = 0`, its edge reward
//!   holding the exact value of staying there (the rescaled reward 0 forever, discounted by
//!   `γ`; nothing when the smallest reward is 0), and it is never expanded;
//! - a chance node: `L(x,u) = Σ_x' f̃(x,u,x') [r̃(x,u,x') + γ L(x')]`, the same for `U`;
//! - an inner state node: `L(x) = max_u L(x,u)`, `U(x) = max_u U(x,u)`.
//!
//! The paper's selection rule: the *optimistic subtree* keeps, at every state node, one
//! action of largest `U` (ties to the first) and all its successors; the leaf expanded is the
//! leaf `x` of that subtree with the largest contribution `P(x) γ^{d(x)}/(1−γ)` to its
//! diameter, `P(x)` the product of the probabilities along the path from the root and `d(x)`
//! its depth (a terminal leaf contributes 0). Each node keeps the largest such weight of its
//! optimistic subtree (`max_x' f̃(x,u,x') · weight(x')` at a chance node, times `γ`), so the
//! leaf is found by one descent: `U`-greedy actions, weight-greedy successors (ties to the
//! first in the model's row order). This is not the descent to the successor of largest
//! `f̃ γ^d (U − L)`: the width `U − L` of a subtree mixes the bounds of all its actions, the
//! weight only those of the optimistic subtree's leaves, which the paper's rule ranks. The
//! weights are kept as logarithms, so deep trees do not underflow them. After the expansion
//! the bounds and weights are updated from the leaf to the root. If no leaf of the optimistic
//! subtree contributes (all terminal, or `γ = 0` after the first expansion), its value is
//! exact and equals `U` at the root: planning stops early. After `n` expansions the action
//! of largest lower bound `L(x_0,u)` is applied (the paper's choice; ties to the first), and
//! planning starts again from the next state (receding horizon), drawn from the true model.
//!
//! On a deterministic model the optimistic subtree is one path and this is Alg. 3.6 exactly:
//! the same expansions, evaluations and decisions as the deterministic planner (for `γ > 0`).
//! Identical states reached along different paths are separate nodes, as in the paper.
//!
//! **Open loop** ([`Lookahead::OpenLoop`]) plans over action sequences, after OLOP (Bubeck &
//! Munos, *Open loop optimistic planning*, COLT 2010) adapted to a known model. A node is a
//! sequence `u_0 … u_{d−1}`; its value is the expected discounted reward under the exact state
//! distribution the sequence induces, propagated through `f̃`. Its edge reward is
//! `e = Σ_x P_{d−1}(x) Σ_x' f̃(x,u,x') r̃(x,u,x')` plus the exact value of the probability
//! absorbed by terminal states at that step; a leaf's bounds are `L = 0` and
//! `U = m_d/(1−γ)` with `m_d` the probability not yet absorbed (the deterministic planner's
//! `γ^d/(1−γ)` for `m_d = 1`); inner nodes take `max_u [e_u + γ L_u]` and
//! `max_u [e_u + γ U_u]` (OLOP's `B = min(U, max_u B_u)` needs no `min` with exact values:
//! a child's bound never exceeds its parent's). The leaf expanded is found by descending
//! along actions greedy in `U`; the first action of the sequence of largest lower bound is
//! applied. Departures from OLOP: the model is known, so the values are exact expectations
//! instead of empirical means with confidence terms, the budget counts expansions instead of
//! episodes, and the leaf is chosen by the optimistic descent of Alg. 3.6 instead of a sampled
//! sequence. An open-loop plan cannot react to the outcomes of its own actions, so its bounds
//! are those of the best *sequence*, whose value may be below the optimal closed-loop value
//! `V*(x_0)` (on the stochastic cleaning robot it is, from state 2).
//!
//! Cost (the notes' function evaluations): one evaluation of `f̃` and one of `ρ̃` per
//! successor entry read, 2 per created state node in the closed loop, 2 per `(x, u, x')`
//! entry of the propagated distribution in the open loop. Only the leaves of the open-loop
//! tree keep their distributions; the memory check counts the nodes and one dense
//! distribution, not the supports of the leaves' distributions.

use serde::{Deserialize, Serialize};

use super::optimistic_planning::{
    ClosedLoop, PlannedTrajectory, Rescaling, RootValues, receding_horizon,
};
use crate::error::{Error, Result};
use crate::mdp::FiniteMdp;
use crate::memory::{self, Size};
use crate::numeric::first_argmax;
use crate::observe::Observer;
use crate::random::seeded;
use crate::solver::Solver;
use crate::validate::{self, Settings};

/// Which tree [`StochasticPlanning`] grows.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum Lookahead {
    /// OP-MDP (Buşoniu & Munos 2012): state and chance nodes, a closed-loop plan that reacts
    /// to every successor; the leaf expanded is the optimistic subtree's leaf of largest
    /// `P(x) γ^d`.
    #[default]
    ClosedLoop,
    /// Action sequences valued under their exact state distributions (OLOP of Bubeck & Munos
    /// 2010 with a known model); the leaf expanded is found by descending greedily in `U`.
    OpenLoop,
}

/// Settings of optimistic planning for a stochastic [`FiniteMdp`]: at every step `n`
/// expansions of the optimistic leaf, then `u = argmax_u L(x_0,u)`, the lower bound.
///
/// ```
/// use rlcontrol::prelude::*;
/// use rlcontrol::dp::{ClosedLoop, Lookahead, StochasticPlanning};
/// let robot = rlcontrol::systems::stochastic_cleaning_robot();
/// let planner = StochasticPlanning { expansions: 10, ..StochasticPlanning::default() };
/// let decision = planner.decide(&robot, 2).unwrap();
/// assert_eq!(decision.action, 1); // right, towards the reward of 5
/// assert!(decision.lower[1] <= decision.upper[1] && decision.expansions == 10);
/// // Receding horizon on the true stochastic robot, seeded.
/// let run = planner.solve(&ClosedLoop { system: &robot, initial: 2, steps: 50 }).unwrap();
/// assert!(run.terminated);
/// let open = StochasticPlanning { lookahead: Lookahead::OpenLoop, ..planner };
/// assert_eq!(open.decide(&robot, 4).unwrap().action, 1);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct StochasticPlanning {
    /// Number of expansions `n` per decision (≥ 1).
    pub expansions: usize,
    /// Closed-loop (OP-MDP) or open-loop tree.
    pub lookahead: Lookahead,
    /// Seed of the generator that draws the successors of the controlled model in a closed
    /// loop (planning itself is deterministic).
    pub seed: u64,
}

impl Default for StochasticPlanning {
    fn default() -> Self {
        StochasticPlanning {
            expansions: 100,
            lookahead: Lookahead::ClosedLoop,
            seed: 0,
        }
    }
}

impl Settings for StochasticPlanning {
    fn check(&self) -> Result<()> {
        validate::at_least("expansions", self.expansions, 1)?;
        Ok(())
    }
}

/// One decision of [`StochasticPlanning`]. Bounds are in rescaled rewards (`[0, 1]` per
/// step): a value `V` of the original rewards `[r_min, r_max]` is
/// `(V − r_min/(1−γ))/(r_max − r_min)` here.
#[derive(Debug, Clone, PartialEq)]
pub struct StochasticDecision {
    /// The chosen action index, `argmax_u L(x_0,u)` (ties to the first).
    pub action: usize,
    /// The lower bound `L(x_0,u)` of every root action.
    pub lower: Vec<f64>,
    /// The upper bound `U(x_0,u)` of every root action.
    pub upper: Vec<f64>,
    /// `L(x_0) = max_u L(x_0,u)`: a lower bound of `V*(x_0)` (closed loop) or of the best
    /// sequence's value (open loop).
    pub root_lower: f64,
    /// `U(x_0) = max_u U(x_0,u)`: an upper bound of `V*(x_0)` (closed loop) or of the best
    /// sequence's value (open loop).
    pub root_upper: f64,
    /// Expansions performed (fewer than requested when the optimistic plan became exact).
    pub expansions: usize,
    /// Depth of the deepest state node (closed loop) or sequence (open loop).
    pub depth: usize,
    /// The notes' cost: one evaluation of `f̃` and of `ρ̃` per successor entry read.
    pub evaluations: u64,
}

impl RootValues for StochasticDecision {
    /// The lower bounds `L(x_0, u)`.
    fn root_values(&self) -> &[f64] {
        &self.lower
    }
}

impl StochasticPlanning {
    /// Checks the settings, `γ ∈ [0, 1)` of the model (the bound `1/(1−γ)` needs it),
    /// `state`, and that the tree fits in memory.
    fn check_model(&self, mdp: &FiniteMdp, state: usize) -> Result<()> {
        let settings = self.checked()?;
        validate::gamma("gamma", mdp.gamma())?;
        if state >= mdp.num_states() {
            return Err(Error::setting(
                "state",
                state,
                &format!("a state of the model, below {}", mdp.num_states()),
            ));
        }
        let widest = mdp.row_start.windows(2).map(|w| w[1] - w[0]).max();
        let widest = widest.unwrap_or(0);
        let need = match settings.lookahead {
            // Every expansion adds |U| chance nodes and at most |U| · widest state nodes.
            Lookahead::ClosedLoop => Size::of(settings.expansions, mdp.num_actions())
                .times(std::mem::size_of::<ChanceNode>())
                .plus(
                    Size::of(settings.expansions, mdp.num_actions())
                        .times(widest)
                        .times(std::mem::size_of::<StateNode>()),
                ),
            // |U| sequences per expansion, and a dense scratch distribution.
            Lookahead::OpenLoop => Size::of(settings.expansions, mdp.num_actions())
                .times(std::mem::size_of::<SequenceNode>())
                .plus(Size::of(mdp.num_states(), 16)),
        };
        memory::ensure("expansions", settings.expansions, need)
    }

    /// Plans at `state` with `n` expansions and returns the decision.
    ///
    /// Errors: [`Error::InvalidSetting`] naming `expansions` (0), `gamma` (a model with
    /// `γ = 1`, for which `1/(1−γ)` bounds nothing) or `state` (not a state of the model);
    /// [`Error::TooLarge`] when the tree of `n` expansions cannot fit in memory.
    pub fn decide(&self, mdp: &FiniteMdp, state: usize) -> Result<StochasticDecision> {
        self.check_model(mdp, state)?;
        Ok(self.plan(mdp, state))
    }

    fn plan(&self, mdp: &FiniteMdp, state: usize) -> StochasticDecision {
        match self.lookahead {
            Lookahead::ClosedLoop => closed_loop(mdp, state, self.expansions),
            Lookahead::OpenLoop => open_loop(mdp, state, self.expansions),
        }
    }
}

impl Solver<ClosedLoop<'_, FiniteMdp>> for StochasticPlanning {
    type Output = PlannedTrajectory<usize, StochasticDecision>;

    /// Receding-horizon control of the model itself: plans, applies the chosen action, draws
    /// the successor from `f̃` with the seeded generator, for at most `steps` steps from
    /// `initial`, stopping early at a terminal state. Every applied step is reported as a step
    /// of one trial.
    fn solve_observed(
        &self,
        problem: &ClosedLoop<'_, FiniteMdp>,
        observer: &mut dyn Observer,
    ) -> Result<Self::Output> {
        let mdp = problem.system;
        self.check_model(mdp, problem.initial)?;
        // The seeded generator draws the plant's successors; planning itself draws nothing.
        receding_horizon(
            problem,
            1,
            16 * mdp.num_actions(),
            &mut seeded(self.seed),
            observer,
            |&state| {
                let decision = self.plan(mdp, state);
                (decision.action, decision.evaluations, decision)
            },
        )
    }
}

/// The decision at a terminal root: nothing to plan, every action worth the terminal value.
fn terminal_decision(actions: usize, value: f64) -> StochasticDecision {
    StochasticDecision {
        action: 0,
        lower: vec![value; actions],
        upper: vec![value; actions],
        root_lower: value,
        root_upper: value,
        expansions: 0,
        depth: 0,
        evaluations: 0,
    }
}

/// A node `x` of the closed-loop tree.
struct StateNode {
    state: usize,
    /// `ln f̃(x_parent, u, x)`, for the selection weight.
    log_probability: f64,
    /// Rescaled reward of the edge from the parent, with the terminal value when terminal.
    reward: f64,
    probability: f64,
    /// The parent chance node.
    parent: usize,
    /// Index of the first of the `|U|` chance children; `LEAF` while a leaf.
    children: usize,
    depth: usize,
    lower: f64,
    upper: f64,
    /// `ln max_x P(x|·) γ^{d(x)−d(·)}` over the non-terminal leaves of the optimistic subtree
    /// below (`−∞` when there are none).
    log_weight: f64,
}

/// A node `(x, u)` of the closed-loop tree: its successors are `first .. first + count`.
struct ChanceNode {
    parent: usize,
    first: usize,
    count: usize,
    lower: f64,
    upper: f64,
    log_weight: f64,
}

const LEAF: usize = usize::MAX;

/// OP-MDP: `expansions` expansions of the optimistic subtree's leaf of largest `P(x) γ^d`.
fn closed_loop(mdp: &FiniteMdp, root: usize, expansions: usize) -> StochasticDecision {
    let gamma = mdp.gamma();
    let actions = mdp.num_actions();
    let rescaling = Rescaling::of(mdp);
    let terminal_value = rescaling.terminal_value(gamma);
    if mdp.terminal_states()[root] {
        return terminal_decision(actions, terminal_value);
    }
    let (leaf_upper, log_gamma) = (1.0 / (1.0 - gamma), gamma.ln());
    let mut states = vec![StateNode {
        state: root,
        log_probability: 0.0,
        reward: 0.0,
        probability: 1.0,
        parent: LEAF,
        children: LEAF,
        depth: 0,
        lower: 0.0,
        upper: leaf_upper,
        log_weight: 0.0,
    }];
    let mut chances: Vec<ChanceNode> = Vec::with_capacity(expansions * actions);
    let (mut done, mut depth, mut evaluations) = (0, 0, 0u64);
    let mut scores = vec![0.0; actions.max(1)];
    while done < expansions && states[0].log_weight > f64::NEG_INFINITY {
        // Descend: U-greedy actions, weight-greedy successors.
        let mut i = 0;
        while states[i].children != LEAF {
            let first = states[i].children;
            for (u, score) in scores.iter_mut().enumerate() {
                *score = chances[first + u].upper;
            }
            let c = &chances[first + first_argmax(&scores)];
            let mut best = c.first;
            for j in c.first + 1..c.first + c.count {
                let s = &states[j];
                let b = &states[best];
                if s.log_probability + s.log_weight > b.log_probability + b.log_weight {
                    best = j;
                }
            }
            i = best;
        }
        // Expand: every action, every successor of positive probability.
        let (x, d) = (states[i].state, states[i].depth + 1);
        states[i].children = chances.len();
        for u in 0..actions {
            let row = mdp.row(x, u);
            let first = states.len();
            let parent = chances.len();
            for ((&next, &p), &r) in row.next.iter().zip(row.probability).zip(row.reward) {
                if p <= 0.0 {
                    continue;
                }
                let next = next as usize;
                let terminal = mdp.terminal_states()[next];
                let mut reward = rescaling.reward(r);
                if terminal {
                    reward += gamma * terminal_value;
                }
                states.push(StateNode {
                    state: next,
                    log_probability: p.ln(),
                    reward,
                    probability: p,
                    parent,
                    children: LEAF,
                    depth: d,
                    lower: 0.0,
                    upper: if terminal { 0.0 } else { leaf_upper },
                    log_weight: if terminal { f64::NEG_INFINITY } else { 0.0 },
                });
                evaluations += 2;
            }
            let count = states.len() - first;
            chances.push(ChanceNode {
                parent: i,
                first,
                count,
                lower: 0.0,
                upper: 0.0,
                log_weight: 0.0,
            });
        }
        depth = depth.max(d);
        done += 1;
        // Update the bounds and weights from the expanded node to the root.
        let mut j = i;
        loop {
            let first = states[j].children;
            for node in &mut chances[first..first + actions] {
                let (mut lower, mut upper, mut log_weight) = (0.0, 0.0, f64::NEG_INFINITY);
                for s in &states[node.first..node.first + node.count] {
                    lower += s.probability * (s.reward + gamma * s.lower);
                    upper += s.probability * (s.reward + gamma * s.upper);
                    log_weight = log_weight.max(s.log_probability + s.log_weight);
                }
                node.lower = lower;
                node.upper = upper;
                node.log_weight = log_gamma + log_weight;
            }
            for (u, score) in scores.iter_mut().enumerate() {
                *score = chances[first + u].upper;
            }
            let optimistic = &chances[first + first_argmax(&scores)];
            let log_weight = optimistic.log_weight;
            let lower = chances[first..first + actions]
                .iter()
                .fold(f64::NEG_INFINITY, |m, c| m.max(c.lower));
            let upper = optimistic.upper;
            let node = &mut states[j];
            (node.lower, node.upper, node.log_weight) = (lower, upper, log_weight);
            if j == 0 {
                break;
            }
            j = chances[states[j].parent].parent;
        }
    }
    let children = &chances[..actions.min(chances.len())];
    let lower: Vec<f64> = children.iter().map(|c| c.lower).collect();
    let upper: Vec<f64> = children.iter().map(|c| c.upper).collect();
    StochasticDecision {
        action: first_argmax(&lower),
        lower,
        upper,
        root_lower: states[0].lower,
        root_upper: states[0].upper,
        expansions: done,
        depth,
        evaluations,
    }
}

/// A node `u_0 … u_{d−1}` of the open-loop tree.
struct SequenceNode {
    /// Index of the first of the `|U|` children; `LEAF` while a leaf.
    children: usize,
    parent: usize,
    depth: usize,
    /// Expected rescaled reward of the last action, with the value of the probability
    /// absorbed by terminal states at that step.
    reward: f64,
    /// The distribution of the non-terminal states after the sequence, sorted by state
    /// (emptied once the node is expanded).
    distribution: Vec<(u32, f64)>,
    lower: f64,
    upper: f64,
}

/// Open-loop optimistic planning over action sequences with exact state distributions.
fn open_loop(mdp: &FiniteMdp, root: usize, expansions: usize) -> StochasticDecision {
    let gamma = mdp.gamma();
    let actions = mdp.num_actions();
    let rescaling = Rescaling::of(mdp);
    let terminal_value = rescaling.terminal_value(gamma);
    if mdp.terminal_states()[root] {
        return terminal_decision(actions, terminal_value);
    }
    let leaf_upper = 1.0 / (1.0 - gamma);
    let mut nodes = vec![SequenceNode {
        children: LEAF,
        parent: LEAF,
        depth: 0,
        reward: 0.0,
        distribution: vec![(root as u32, 1.0)],
        lower: 0.0,
        upper: leaf_upper,
    }];
    nodes.reserve(expansions * actions);
    let mut scratch = vec![0.0; mdp.num_states()];
    let mut touched: Vec<u32> = Vec::new();
    let (mut done, mut depth, mut evaluations) = (0, 0, 0u64);
    let mut scores = vec![0.0; actions.max(1)];
    while done < expansions {
        let mut i = 0;
        while nodes[i].children != LEAF {
            let first = nodes[i].children;
            for (u, score) in scores.iter_mut().enumerate() {
                let c = &nodes[first + u];
                *score = c.reward + gamma * c.upper;
            }
            i = first + first_argmax(&scores);
        }
        if nodes[i].distribution.is_empty() {
            // Every path of the best sequence has ended: its value is exact.
            break;
        }
        let distribution = std::mem::take(&mut nodes[i].distribution);
        let d = nodes[i].depth + 1;
        nodes[i].children = nodes.len();
        for u in 0..actions {
            let (mut reward, mut absorbed) = (0.0, 0.0);
            for &(x, q) in &distribution {
                let row = mdp.row(x as usize, u);
                for ((&next, &p), &r) in row.next.iter().zip(row.probability).zip(row.reward) {
                    if p <= 0.0 {
                        continue;
                    }
                    evaluations += 2;
                    let mass = q * p;
                    reward += mass * rescaling.reward(r);
                    if mdp.terminal_states()[next as usize] {
                        absorbed += mass;
                    } else {
                        if scratch[next as usize] == 0.0 {
                            touched.push(next);
                        }
                        scratch[next as usize] += mass;
                    }
                }
            }
            if absorbed > 0.0 {
                reward += gamma * terminal_value * absorbed;
            }
            touched.sort_unstable();
            touched.dedup();
            let next: Vec<(u32, f64)> = touched
                .drain(..)
                .map(|x| (x, std::mem::take(&mut scratch[x as usize])))
                .filter(|&(_, q)| q > 0.0)
                .collect();
            let remaining: f64 = next.iter().map(|&(_, q)| q).sum();
            nodes.push(SequenceNode {
                children: LEAF,
                parent: i,
                depth: d,
                reward,
                upper: if next.is_empty() {
                    0.0
                } else {
                    remaining * leaf_upper
                },
                distribution: next,
                lower: 0.0,
            });
        }
        depth = depth.max(d);
        done += 1;
        let mut j = i;
        loop {
            let first = nodes[j].children;
            let (mut lower, mut upper) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
            for c in &nodes[first..first + actions] {
                lower = lower.max(c.reward + gamma * c.lower);
                upper = upper.max(c.reward + gamma * c.upper);
            }
            (nodes[j].lower, nodes[j].upper) = (lower, upper);
            if j == 0 {
                break;
            }
            j = nodes[j].parent;
        }
    }
    let (lower, upper): (Vec<f64>, Vec<f64>) = match nodes[0].children {
        LEAF => (vec![0.0; actions], vec![leaf_upper; actions]),
        first => nodes[first..first + actions]
            .iter()
            .map(|c| (c.reward + gamma * c.lower, c.reward + gamma * c.upper))
            .unzip(),
    };
    StochasticDecision {
        action: first_argmax(&lower),
        lower,
        upper,
        root_lower: nodes[0].lower,
        root_upper: nodes[0].upper,
        expansions: done,
        depth,
        evaluations,
    }
}
