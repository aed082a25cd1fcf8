//! Approximate Dyna-Q with a learned generalizing model (Sutton 1990; online approximate RL
//! of Buşoniu, Babuška, De Schutter & Ernst 2010, chapter 9 of the notes): approximate
//! Q-learning (Alg. 9.1) on each real transition,
//! `θ ← θ + α [r + γ max_u' φ(x',u')ᵀθ − φ(x,u)ᵀθ] φ(x,u)`,
//! then `N` simulated updates with the same rule on transitions predicted by a model learned
//! from the real ones ([`TransitionModel`]: local linear regression or per-action linear
//! least squares).
//!
//! A simulated update draws a stored real state `x` uniformly, an action `u` uniformly from
//! all actions ([`PlanningActions::Uniform`], the default: a generalizing model predicts pairs
//! never tried, which is what it adds over replaying the samples) or the action taken there
//! ([`PlanningActions::Taken`]), predicts `(x', r, terminal)` (the next state clipped to the
//! state box) and applies the update with the current `α` without counting a visit. An action
//! without samples in the model yields no update. With `N = 0` the learner is approximate
//! Q-learning bit for bit (and stores nothing). The planning loop allocates nothing once the
//! buffers have grown; the memory grows by one sample per real step (the LLR model's trees are
//! rebuilt as it grows by a quarter). With the `llr` model, K = 1 and
//! [`PlanningActions::Taken`], the simulated updates are random experience replay
//! ([`ExperienceReplay`](super::ExperienceReplay) with `order = random`) bit for bit as long as
//! the trees hold every stored sample.

mod model;

use std::borrow::Borrow;

use rand::RngExt;
use serde::{Deserialize, Serialize};

pub use model::{LearnedModel, Prediction, TransitionModel};

use super::ActionValues;
use super::core::{TdCore, check_common};
use super::q_learning::{default_alpha, default_exploration, view};
use crate::error::Result;
use crate::explore::{Exploration, Schedule};
use crate::learning::Agent;
use crate::mdp::Transition;
use crate::validate::{self, Settings};

/// Which action a simulated update of approximate Dyna uses at the drawn state.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum PlanningActions {
    /// An action drawn uniformly from all discrete actions.
    #[default]
    Uniform,
    /// The action taken in the drawn real sample.
    Taken,
}

fn default_planning_steps() -> usize {
    10
}

fn default_neighbours() -> usize {
    5
}

/// Settings of approximate Dyna-Q with a learned generalizing model: approximate Q-learning
/// (Alg. 9.1), `θ ← θ + α [r + γ max_u' φ(x',u')ᵀθ − φ(x,u)ᵀθ] φ(x,u)`, on every real
/// transition, then `planning_steps` updates of the same rule on model-predicted transitions
/// from stored states.
///
/// A simulated update draws a stored real state `x` uniformly, an action `u` by
/// [`planning_actions`](ApproxDyna::planning_actions), predicts `(x', r, terminal)` with the
/// [`TransitionModel`] (the next state clipped to the state box) and applies the update with the
/// current `α` without counting a visit; an action without samples in the model yields no
/// update. With `planning_steps = 0` the learner is approximate Q-learning bit for bit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ApproxDyna {
    /// Learning-rate schedule (simulated updates use the current value without counting visits).
    #[serde(default = "default_alpha")]
    pub alpha: Schedule,
    /// How actions are chosen.
    #[serde(default = "default_exploration")]
    pub exploration: Exploration,
    /// `N`: simulated updates per real step (0: approximate Q-learning).
    #[serde(default = "default_planning_steps")]
    pub planning_steps: usize,
    /// The learned model: local linear regression (`llr`) or per-action linear least squares
    /// (`linear`).
    #[serde(default)]
    pub model: LearnedModel,
    /// K: nearest stored samples of each local fit of the `llr` model (at least 1).
    #[serde(default = "default_neighbours")]
    pub neighbours: usize,
    /// The action of a simulated update: uniform over all actions, or the one taken there.
    #[serde(default)]
    pub planning_actions: PlanningActions,
}

impl Default for ApproxDyna {
    fn default() -> Self {
        ApproxDyna {
            alpha: default_alpha(),
            exploration: default_exploration(),
            planning_steps: default_planning_steps(),
            model: LearnedModel::default(),
            neighbours: default_neighbours(),
            planning_actions: PlanningActions::default(),
        }
    }
}

