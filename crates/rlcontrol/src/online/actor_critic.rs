//! Actor-critic (Alg. 9.3): a linear actor `ĥ(x; ϑ) = φ_A(x)ᵀ ϑ` and a linear critic
//! `V̂(x; θ) = φ_C(x)ᵀ θ`, learned online from each transition with a continuous, saturated,
//! Gaussian-explored action.
//!
//! In state `x_k` the agent applies `u_k = sat(ĥ(x_k) + Δu_k)` with `Δu_k ~ N(0, σ_k)` and
//! `sat` the clamp to `[action_low, action_high]`. After the transition
//! `(x_k, u_k, r_{k+1}, x_{k+1})`:
//!
//! - temporal difference `δ_k = r_{k+1} + γ V̂(x_{k+1}) − V̂(x_k)`, with `V̂(x_{k+1}) = 0` when
//!   `x_{k+1}` is terminal (a *truncated* transition still bootstraps);
//! - actor `ϑ ← ϑ + α_A ∇ĥ(x_k) [u_k − ĥ(x_k)] δ_k` — the action is moved towards the explored
//!   (saturated, actually applied) one when it did better than expected (`δ > 0`), away from it
//!   otherwise;
//! - critic `θ ← θ + α_C ∇V̂(x_k) δ_k`.
//!
//! With eligibility traces (`lambda = Some(λ)`, the actor-critic with traces the notes point
//! to; Sutton & Barto 2018, §13.5), both updates go through traces decayed by `γλ` and cleared
//! at the end of a trial: `e_C ← γλ e_C + ∇V̂(x_k)`, `θ ← θ + α_C δ_k e_C`, and
//! `e_A ← γλ e_A + ∇ĥ(x_k) [u_k − ĥ(x_k)]`, `ϑ ← ϑ + α_A δ_k e_A`; `λ = 0` is the plain rule.
//!
//! Both approximators are linear, so `∇ĥ(x) = φ_A(x)` and `∇V̂(x) = φ_C(x)`: a step touches only
//! the nonzero features, evaluated into buffers the agent owns (no allocation per step).
//! Both `δ_k` and `ĥ(x_k)` use the parameters *before* the update.
//!
//! ```
//! use rlcontrol::approx::basis::RbfGrid;
//! use rlcontrol::explore::Schedule;
//! use rlcontrol::learning::run_trials;
//! use rlcontrol::mdp::Environment;
//! use rlcontrol::observe::NoObserver;
//! use rlcontrol::online::actor_critic::ActorCritic;
//! use rlcontrol::systems::DcMotor;
//! use std::f64::consts::PI;
//! use std::ops::ControlFlow;
//!
//! let motor = DcMotor::default();
//! let rbfs = RbfGrid::uniform(&[-PI, -16.0 * PI], &[PI, 16.0 * PI], &[5, 5], 1.0)?;
//! let learner = ActorCritic {
//!     alpha_actor: Schedule::constant(0.01),
//!     alpha_critic: Schedule::constant(0.2),
//!     sigma: Schedule::constant(2.0),
//!     action_low: -motor.max_voltage,
//!     action_high: motor.max_voltage,
//!     clip_actor_output: false,
//!     initial_actor: None,
//!     initial_critic: None,
//!     lambda: None,
//! };
//! let mut agent = learner.agent(rbfs.clone(), rbfs, motor.gamma, 7)?;
//! let mut env = Environment::new(motor, 50, 8);
//! run_trials(&mut env, &mut agent, 3, &mut NoObserver, |_, _| ControlFlow::Continue(()));
//! assert_eq!(agent.steps(), 150);
//! assert!(agent.policy_action(&[-PI, 0.0]).abs() <= 10.0);
//! # Ok::<(), rlcontrol::Error>(())
//! ```

use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

use crate::approx::{Features, SparseFeatures};
use crate::data::VectorState;
use crate::error::{Error, Result};
use crate::explore::{Counter, Counts, Schedule};
use crate::learning::Agent;
use crate::mdp::Transition;
use crate::random::{Rng, seeded};
use crate::td::FeatureCache;
use crate::validate::{self, Settings};

