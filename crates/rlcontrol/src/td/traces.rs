//! Eligibility traces: Q(λ) (Alg. 6.1; approximate, Alg. 10.1) and SARSA(λ) (Alg. 6.2).
//!
//! Each step computes the TD error `δ` (Q-learning's for Q(λ), SARSA's for SARSA(λ)), sets
//! the trace of the current pair or parameters (`e ← ∇_θ Q(x,u)` replacing — `e ← 1` on a
//! table —, `e ← e + ∇_θ Q(x,u)` accumulating — `e ← γλe + φ(x,u)` with an approximator),
//! updates the parameters by `θ += α δ e`, then decays all traces by `γλ`. Watkins' Q(λ)
//! instead clears all traces when the next action is exploratory (not greedy); the reset is
//! optional, by default on a table (Alg. 6.1) and off with an approximator (Alg. 10.1 has
//! none). Traces are cleared at the start of each episode. Only traces above a threshold
//! are kept, in a sparse list, so a step costs the number of live traces, never the number
//! of parameters. With `λ = 0` the methods are exactly Q-learning and SARSA.

use std::borrow::Borrow;

use serde::{Deserialize, Serialize};

use super::ActionValues;
use super::core::{TdCore, check_common};
use super::q_learning::{default_alpha, default_exploration, initial_table, view};
use super::sarsa::Pending;
use crate::error::Result;
use crate::explore::{Choice, Exploration, Schedule};
use crate::learning::{Agent, TabularAgent};
use crate::mdp::{FiniteMdp, Transition};
use crate::tabular::QTable;
use crate::validate::{self, Settings};

