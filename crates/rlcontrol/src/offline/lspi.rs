//! Least-squares policy iteration (Alg. 8.4): repeat `θ_{k+1} = LSTD-Q(h_k)`,
//! `h_{k+1}(x) = argmax_u φ(x,u)ᵀ θ_{k+1}` (the greedy policy, computed on demand at the
//! samples' next states), from an initial policy `h_0`, until θ stops changing
//! (`‖θ_{k+1} − θ_k‖∞ ≤ ε`) or the policy stops changing on the samples; a return to an
//! earlier parameter vector is reported as an oscillation.

use serde::{Deserialize, Serialize};

use super::LstdqProblem;
use super::batch::{Batch, Tracker};
use crate::approx::{Features, LinearQ};
use crate::error::Result;
use crate::observe::{Iteration, Observer};
use crate::solver::{Solver, Termination};
use crate::validate::{self, Settings};

/// The policy LSPI starts from; written in files as an action index (`initial_policy = 0`)
/// or `"greedy"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InitialPolicy {
    /// The same action everywhere (the literature starts at an end of the action range).
    Constant(usize),
    /// Greedy in the parameters θ of the problem's approximator.
    Greedy,
}

impl Serialize for InitialPolicy {
    fn serialize<S: serde::Serializer>(
        &self,
        serializer: S,
    ) -> std::result::Result<S::Ok, S::Error> {
        match self {
            InitialPolicy::Constant(u) => serializer.serialize_u64(*u as u64),
            InitialPolicy::Greedy => serializer.serialize_str("greedy"),
        }
    }
}

impl<'de> Deserialize<'de> for InitialPolicy {
    fn deserialize<D: serde::Deserializer<'de>>(
        deserializer: D,
    ) -> std::result::Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Written {
            Action(usize),
            Name(String),
        }
        match Written::deserialize(deserializer)? {
            Written::Action(u) => Ok(InitialPolicy::Constant(u)),
            Written::Name(name) if name == "greedy" => Ok(InitialPolicy::Greedy),
            Written::Name(name) => Err(serde::de::Error::custom(format!(
                "initial policy '{name}': expected an action index or \"greedy\""
            ))),
        }
    }
}

/// As written: an action index or `"greedy"`.
impl schemars::JsonSchema for InitialPolicy {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "InitialPolicy".into()
    }

    fn json_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
        schemars::json_schema!({
            "oneOf": [
                {
                    "description": "The same action everywhere (its index).",
                    "type": "integer",
                    "minimum": 0
                },
                {
                    "description": "Greedy in the parameters θ of the problem's approximator.",
                    "type": "string",
                    "const": "greedy"
                }
            ]
        })
    }
}

/// Settings of LSPI (Alg. 8.4): `θ_{k+1}` solves `(A/n_s + ridge·I) θ = b/n_s` for `h_k`
/// (LSTD-Q), `h_{k+1}(x) = argmax_u φ(x,u)ᵀ θ_{k+1}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct Lspi {
    /// Ridge term (≥ 0) added to `A/n_s` (0 for none; reported in the result).
    pub ridge: f64,
    /// `ε` (≥ 0): stop when `‖θ_{k+1} − θ_k‖∞ ≤ ε`.
    pub tolerance: f64,
    /// Iteration limit (≥ 1).
    pub max_iterations: usize,
    /// `h_0`: an action index (the constant policy; the literature starts at an end of the
    /// action range) or `"greedy"` (greedy in the initial θ); `initial_action` is accepted as
    /// its name in files.
    #[serde(alias = "initial_action")]
    pub initial_policy: InitialPolicy,
}

impl Default for Lspi {
    fn default() -> Self {
        Lspi {
            ridge: 0.0,
            tolerance: 1e-6,
            max_iterations: 100,
            initial_policy: InitialPolicy::Constant(0),
        }
    }
}

impl Settings for Lspi {
    fn check(&self) -> Result<()> {
        validate::tolerance("ridge", self.ridge)?;
        validate::tolerance("tolerance", self.tolerance)?;
        validate::at_least("max_iterations", self.max_iterations, 1)?;
        Ok(())
    }
}

/// What LSPI returns.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[non_exhaustive]
pub struct LspiResult<F> {
    /// The final approximator `Q̂(x,u) = φ(x,u)ᵀ θ`.
    pub q: LinearQ<F>,
    /// Policy evaluations performed.
    pub iterations: usize,
    /// `‖θ_{k+1} − θ_k‖∞` per iteration (the first against the initial θ).
    pub residuals: Vec<f64>,
    /// Samples whose greedy next action changed, per iteration.
    pub policy_changes: Vec<usize>,
    /// Converged, oscillating, iteration limit, or stopped by the observer.
    pub termination: Termination,
    /// The ridge term used.
    pub ridge: f64,
}

impl<F: Features + Clone> Solver<Batch<'_, LinearQ<F>>> for Lspi {
    type Output = LspiResult<F>;

    /// Runs LSPI with the problem's basis and discrete actions, reporting `‖θ_{k+1} − θ_k‖∞`
    /// after every policy evaluation.
    fn solve_observed(
        &self,
        problem: &Batch<'_, LinearQ<F>>,
        observer: &mut dyn Observer,
    ) -> Result<LspiResult<F>> {
        let settings = self.checked()?;
        let template = &problem.approximator;
        let lstdq = LstdqProblem::new(
            &template.features,
            template.actions,
            problem.gamma,
            problem.samples,
        )?;
        let n = lstdq.num_parameters();
        let samples = lstdq.num_samples();
        let mut next_actions = vec![0; samples];
        let mut theta = vec![0.0; n];
        match settings.initial_policy {
            InitialPolicy::Constant(u) => {
                validate::index("initial policy", u, template.actions, "action")?;
                next_actions.fill(u);
            }
            InitialPolicy::Greedy => {
                theta.clone_from(&template.theta);
                lstdq.greedy_next_actions(&theta, &mut next_actions);
            }
        }
        // θ iterates, to detect convergence and a return to an earlier θ (a limit cycle).
        let mut tracker = Tracker::new(settings.max_iterations + 1, n, settings.tolerance);
        tracker.start(&theta);
        let mut result = LspiResult {
            q: template.clone(),
            iterations: 0,
            residuals: Vec::new(),
            policy_changes: Vec::new(),
            termination: Termination::IterationLimit,
            ridge: settings.ridge,
        };
        let mut greedy = vec![0; samples];
        while result.iterations < settings.max_iterations {
            theta = lstdq.evaluate(&next_actions, settings.ridge)?;
            result.iterations += 1;
            let verdict = tracker.push(&theta);
            result.residuals.push(verdict.residual);
            lstdq.greedy_next_actions(&theta, &mut greedy);
            let changes = greedy
                .iter()
                .zip(&next_actions)
                .filter(|(a, b)| a != b)
                .count();
            result.policy_changes.push(changes);
            let flow = observer.on_iteration(&Iteration::new(
                result.iterations,
                &[
                    ("residual", verdict.residual),
                    ("policy_changes", changes as f64),
                ],
            ));
            if changes == 0 {
                result.termination = Termination::Converged;
                break;
            }
            if let Some(ending) = verdict.ending {
                result.termination = ending;
                break;
            }
            if flow.is_break() {
                result.termination = Termination::Stopped;
                break;
            }
            std::mem::swap(&mut next_actions, &mut greedy);
        }
        result.q.theta = theta;
        Ok(result)
    }
}