/// Settings of actor-critic (Alg. 9.3) with a linear actor and a linear critic.
///
/// The update rules (see the [module documentation](self)) are
/// `δ = r + γ V̂(x') − V̂(x)`, `ϑ ← ϑ + α_A φ_A(x) [u − ĥ(x)] δ`, `θ ← θ + α_C φ_C(x) δ`, with
/// the applied action `u = sat(ĥ(x) + Δu)`, `Δu ~ N(0, σ_k)`.
///
/// The schedules count steps (transitions observed) or trials (ended); a continuous state has no
/// visit count, so `per = "visit"` is rejected. The discount factor is not a setting: it is the
/// system's and is passed to [`ActorCritic::agent`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ActorCritic {
    /// Actor learning rate `α_A ≥ 0` of `ϑ ← ϑ + α_A φ_A(x) [u − ĥ(x)] δ`.
    #[serde(default = "default_alpha_actor")]
    pub alpha_actor: Schedule,
    /// Critic learning rate `α_C ≥ 0` of `θ ← θ + α_C φ_C(x) δ`.
    #[serde(default = "default_alpha_critic")]
    pub alpha_critic: Schedule,
    /// Standard deviation `σ_k ≥ 0` of the exploration `Δu ~ N(0, σ_k)` (action units);
    /// `σ = 0` applies the greedy action `sat(ĥ(x))` and draws no random number.
    #[serde(default = "default_sigma")]
    pub sigma: Schedule,
    /// Lower bound of the applied action (the system's, e.g. `−max_voltage`).
    pub action_low: f64,
    /// Upper bound of the applied action (the system's, e.g. `max_voltage`).
    pub action_high: f64,
    /// Use the saturated actor output in the actor update, `[u − sat(ĥ(x))]`, instead of
    /// `[u − ĥ(x)]` (off by default: the notes' rule). With the notes' rule an actor output far
    /// beyond the bounds makes `u − ĥ` grow with `ĥ` and can run away; with this option the
    /// term is bounded by the action range.
    #[serde(default)]
    pub clip_actor_output: bool,
    /// Initial actor parameters `ϑ_0` (one per actor feature); zeros when absent.
    #[serde(default)]
    pub initial_actor: Option<Vec<f64>>,
    /// Initial critic parameters `θ_0` (one per critic feature); zeros when absent.
    #[serde(default)]
    pub initial_critic: Option<Vec<f64>>,
    /// Eligibility traces with decay `λ ∈ [0, 1]` for actor and critic; `None`: none (Alg. 9.3).
    /// The critic's `e_C ← γλ e_C + φ_C(x)`, `θ += α_C δ e_C`, the actor's
    /// `e_A ← γλ e_A + φ_A(x) [u − ĥ(x)]`, `ϑ += α_A δ e_A`, both cleared at the end of a
    /// trial (`λ = 0` is Alg. 9.3; tested).
    #[serde(default)]
    pub lambda: Option<f64>,
}

fn default_alpha_actor() -> Schedule {
    Schedule::constant(0.01)
}

fn default_alpha_critic() -> Schedule {
    Schedule::constant(0.2)
}

fn default_sigma() -> Schedule {
    Schedule::constant(1.0)
}

impl Default for ActorCritic {
    /// `α_A = 0.01`, `α_C = 0.2`, `σ = 1`, actions in `[−1, 1]` (set the system's range, e.g.
    /// `[−10, 10]` V for the DC motor), the notes' actor update, zero initial parameters.
    fn default() -> Self {
        ActorCritic {
            alpha_actor: default_alpha_actor(),
            alpha_critic: default_alpha_critic(),
            sigma: default_sigma(),
            action_low: -1.0,
            action_high: 1.0,
            clip_actor_output: false,
            initial_actor: None,
            initial_critic: None,
            lambda: None,
        }
    }
}

impl Settings for ActorCritic {
    /// Checks the schedules (finite, ≥ 0, not counting visits) and the action bounds.
    fn check(&self) -> Result<()> {
        for (name, schedule) in [
            ("alpha_actor", &self.alpha_actor),
            ("alpha_critic", &self.alpha_critic),
            ("sigma", &self.sigma),
        ] {
            schedule.check(name, 0.0, f64::MAX)?;
            if schedule.counter() == Some(Counter::Visit) {
                return Err(Error::setting(
                    &format!("{name} per"),
                    "visit",
                    "step or trial (continuous states have no visit counts)",
                ));
            }
        }
        if let Some(lambda) = self.lambda {
            validate::unit_interval("lambda", lambda)?;
        }
        if !self.action_low.is_finite() {
            return Err(Error::setting(
                "action_low",
                self.action_low,
                "a finite number",
            ));
        }
        if !(self.action_high.is_finite() && self.action_high > self.action_low) {
            return Err(Error::setting(
                "action_high",
                self.action_high,
                &format!("a finite number > action_low = {}", self.action_low),
            ));
        }
        Ok(())
    }
}