/// How the trace of the visited pair is set.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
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
        self.mark(pair, 1.0, kind);
    }

    /// Adds `value` to the trace of `pair` (`e ← e + value`): the trace vector over the
    /// parameters of an approximator, `e ← γλ e + φ(x,u)`.
    pub fn add(&mut self, pair: usize, value: f64) {
        self.mark(pair, value, TraceKind::Accumulating);
    }

    /// Marks parameter `index` with the gradient entry `value`: `e ← value` (replacing) or
    /// `e ← e + value` (accumulating). With a table's gradient (`value = 1`) this is
    /// [`SparseTraces::visit`].
    pub fn mark(&mut self, index: usize, value: f64, kind: TraceKind) {
        match self.slot[index] {
            NONE => {
                self.slot[index] = self.entries.len() as u32;
                self.entries.push((index as u32, value));
            }
            i => {
                let e = &mut self.entries[i as usize].1;
                *e = match kind {
                    TraceKind::Replacing => value,
                    TraceKind::Accumulating => *e + value,
                };
            }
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

fn check_traces(lambda: f64, threshold: f64) -> Result<()> {
    validate::unit_interval("lambda", lambda)?;
    validate::tolerance("trace_threshold", threshold)?;
    Ok(())
}

fn default_threshold() -> f64 {
    TRACE_THRESHOLD
}

fn default_lambda() -> f64 {
    0.9
}

/// Traces over the parameters of `q` and the state of a trial in progress.
#[derive(Debug, Clone)]
struct TraceState<S: ?Sized + ToOwned<Owned: Clone + std::fmt::Debug>> {
    traces: SparseTraces,
    kind: TraceKind,
    decay: f64,
    pending: Pending<S>,
}

impl<S: ?Sized + ToOwned<Owned: Clone + std::fmt::Debug> + PartialEq> TraceState<S> {
    fn new<Q: ActionValues<State = S>>(
        q: &Q,
        kind: Option<TraceKind>,
        gamma: f64,
        lambda: f64,
        threshold: f64,
    ) -> Self {
        TraceState {
            traces: SparseTraces::new(q.parameters().len(), threshold),
            kind: kind.unwrap_or_else(|| q.default_traces()),
            decay: gamma * lambda,
            pending: Pending::default(),
        }
    }

    /// Marks the gradient of the visited pair and applies `θ += α δ e`.
    fn apply<Q: ActionValues<State = S>>(&mut self, core: &mut TdCore<Q>, alpha: f64, delta: f64) {
        for (i, g) in core.gradient.iter() {
            self.traces.mark(i, g, self.kind);
        }
        let theta = core.q.parameters_mut();
        for &(i, e) in self.traces.entries() {
            theta[i as usize] += alpha * delta * e;
        }
    }

    fn end_episode(&mut self) {
        self.traces.clear();
        self.pending.clear();
    }
}

/// Settings of Watkins' Q(λ) (Alg. 6.1; approximate, Alg. 10.1): Q-learning's
/// `δ = r + γ max_u' Q(x',u') − Q(x,u)`, `θ += α δ e`, traces decayed by `γλ`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct QLambda {
    /// Learning-rate schedule `α_k ∈ [0, 1]`.
    #[serde(default = "default_alpha")]
    pub alpha: Schedule,
    /// How actions are chosen.
    #[serde(default = "default_exploration")]
    pub exploration: Exploration,
    /// Trace decay `λ ∈ [0, 1]`.
    #[serde(default = "default_lambda")]
    pub lambda: f64,
    /// Replacing or accumulating traces; `None`: the literature's choice for the function —
    /// replacing on a table (Alg. 6.1), accumulating with an approximator (Alg. 10.1).
    #[serde(default)]
    pub traces: Option<TraceKind>,
    /// Clear the traces after an exploratory action (Watkins); `None`: the literature's choice
    /// for the function — yes on a table (Alg. 6.1), no with an approximator (Alg. 10.1, whose
    /// trace `e ← γλe + φ(x,u)` is never cut).
    #[serde(default)]
    pub watkins_reset: Option<bool>,
    /// Traces below this (≥ 0) are dropped.
    #[serde(default = "default_threshold")]
    pub trace_threshold: f64,
    /// Initial value of `Q` in non-terminal states (tables).
    #[serde(default)]
    pub initial_q: f64,
}

impl Default for QLambda {
    fn default() -> Self {
        QLambda {
            alpha: default_alpha(),
            exploration: default_exploration(),
            lambda: default_lambda(),
            traces: None,
            watkins_reset: None,
            trace_threshold: TRACE_THRESHOLD,
            initial_q: 0.0,
        }
    }
}

impl Settings for QLambda {
    fn check(&self) -> Result<()> {
        check_common(&self.alpha, &self.exploration, self.initial_q)?;
        check_traces(self.lambda, self.trace_threshold)?;
        Ok(())
    }
}

impl QLambda {
    /// A tabular learner for `mdp` with its generator seeded by `seed`.
    pub fn agent(&self, mdp: &FiniteMdp, seed: u64) -> Result<QLambdaAgent> {
        self.agent_with(initial_table(mdp, self.initial_q)?, mdp.gamma(), seed)
    }

    /// A learner updating `q` (a Q-table or a linear approximator) with discount `gamma`.
    pub fn agent_with<Q: ActionValues>(
        &self,
        q: Q,
        gamma: f64,
        seed: u64,
    ) -> Result<QLambdaAgent<Q>> {
        let settings = self.checked()?;
        let traces = TraceState::new(
            &q,
            settings.traces,
            gamma,
            settings.lambda,
            settings.trace_threshold,
        );
        let watkins_reset = self
            .watkins_reset
            .unwrap_or_else(|| q.default_watkins_reset());
        Ok(QLambdaAgent {
            core: TdCore::new(q, gamma, settings.alpha, settings.exploration, seed)?,
            traces,
            watkins_reset,
        })
    }
}

/// A running Q(λ) learner.
#[derive(Debug, Clone)]
pub struct QLambdaAgent<Q: ActionValues = QTable> {
    core: TdCore<Q>,
    traces: TraceState<Q::State>,
    watkins_reset: bool,
}

impl<Q: ActionValues> QLambdaAgent<Q> {
    /// Ends the current trial (counts it, clears what a trial keeps); what
    /// [`Agent::end_trial`] does, callable without naming the state type.
    pub fn end_trial(&mut self) {
        self.core.trials += 1;
        self.traces.end_episode();
    }

    /// The current traces.
    pub fn traces(&self) -> &SparseTraces {
        &self.traces.traces
    }

    /// The current action-value function.
    pub fn q(&self) -> &Q {
        &self.core.q
    }

    /// The update of one transition (Q-learning's error, all traces); at the end of an
    /// episode the traces are cleared.
    pub(crate) fn learn(&mut self, t: &Transition<&Q::State, usize>) {
        let alpha = self.core.alpha(t.state, t.action);
        let target = self.core.max_target(t.reward, t.next_state, t.terminated);
        let delta = self.core.error(t.state, t.action, target);
        self.traces.apply(&mut self.core, alpha, delta);
        self.core.steps += 1;
        if t.episode_ends() {
            self.traces.end_episode();
        }
    }

    /// After the update of a transition that did not end the episode: `next` is the action
    /// applied in the next state; exploratory (not greedy) it cuts the traces (Watkins),
    /// otherwise they decay by `γλ`.
    pub(crate) fn continue_with(&mut self, next_state: &Q::State, next: Choice) {
        self.traces.pending.set(next_state, next.action);
        if self.watkins_reset && !next.greedy {
            self.traces.traces.clear();
        } else {
            let decay = self.traces.decay;
            self.traces.traces.decay(decay);
        }
    }
}

impl<Q: ActionValues, X: Borrow<Q::State>> Agent<X, usize> for QLambdaAgent<Q> {
    fn act(&mut self, state: &X) -> usize {
        let state = state.borrow();
        match self.traces.pending.take(state) {
            Some(u) => u,
            None => self.core.choose(state).action,
        }
    }

    fn observe(&mut self, t: &Transition<X, usize>) {
        let t = view(t);
        self.learn(&t);
        if !t.episode_ends() {
            // The next action is chosen after the update, as Q-learning would choose it.
            let choice = self.core.choose(t.next_state);
            self.continue_with(t.next_state, choice);
        }
    }

    fn end_trial(&mut self) {
        QLambdaAgent::end_trial(self);
    }
}

impl TabularAgent for QLambdaAgent {
    fn q(&self) -> &QTable {
        &self.core.q
    }
}

/// Settings of SARSA(λ) (Alg. 6.2): SARSA's `δ = r + γ Q(x',u') − Q(x,u)`, `θ += α δ e`,
/// traces decayed by `γλ`, no reset.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SarsaLambda {
    /// Learning-rate schedule `α_k ∈ [0, 1]`.
    #[serde(default = "default_alpha")]
    pub alpha: Schedule,
    /// How actions are chosen.
    #[serde(default = "default_exploration")]
    pub exploration: Exploration,
    /// Trace decay `λ ∈ [0, 1]`.
    #[serde(default = "default_lambda")]
    pub lambda: f64,
    /// Replacing or accumulating traces; `None`: replacing on a table, accumulating with an
    /// approximator.
    #[serde(default)]
    pub traces: Option<TraceKind>,
    /// Traces below this (≥ 0) are dropped.
    #[serde(default = "default_threshold")]
    pub trace_threshold: f64,
    /// Initial value of `Q` in non-terminal states (tables).
    #[serde(default)]
    pub initial_q: f64,
}

