//! Eligibility traces: Q(λ) (Alg. 6.1) and SARSA(λ) (Alg. 6.2).
//!
//! Each step computes the TD error `δ` (Q-learning's for Q(λ), SARSA's for SARSA(λ)), sets
//! the trace of the current pair (`e ← 1` replacing, `e ← e + 1` accumulating), updates every
//! pair by `Q(x,u) += α δ e(x,u)`, then decays all traces by `γλ`. Watkins' Q(λ) instead
//! clears all traces when the next action is exploratory (not greedy); the reset is optional.
//! Traces are cleared at the start of each episode. Only traces above a threshold are kept,
//! in a sparse list, so a step costs the number of live traces, never `|X||U|`. With `λ = 0`
//! the methods are exactly Q-learning and SARSA.

use serde::{Deserialize, Serialize};

use super::core::TabularCore;
use crate::error::{Error, Result};
use crate::explore::{Exploration, Schedule};
use crate::learning::{Agent, TabularAgent};
use crate::mdp::{FiniteMdp, Transition};
use crate::tabular::QTable;

/// How the trace of the visited pair is set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TraceKind {
    /// `e(x,u) ← 1`.
    #[default]
    Replacing,
    /// `e(x,u) ← e(x,u) + 1`.
    Accumulating,
}

/// Traces below this are dropped by default.
pub const TRACE_THRESHOLD: f64 = 1e-8;

/// The non-negligible traces, as a list of `(pair, e)` with an index from pair to position.
#[derive(Debug, Clone)]
pub struct SparseTraces {
    entries: Vec<(u32, f64)>,
    slot: Vec<u32>,
    threshold: f64,
}

const NONE: u32 = u32::MAX;

impl SparseTraces {
    /// Empty traces over `pairs` state-action pairs, dropping values below `threshold`.
    pub fn new(pairs: usize, threshold: f64) -> Self {
        SparseTraces {
            entries: Vec::new(),
            slot: vec![NONE; pairs],
            threshold,
        }
    }

    /// Sets the trace of `pair` (replacing: to 1; accumulating: adds 1).
    pub fn visit(&mut self, pair: usize, kind: TraceKind) {
        match self.slot[pair] {
            NONE => {
                self.slot[pair] = self.entries.len() as u32;
                self.entries.push((pair as u32, 1.0));
            }
            i => {
                let e = &mut self.entries[i as usize].1;
                *e = match kind {
                    TraceKind::Replacing => 1.0,
                    TraceKind::Accumulating => *e + 1.0,
                };
            }
        }
    }

    /// Adds `value` to the trace of `pair` (`e ← e + value`): the trace vector over the
    /// parameters of an approximator, `e ← γλ e + φ(x,u)`.
    pub fn add(&mut self, pair: usize, value: f64) {
        match self.slot[pair] {
            NONE => {
                self.slot[pair] = self.entries.len() as u32;
                self.entries.push((pair as u32, value));
            }
            i => self.entries[i as usize].1 += value,
        }
    }

    /// Multiplies every trace by `factor`, dropping those that fall below the threshold.
    pub fn decay(&mut self, factor: f64) {
        let mut i = 0;
        while i < self.entries.len() {
            let e = &mut self.entries[i].1;
            *e *= factor;
            if e.abs() < self.threshold {
                let (pair, _) = self.entries.swap_remove(i);
                self.slot[pair as usize] = NONE;
                if let Some(&(moved, _)) = self.entries.get(i) {
                    self.slot[moved as usize] = i as u32;
                }
            } else {
                i += 1;
            }
        }
    }

    /// Clears every trace.
    pub fn clear(&mut self) {
        for &(pair, _) in &self.entries {
            self.slot[pair as usize] = NONE;
        }
        self.entries.clear();
    }

    /// The live `(pair, e)` entries, in no particular order.
    pub fn entries(&self) -> &[(u32, f64)] {
        &self.entries
    }

    /// The trace of `pair` (0 when not kept).
    pub fn get(&self, pair: usize) -> f64 {
        match self.slot[pair] {
            NONE => 0.0,
            i => self.entries[i as usize].1,
        }
    }
}

fn check_lambda(lambda: f64, threshold: f64) -> Result<()> {
    if !(lambda.is_finite() && (0.0..=1.0).contains(&lambda)) {
        return Err(Error::setting("lambda", lambda, "a number in [0, 1]"));
    }
    if !(threshold.is_finite() && threshold >= 0.0) {
        return Err(Error::setting(
            "trace_threshold",
            threshold,
            "a finite number ≥ 0",
        ));
    }
    Ok(())
}

fn default_threshold() -> f64 {
    TRACE_THRESHOLD
}

fn yes() -> bool {
    true
}

/// Settings of Watkins' Q(λ).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QLambda {
    /// Learning-rate schedule.
    pub alpha: Schedule,
    /// How actions are chosen.
    pub exploration: Exploration,
    /// Trace decay `λ ∈ [0, 1]`.
    pub lambda: f64,
    /// Replacing (the notes' choice) or accumulating traces.
    #[serde(default)]
    pub traces: TraceKind,
    /// Clear the traces after an exploratory action (Watkins).
    #[serde(default = "yes")]
    pub watkins_reset: bool,
    /// Traces below this are dropped.
    #[serde(default = "default_threshold")]
    pub trace_threshold: f64,
    /// Initial value of `Q` in non-terminal states.
    #[serde(default)]
    pub initial_q: f64,
}