impl ActorCritic {
    /// An actor-critic agent (Alg. 9.3) with actor basis `φ_A = actor_features`, critic basis
    /// `φ_C = critic_features`, discount `gamma` and its own generator seeded by `seed`.
    ///
    /// To share one basis between actor and critic, pass it twice (`rbfs.clone(), rbfs`); the
    /// two bases may also differ in kind and size, but must have the same state dimension `D`.
    ///
    /// Errors ([`Error::InvalidSetting`], naming the setting): a learning-rate schedule with a
    /// value below 0 or not finite (`alpha_actor`, `alpha_critic`; no upper bound, because the
    /// stable step size depends on the scale of the features and, for the actor, of
    /// `[u − ĥ] δ`), `sigma` below 0 or not finite, a schedule counting visits, `action_low` or
    /// `action_high` not finite or `action_low ≥ action_high`, `gamma` outside `[0, 1)`, a basis
    /// without functions or with a different state dimension than the other, initial parameters
    /// of the wrong length or not finite.
    pub fn agent<F: Features, G: Features>(
        &self,
        actor_features: F,
        critic_features: G,
        gamma: f64,
        seed: u64,
    ) -> Result<ActorCriticAgent<F, G>> {
        let settings = self.checked()?;
        validate::gamma("gamma", gamma)?;
        if actor_features.is_empty() {
            return Err(Error::setting(
                "actor_features",
                "0 basis functions",
                "at least one basis function",
            ));
        }
        if critic_features.is_empty() {
            return Err(Error::setting(
                "critic_features",
                "0 basis functions",
                "at least one basis function",
            ));
        }
        if critic_features.dimension() != actor_features.dimension() {
            return Err(Error::setting(
                "critic_features",
                format!("state dimension {}", critic_features.dimension()),
                &format!(
                    "the actor features' state dimension {}",
                    actor_features.dimension()
                ),
            ));
        }
        let actor = initial_parameters(
            "initial_actor",
            &settings.initial_actor,
            actor_features.len(),
        )?;
        let critic = initial_parameters(
            "initial_critic",
            &settings.initial_critic,
            critic_features.len(),
        )?;
        let traces = settings.lambda.map(|lambda| Traces {
            decay: gamma * lambda,
            actor: vec![0.0; actor_features.len()],
            critic: vec![0.0; critic_features.len()],
        });
        Ok(ActorCriticAgent {
            actor_features,
            critic_features,
            actor,
            critic,
            alpha_actor: settings.alpha_actor,
            alpha_critic: settings.alpha_critic,
            sigma: settings.sigma,
            low: settings.action_low,
            high: settings.action_high,
            clip_actor_output: settings.clip_actor_output,
            gamma,
            rng: seeded(seed),
            steps: 0,
            trials: 0,
            actor_phi: FeatureCache::default(),
            critic_phi: FeatureCache::default(),
            last_td_error: None,
            traces,
        })
    }
}

/// `given` checked to have `len` finite values, or `len` zeros.
fn initial_parameters(name: &str, given: &Option<Vec<f64>>, len: usize) -> Result<Vec<f64>> {
    match given {
        None => Ok(vec![0.0; len]),
        Some(values) if values.len() != len => Err(Error::setting(
            name,
            format!("{} values", values.len()),
            &format!("one value per basis function ({len})"),
        )),
        Some(values) => match values.iter().find(|v| !v.is_finite()) {
            Some(bad) => Err(Error::setting(name, bad, "finite values")),
            None => Ok(values.clone()),
        },
    }
}

/// A running actor-critic learner (Alg. 9.3), created by [`ActorCritic::agent`].
///
/// It acts with `u = sat(φ_A(x)ᵀϑ + Δu)`, `Δu ~ N(0, σ_k)`, and after each transition applies
/// `δ = r + γ φ_C(x')ᵀθ − φ_C(x)ᵀθ` (no bootstrap when terminated),
/// `ϑ ← ϑ + α_A φ_A(x) [u − ĥ(x)] δ`, `θ ← θ + α_C φ_C(x) δ`. The schedules see
/// `Counts { steps, trials, visits: 0 }` with the transitions observed and the trials ended so far.
#[derive(Debug, Clone)]
pub struct ActorCriticAgent<F, G> {
    actor_features: F,
    critic_features: G,
    actor: Vec<f64>,
    critic: Vec<f64>,
    alpha_actor: Schedule,
    alpha_critic: Schedule,
    sigma: Schedule,
    low: f64,
    high: f64,
    clip_actor_output: bool,
    gamma: f64,
    rng: Rng,
    steps: u64,
    trials: u64,
    /// `φ_A` of the last states evaluated (`act` and `observe` share `φ_A(x)`).
    actor_phi: FeatureCache,
    /// `φ_C` of the last two states evaluated: `x` and `x'`, which is the next step's `x`.
    critic_phi: FeatureCache,
    last_td_error: Option<f64>,
    /// The eligibility traces of actor and critic when `λ` is set.
    traces: Option<Traces>,
}