impl Default for SarsaLambda {
    fn default() -> Self {
        SarsaLambda {
            alpha: default_alpha(),
            exploration: default_exploration(),
            lambda: default_lambda(),
            traces: None,
            trace_threshold: TRACE_THRESHOLD,
            initial_q: 0.0,
        }
    }
}

impl Settings for SarsaLambda {
    fn check(&self) -> Result<()> {
        check_common(&self.alpha, &self.exploration, self.initial_q)?;
        check_traces(self.lambda, self.trace_threshold)?;
        Ok(())
    }
}

impl SarsaLambda {
    /// A tabular learner for `mdp` with its generator seeded by `seed`.
    pub fn agent(&self, mdp: &FiniteMdp, seed: u64) -> Result<SarsaLambdaAgent> {
        self.agent_with(initial_table(mdp, self.initial_q)?, mdp.gamma(), seed)
    }

    /// A learner updating `q` (a Q-table or a linear approximator) with discount `gamma`.
    pub fn agent_with<Q: ActionValues>(
        &self,
        q: Q,
        gamma: f64,
        seed: u64,
    ) -> Result<SarsaLambdaAgent<Q>> {
        let settings = self.checked()?;
        let traces = TraceState::new(
            &q,
            settings.traces,
            gamma,
            settings.lambda,
            settings.trace_threshold,
        );
        Ok(SarsaLambdaAgent {
            core: TdCore::new(q, gamma, settings.alpha, settings.exploration, seed)?,
            traces,
        })
    }
}