impl QLambda {
    /// A learner for `mdp` with its generator seeded by `seed`.
    pub fn agent(&self, mdp: &FiniteMdp, seed: u64) -> Result<QLambdaAgent> {
        check_lambda(self.lambda, self.trace_threshold)?;
        Ok(QLambdaAgent {
            core: TabularCore::new(mdp, self.alpha, self.exploration, self.initial_q, seed)?,
            traces: SparseTraces::new(mdp.num_states() * mdp.num_actions(), self.trace_threshold),
            settings: *self,
            pending: None,
        })
    }
}

/// A running Q(λ) learner.
#[derive(Debug, Clone)]
pub struct QLambdaAgent {
    core: TabularCore,
    traces: SparseTraces,
    settings: QLambda,
    pending: Option<(usize, usize)>,
}

impl QLambdaAgent {
    /// The current traces.
    pub fn traces(&self) -> &SparseTraces {
        &self.traces
    }
}

/// `Q += α δ e` for every live trace.
fn apply(core: &mut TabularCore, traces: &SparseTraces, alpha: f64, delta: f64) {
    let values = core.q.values_mut();
    for &(pair, e) in traces.entries() {
        values[pair as usize] += alpha * delta * e;
    }
}

impl Agent<usize, usize> for QLambdaAgent {
    fn act(&mut self, state: &usize) -> usize {
        match self.pending.take() {
            Some((x, u)) if x == *state => u,
            _ => self.core.choose(*state).action,
        }
    }

    fn observe(&mut self, t: &Transition<usize, usize>) {
        let actions = self.core.q.num_actions();
        let alpha = self.core.alpha(t.state, t.action);
        let target = self.core.max_target(t.reward, t.next_state, t.terminated);
        let delta = target - self.core.q.get(t.state, t.action);
        self.traces
            .visit(t.state * actions + t.action, self.settings.traces);
        apply(&mut self.core, &self.traces, alpha, delta);
        self.core.steps += 1;
        if t.episode_ends() {
            self.traces.clear();
            self.pending = None;
            return;
        }
        // The next action is chosen after the update, as Q-learning would choose it.
        let choice = self.core.choose(t.next_state);
        self.pending = Some((t.next_state, choice.action));
        if self.settings.watkins_reset && !choice.greedy {
            self.traces.clear();
        } else {
            self.traces.decay(self.core.gamma * self.settings.lambda);
        }
    }

    fn end_trial(&mut self) {
        self.core.trials += 1;
        self.traces.clear();
        self.pending = None;
    }
}

impl TabularAgent for QLambdaAgent {
    fn q(&self) -> &QTable {
        &self.core.q
    }
}

/// Settings of SARSA(λ).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SarsaLambda {
    /// Learning-rate schedule.
    pub alpha: Schedule,
    /// How actions are chosen.
    pub exploration: Exploration,
    /// Trace decay `λ ∈ [0, 1]`.
    pub lambda: f64,
    /// Replacing (the notes' choice) or accumulating traces.
    #[serde(default)]
    pub traces: TraceKind,
    /// Traces below this are dropped.
    #[serde(default = "default_threshold")]
    pub trace_threshold: f64,
    /// Initial value of `Q` in non-terminal states.
    #[serde(default)]
    pub initial_q: f64,
}

impl SarsaLambda {
    /// A learner for `mdp` with its generator seeded by `seed`.
    pub fn agent(&self, mdp: &FiniteMdp, seed: u64) -> Result<SarsaLambdaAgent> {
        check_lambda(self.lambda, self.trace_threshold)?;
        Ok(SarsaLambdaAgent {
            core: TabularCore::new(mdp, self.alpha, self.exploration, self.initial_q, seed)?,
            traces: SparseTraces::new(mdp.num_states() * mdp.num_actions(), self.trace_threshold),
            settings: *self,
            pending: None,
        })
    }
}

/// A running SARSA(λ) learner.
#[derive(Debug, Clone)]
pub struct SarsaLambdaAgent {
    core: TabularCore,
    traces: SparseTraces,
    settings: SarsaLambda,
    pending: Option<(usize, usize)>,
}

impl SarsaLambdaAgent {
    /// The current traces.
    pub fn traces(&self) -> &SparseTraces {
        &self.traces
    }
}

impl Agent<usize, usize> for SarsaLambdaAgent {
    fn act(&mut self, state: &usize) -> usize {
        match self.pending.take() {
            Some((x, u)) if x == *state => u,
            _ => self.core.choose(*state).action,
        }
    }

    fn observe(&mut self, t: &Transition<usize, usize>) {
        let actions = self.core.q.num_actions();
        let next_action = (!t.terminated).then(|| self.core.choose(t.next_state).action);
        let alpha = self.core.alpha(t.state, t.action);
        let target = self
            .core
            .action_target(t.reward, t.next_state, next_action, t.terminated);
        let delta = target - self.core.q.get(t.state, t.action);
        self.traces
            .visit(t.state * actions + t.action, self.settings.traces);
        apply(&mut self.core, &self.traces, alpha, delta);
        self.core.steps += 1;
        if t.episode_ends() {
            self.traces.clear();
            self.pending = None;
        } else {
            self.traces.decay(self.core.gamma * self.settings.lambda);
            self.pending = next_action.map(|u| (t.next_state, u));
        }
    }

    fn end_trial(&mut self) {
        self.core.trials += 1;
        self.traces.clear();
        self.pending = None;
    }
}

impl TabularAgent for SarsaLambdaAgent {
    fn q(&self) -> &QTable {
        &self.core.q
    }
}