/// Dense eligibility traces of actor and critic, decayed by `γλ` each step.
#[derive(Debug, Clone)]
struct Traces {
    decay: f64,
    actor: Vec<f64>,
    critic: Vec<f64>,
}

impl<F: Features, G: Features> ActorCriticAgent<F, G> {
    /// The actor parameters `ϑ` of `ĥ(x; ϑ) = φ_A(x)ᵀ ϑ`.
    pub fn actor_parameters(&self) -> &[f64] {
        &self.actor
    }

    /// The critic parameters `θ` of `V̂(x; θ) = φ_C(x)ᵀ θ`.
    pub fn critic_parameters(&self) -> &[f64] {
        &self.critic
    }

    /// The actor basis `φ_A`.
    pub fn actor_features(&self) -> &F {
        &self.actor_features
    }

    /// The critic basis `φ_C`.
    pub fn critic_features(&self) -> &G {
        &self.critic_features
    }

    /// The discount factor `γ` of `δ = r + γ V̂(x') − V̂(x)`.
    pub fn gamma(&self) -> f64 {
        self.gamma
    }

    /// The action bounds `(low, high)` of the saturation `sat`.
    pub fn action_bounds(&self) -> (f64, f64) {
        (self.low, self.high)
    }

    /// Transitions observed so far (the step count of the schedules).
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Trials ended so far (the trial count of the schedules).
    pub fn trials(&self) -> u64 {
        self.trials
    }

    /// The temporal difference `δ = r + γ V̂(x') − V̂(x)` of the last update (`None` before the
    /// first one).
    pub fn last_td_error(&self) -> Option<f64> {
        self.last_td_error
    }

    /// The counts the schedules see now.
    fn counts(&self) -> Counts {
        Counts {
            steps: self.steps,
            trials: self.trials,
            visits: 0,
        }
    }

    /// The unsaturated actor output `ĥ(x; ϑ) = φ_A(x)ᵀ ϑ`. Allocates a feature vector; use
    /// [`ActorCriticAgent::actor_output_with`] in loops.
    pub fn actor_output(&self, x: &[f64]) -> f64 {
        self.actor_output_with(x, &mut SparseFeatures::default())
    }

    /// `ĥ(x; ϑ) = φ_A(x)ᵀ ϑ`, evaluating `φ_A(x)` into the caller's `scratch`.
    pub fn actor_output_with(&self, x: &[f64], scratch: &mut SparseFeatures) -> f64 {
        self.actor_features.eval(x, scratch);
        scratch.dot(&self.actor, 0)
    }

    /// The learned policy: the greedy, noise-free, saturated action `sat(ĥ(x; ϑ))`. Allocates
    /// a feature vector; use [`ActorCriticAgent::policy_action_with`] in loops.
    pub fn policy_action(&self, x: &[f64]) -> f64 {
        self.policy_action_with(x, &mut SparseFeatures::default())
    }

    /// `sat(ĥ(x; ϑ))`, evaluating `φ_A(x)` into the caller's `scratch`.
    pub fn policy_action_with(&self, x: &[f64], scratch: &mut SparseFeatures) -> f64 {
        self.actor_output_with(x, scratch)
            .clamp(self.low, self.high)
    }

    /// The critic's estimate `V̂(x; θ) = φ_C(x)ᵀ θ`. Allocates a feature vector; use
    /// [`ActorCriticAgent::value_with`] in loops.
    pub fn value(&self, x: &[f64]) -> f64 {
        self.value_with(x, &mut SparseFeatures::default())
    }

    /// `V̂(x; θ) = φ_C(x)ᵀ θ`, evaluating `φ_C(x)` into the caller's `scratch`.
    pub fn value_with(&self, x: &[f64], scratch: &mut SparseFeatures) -> f64 {
        self.critic_features.eval(x, scratch);
        scratch.dot(&self.critic, 0)
    }