/// A running SARSA(λ) learner.
#[derive(Debug, Clone)]
pub struct SarsaLambdaAgent<Q: ActionValues = QTable> {
    core: TdCore<Q>,
    traces: TraceState<Q::State>,
}

impl<Q: ActionValues> SarsaLambdaAgent<Q> {
    /// Ends the current trial (counts it, clears what a trial keeps); what
    /// [`Agent::end_trial`] does, callable without naming the state type.
    pub fn end_trial(&mut self) {
        self.core.trials += 1;
        self.traces.end_episode();
    }

    /// The current traces.
    pub fn traces(&self) -> &SparseTraces {
        &self.traces.traces
    }

    /// The current action-value function.
    pub fn q(&self) -> &Q {
        &self.core.q
    }

    /// The update of one transition with the next action `u'` (`None` at a terminal next
    /// state); at the end of an episode the traces are cleared, otherwise they decay.
    pub(crate) fn learn(&mut self, t: &Transition<&Q::State, usize>, next_action: Option<usize>) {
        let alpha = self.core.alpha(t.state, t.action);
        let target = self
            .core
            .action_target(t.reward, t.next_state, next_action, t.terminated);
        let delta = self.core.error(t.state, t.action, target);
        self.traces.apply(&mut self.core, alpha, delta);
        self.core.steps += 1;
        if t.episode_ends() {
            self.traces.end_episode();
        } else {
            let decay = self.traces.decay;
            self.traces.traces.decay(decay);
            match next_action {
                Some(u) => self.traces.pending.set(t.next_state, u),
                None => self.traces.pending.clear(),
            }
        }
    }
}

impl<Q: ActionValues, X: Borrow<Q::State>> Agent<X, usize> for SarsaLambdaAgent<Q> {
    fn act(&mut self, state: &X) -> usize {
        let state = state.borrow();
        match self.traces.pending.take(state) {
            Some(u) => u,
            None => self.core.choose(state).action,
        }
    }

    fn observe(&mut self, t: &Transition<X, usize>) {
        let t = view(t);
        let next_action = (!t.terminated).then(|| self.core.choose(t.next_state).action);
        self.learn(&t, next_action);
    }

    fn end_trial(&mut self) {
        SarsaLambdaAgent::end_trial(self);
    }
}

impl TabularAgent for SarsaLambdaAgent {
    fn q(&self) -> &QTable {
        &self.core.q
    }
}

impl crate::learning::TabularLearner for QLambda {
    type Agent = QLambdaAgent;

    fn tabular_agent(&self, mdp: &FiniteMdp, seed: u64) -> Result<QLambdaAgent> {
        self.agent(mdp, seed)
    }
}

impl crate::learning::TabularLearner for SarsaLambda {
    type Agent = SarsaLambdaAgent;

    fn tabular_agent(&self, mdp: &FiniteMdp, seed: u64) -> Result<SarsaLambdaAgent> {
        self.agent(mdp, seed)
    }
}