impl Settings for ApproxDyna {
    fn check(&self) -> Result<()> {
        check_common(&self.alpha, &self.exploration, 0.0)?;
        validate::at_least("neighbours", self.neighbours, 1)?;
        // Each real step runs this many model updates, with no report in between.
        validate::count_between(
            "planning_steps",
            self.planning_steps,
            0,
            crate::td::MAX_PLANNING_STEPS,
        )?;
        Ok(())
    }
}

impl ApproxDyna {
    /// A learner updating `q` (a linear approximator over continuous states) with discount
    /// `gamma`, its model over the state box `[low, high]`, its generator seeded by `seed`.
    pub fn agent_with<Q: ActionValues<State = [f64]>>(
        &self,
        q: Q,
        gamma: f64,
        low: &[f64],
        high: &[f64],
        seed: u64,
    ) -> Result<ApproxDynaAgent<Q>> {
        let settings = self.checked()?;
        let actions = q.num_actions();
        let model = TransitionModel::new(settings.model, settings.neighbours, low, high, actions)?;
        Ok(ApproxDynaAgent {
            core: TdCore::new(q, gamma, settings.alpha, settings.exploration, seed)?,
            settings: *self,
            model,
            state: vec![0.0; low.len()],
            next_state: vec![0.0; low.len()],
            simulated: 0,
        })
    }
}

/// A running approximate Dyna-Q learner.
#[derive(Debug, Clone)]
pub struct ApproxDynaAgent<Q: ActionValues<State = [f64]>> {
    core: TdCore<Q>,
    settings: ApproxDyna,
    model: TransitionModel,
    /// The drawn state and the predicted next state of a simulated update.
    state: Vec<f64>,
    next_state: Vec<f64>,
    simulated: u64,
}

impl<Q: ActionValues<State = [f64]>> ApproxDynaAgent<Q> {
    /// Ends the current trial (counts it); what [`Agent::end_trial`] does, callable without
    /// naming the state type.
    pub fn end_trial(&mut self) {
        self.core.trials += 1;
    }

    /// The current action-value function.
    pub fn q(&self) -> &Q {
        &self.core.q
    }

    /// The learned model.
    pub fn model(&self) -> &TransitionModel {
        &self.model
    }

    /// Simulated updates made so far.
    pub fn simulated_updates(&self) -> u64 {
        self.simulated
    }

    /// Q-function evaluations of the real steps in the notes' cost model (as approximate
    /// Q-learning counts them; simulated updates are not counted).
    pub fn evaluations(&self) -> u64 {
        self.core.evaluations
    }

    /// `N` simulated updates on model-predicted transitions from stored states.
    fn plan(&mut self) {
        let (stored, actions) = (self.model.len(), self.core.q.num_actions());
        if stored == 0 {
            return;
        }
        for _ in 0..self.settings.planning_steps {
            let i = self.core.rng.random_range(0..stored);
            let u = match self.settings.planning_actions {
                PlanningActions::Uniform => self.core.rng.random_range(0..actions),
                PlanningActions::Taken => self.model.action(i),
            };
            self.state.copy_from_slice(self.model.state(i));
            let Some((reward, terminated, _)) =
                self.model.predict(&self.state, u, &mut self.next_state)
            else {
                continue;
            };
            let alpha = self.core.alpha_peek(&self.state, u);
            let target = self.core.max_target(reward, &self.next_state, terminated);
            self.core.update(&self.state, u, alpha, target);
            self.simulated += 1;
        }
    }
}

impl<Q: ActionValues<State = [f64]>, X: Borrow<[f64]>> Agent<X, usize> for ApproxDynaAgent<Q> {
    fn act(&mut self, state: &X) -> usize {
        self.core.choose(state.borrow()).action
    }

    fn observe(&mut self, t: &Transition<X, usize>) {
        let t = view(t);
        // Approximate Q-learning on the real transition, as `QLearningAgent::learn`.
        let alpha = self.core.alpha(t.state, t.action);
        let target = self.core.max_target(t.reward, t.next_state, t.terminated);
        self.core.update(t.state, t.action, alpha, target);
        self.core.count_update(self.core.q.num_actions());
        self.core.steps += 1;
        if self.settings.planning_steps > 0 {
            self.model
                .record(t.state, t.action, t.next_state, t.reward, t.terminated);
            self.plan();
        }
    }

    fn end_trial(&mut self) {
        ApproxDynaAgent::end_trial(self);
    }
}