    /// The exploring action `u = sat(ĥ(x) + Δu)`, `Δu ~ N(0, σ_k)` (no draw when `σ_k = 0`).
    fn explore(&mut self, x: &[f64]) -> f64 {
        debug_assert_eq!(x.len(), self.actor_features.dimension());
        let h = self
            .actor_phi
            .eval(&self.actor_features, x)
            .dot(&self.actor, 0);
        let sigma = self.sigma.value(self.counts());
        let noise = if sigma > 0.0 {
            // σ was validated finite and ≥ 0, so the distribution exists.
            Normal::new(0.0, sigma)
                .map(|normal| normal.sample(&mut self.rng))
                .unwrap_or(0.0)
        } else {
            0.0
        };
        (h + noise).clamp(self.low, self.high)
    }

    /// One update of Alg. 9.3 from `(x, u, r, x')`.
    fn update(&mut self, x: &[f64], u: f64, reward: f64, next: &[f64], terminated: bool) {
        let counts = self.counts();
        let alpha_actor = self.alpha_actor.value(counts);
        let alpha_critic = self.alpha_critic.value(counts);
        // The applied action, as far as the agent's bounds go.
        let u = u.clamp(self.low, self.high);

        let value = self
            .critic_phi
            .eval(&self.critic_features, x)
            .dot(&self.critic, 0);
        let next_value = if terminated {
            0.0
        } else {
            self.critic_phi
                .eval(&self.critic_features, next)
                .dot(&self.critic, 0)
        };
        let delta = reward + self.gamma * next_value - value;
        self.last_td_error = Some(delta);

        // Actor: ∇ĥ(x) = φ_A(x); ĥ(x) with ϑ before the update.
        let phi_a = self.actor_phi.eval(&self.actor_features, x);
        let h = phi_a.dot(&self.actor, 0);
        let h = if self.clip_actor_output {
            h.clamp(self.low, self.high)
        } else {
            h
        };
        if let Some(traces) = &mut self.traces {
            // e_A ← γλ e_A + φ_A(x) [u − ĥ(x)], ϑ ← ϑ + α_A δ e_A; the same for the critic.
            let scale = u - h;
            traces.actor.iter_mut().for_each(|e| *e *= traces.decay);
            for (i, v) in phi_a.iter() {
                traces.actor[i] += v * scale;
            }
            let actor_step = alpha_actor * delta;
            if actor_step != 0.0 {
                for (theta, e) in self.actor.iter_mut().zip(&traces.actor) {
                    *theta += actor_step * e;
                }
            }
            let phi_c = self.critic_phi.eval(&self.critic_features, x);
            traces.critic.iter_mut().for_each(|e| *e *= traces.decay);
            for (i, v) in phi_c.iter() {
                traces.critic[i] += v;
            }
            let critic_step = alpha_critic * delta;
            if critic_step != 0.0 {
                for (theta, e) in self.critic.iter_mut().zip(&traces.critic) {
                    *theta += critic_step * e;
                }
            }
            self.steps += 1;
            return;
        }
        let actor_step = alpha_actor * (u - h) * delta;
        if actor_step != 0.0 {
            for (i, v) in phi_a.iter() {
                self.actor[i] += actor_step * v;
            }
        }

        // Critic: ∇V̂(x) = φ_C(x).
        let critic_step = alpha_critic * delta;
        if critic_step != 0.0 {
            // φ_C(x) is still cached beside φ_C(x'), which the next step's x is.
            let phi_c = self.critic_phi.eval(&self.critic_features, x);
            for (i, v) in phi_c.iter() {
                self.critic[i] += critic_step * v;
            }
        }
        self.steps += 1;
    }
}

impl<X: VectorState, F: Features, G: Features> Agent<X, f64> for ActorCriticAgent<F, G> {
    /// `u = sat(ĥ(x) + Δu)`, `Δu ~ N(0, σ_k)`.
    fn act(&mut self, state: &X) -> f64 {
        self.explore(state.as_slice())
    }

    /// `δ = r + γ V̂(x') − V̂(x)` (0 bootstrap when terminated, a truncated transition
    /// bootstraps), `ϑ ← ϑ + α_A φ_A(x) [u − ĥ(x)] δ` with `u` the transition's action clamped
    /// to the bounds, `θ ← θ + α_C φ_C(x) δ`.
    fn observe(&mut self, t: &Transition<X, f64>) {
        self.update(
            t.state.as_slice(),
            t.action,
            t.reward,
            t.next_state.as_slice(),
            t.terminated,
        );
    }

    /// Counts the trial (for schedules per trial) and clears the traces.
    fn end_trial(&mut self) {
        self.trials += 1;
        if let Some(traces) = &mut self.traces {
            traces.actor.fill(0.0);
            traces.critic.fill(0.0);
        }
    }
}
