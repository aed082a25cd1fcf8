//! Value iteration (Jacobi and Gauss–Seidel), relative value iteration, modified policy
//! iteration and finite-horizon backward induction: their settings classes and results.

use pyo3::prelude::*;
use rlcontrol::Solver;

use super::{index_vector, vector};
use crate::arrays::reals;
use crate::errors::IntoPy;
use crate::mdp::PyFiniteMdp;
use crate::observer::run_detached;
use crate::results::result_class;
use crate::settings::{SettingsView, restore_classes, settings_class};

impl SettingsView for rlcontrol::dp::ValueIteration {
    const NAME: &'static str = "ValueIteration";
}

impl SettingsView for rlcontrol::dp::RelativeValueIteration {
    const NAME: &'static str = "RelativeValueIteration";
}

impl SettingsView for rlcontrol::dp::ModifiedPolicyIteration {
    const NAME: &'static str = "ModifiedPolicyIteration";
}

impl SettingsView for rlcontrol::dp::FiniteHorizon {
    const NAME: &'static str = "FiniteHorizon";
}

result_class! {
    /// What `ValueIteration.solve` returns.
    ValueIterationResult {
        /// The last iterate `V_K` (for Gauss–Seidel, after the final pass), float64 `(S,)`.
        v: Py<PyAny>,
        /// The first best action of every state in the last sweep, int64 `(S,)`.
        policy: Py<PyAny>,
        /// Number of iterations `K`.
        iterations: usize,
        /// The stopping quantity (sup-norm or span of `V_k − V_{k−1}`) per iteration.
        residuals: Py<PyAny>,
        /// `converged`, `iteration-limit` or `stopped`.
        termination: String,
    }
}

result_class! {
    /// What `RelativeValueIteration.solve` returns.
    RelativeValueIterationResult {
        /// The relative values `W` of the last iteration (shifted by the gain), float64 `(S,)`.
        v: Py<PyAny>,
        /// The first best action of every state in the last iteration, int64 `(S,)`.
        policy: Py<PyAny>,
        /// `g + min_x (W − V)(x)`: the average reward per step.
        average_reward: f64,
        /// Number of iterations.
        iterations: usize,
        /// `span(W − V)` per iteration.
        residuals: Py<PyAny>,
        /// `converged`, `iteration-limit` or `stopped`.
        termination: String,
    }
}

result_class! {
    /// What `ModifiedPolicyIteration.solve` returns.
    ModifiedPolicyIterationResult {
        /// The last values, float64 `(S,)`.
        v: Py<PyAny>,
        /// The policy of the last improvement, int64 `(S,)`.
        policy: Py<PyAny>,
        /// Number of iterations (improvements).
        iterations: usize,
        /// `span(W − V)` per iteration.
        residuals: Py<PyAny>,
        /// Evaluation sweeps per iteration (0 for the one that converged), int64.
        evaluation_sweeps: Py<PyAny>,
        /// `converged`, `iteration-limit` or `stopped`.
        termination: String,
        /// The estimate of `V*` in the middle of the span rule's bounds (Puterman §6.6):
        /// `W + γ/(1−γ)·(min + max)(W − V)/2` at the last improvement, float64 `(S,)`;
        /// `v` may be off `V*` by a constant (as pymdptoolbox's `V` is). Empty for `γ = 1`.
        v_estimate: Py<PyAny>,
        /// The largest distance of `v_estimate` from `V*`, `γ/(1−γ)·span(W − V)/2`.
        error_bound: f64,
    }
}

result_class! {
    /// What `FiniteHorizon.solve` returns (stage-major: row `n` is stage `n`).
    FiniteHorizonResult {
        /// `V_0 … V_N`, float64 `(N+1, S)`; the stages a stopped run did not compute are NaN.
        v: Py<PyAny>,
        /// `h_0 … h_{N−1}`, int64 `(N, S)`; −1 in the stages a stopped run did not compute.
        policy: Py<PyAny>,
        /// Number of stages computed (`N` unless stopped).
        stages: usize,
        /// The same number: the iterations of the backward induction.
        iterations: usize,
        /// `‖V_n − V_{n+1}‖∞` per stage computed, in the order computed (`n = N−1` first).
        residuals: Py<PyAny>,
        /// `stages · |X||U| (2+|U|)` function evaluations.
        evaluations: u64,
        /// `converged` (every stage computed) or `stopped`.
        termination: String,
    }
}

settings_class! {
    /// Value iteration on `V`: `V_{k+1}(x) = max_u [r̄(x,u) + γ Σ f̃ V_k(x')]`, with Jacobi or
    /// Gauss–Seidel sweeps, until the change of `V` is at most `tolerance`.
    ValueIteration(rlcontrol::dp::ValueIteration) {
        /// Runs value iteration on `mdp`; `observer(iteration, residual)` sees every
        /// iteration and stops the run by returning False.
        #[pyo3(signature = (mdp, *, observer=None))]
        fn solve(
            &self,
            py: Python<'_>,
            mdp: &Bound<'_, PyFiniteMdp>,
            observer: Option<Py<PyAny>>,
        ) -> PyResult<ValueIterationResult> {
            let (model, settings) = (&mdp.get().inner, &self.inner);
            let r = run_detached(py, observer, |w| settings.solve_observed(model, w))?.py_err(py)?;
            Ok(ValueIterationResult {
                v: vector(py, r.v)?,
                policy: index_vector(py, &r.policy)?,
                iterations: r.iterations,
                residuals: vector(py, r.residuals)?,
                termination: r.termination.name().to_string(),
            })
        }
    }
}

settings_class! {
    /// Relative value iteration for the average reward of an undiscounted model (the model's
    /// `γ` is ignored): `W = T_1 V − g` until `span(W − V) ≤ tolerance`.
    RelativeValueIteration(rlcontrol::dp::RelativeValueIteration) {
        /// Runs relative value iteration on `mdp`; `observer(iteration, span)` sees every
        /// iteration.
        #[pyo3(signature = (mdp, *, observer=None))]
        fn solve(
            &self,
            py: Python<'_>,
            mdp: &Bound<'_, PyFiniteMdp>,
            observer: Option<Py<PyAny>>,
        ) -> PyResult<RelativeValueIterationResult> {
            let (model, settings) = (&mdp.get().inner, &self.inner);
            let r = run_detached(py, observer, |w| settings.solve_observed(model, w))?.py_err(py)?;
            Ok(RelativeValueIterationResult {
                v: vector(py, r.v)?,
                policy: index_vector(py, &r.policy)?,
                average_reward: r.average_reward,
                iterations: r.iterations,
                residuals: vector(py, r.residuals)?,
                termination: r.termination.name().to_string(),
            })
        }
    }
}

settings_class! {
    /// Modified policy iteration: improve, then evaluate the policy by at most
    /// `evaluation_sweeps` sweeps from the improved values, until `span(W − V) ≤ tolerance`.
    ModifiedPolicyIteration(rlcontrol::dp::ModifiedPolicyIteration) {
        /// Runs modified policy iteration on `mdp`; `observer(iteration, span)` sees every
        /// iteration.
        #[pyo3(signature = (mdp, *, observer=None))]
        fn solve(
            &self,
            py: Python<'_>,
            mdp: &Bound<'_, PyFiniteMdp>,
            observer: Option<Py<PyAny>>,
        ) -> PyResult<ModifiedPolicyIterationResult> {
            let (model, settings) = (&mdp.get().inner, &self.inner);
            let r = run_detached(py, observer, |w| settings.solve_observed(model, w))?.py_err(py)?;
            Ok(ModifiedPolicyIterationResult {
                v: vector(py, r.v)?,
                policy: index_vector(py, &r.policy)?,
                iterations: r.iterations,
                residuals: vector(py, r.residuals)?,
                evaluation_sweeps: index_vector(py, &r.evaluation_sweeps)?,
                termination: r.termination.name().to_string(),
                v_estimate: vector(py, r.v_estimate)?,
                error_bound: r.error_bound,
            })
        }
    }
}

settings_class! {
    /// Finite-horizon backward induction: `V_N = terminal_values`,
    /// `V_n(x) = max_u [r̄(x,u) + γ Σ f̃ V_{n+1}(x')]` for `n = N−1 … 0`.
    FiniteHorizon(rlcontrol::dp::FiniteHorizon) {
        /// Computes the stages of `mdp` backwards; `observer(k, residual)` sees every stage.
        #[pyo3(signature = (mdp, *, observer=None))]
        fn solve(
            &self,
            py: Python<'_>,
            mdp: &Bound<'_, PyFiniteMdp>,
            observer: Option<Py<PyAny>>,
        ) -> PyResult<FiniteHorizonResult> {
            let (model, settings) = (&mdp.get().inner, &self.inner);
            let r = run_detached(py, observer, |w| settings.solve_observed(model, w))?.py_err(py)?;
            let s = model.num_states();
            let mut v = Vec::with_capacity(r.v.len() * s);
            for stage in &r.v {
                if stage.len() == s {
                    v.extend_from_slice(stage);
                } else {
                    v.extend(std::iter::repeat_n(f64::NAN, s));
                }
            }
            let mut policy: Vec<i64> = Vec::with_capacity(r.policy.len() * s);
            for stage in &r.policy {
                if stage.len() == s {
                    policy.extend(stage.iter().map(|&u| u as i64));
                } else {
                    policy.extend(std::iter::repeat_n(-1, s));
                }
            }
            Ok(FiniteHorizonResult {
                v: reals(py, &[r.v.len(), s], v)?,
                policy: crate::arrays::array(py, &[r.policy.len(), s], policy)?,
                stages: r.stages,
                iterations: r.stages,
                residuals: vector(py, r.residuals)?,
                evaluations: r.evaluations,
                termination: r.termination.name().to_string(),
            })
        }
    }
}

/// Registers the classes.
pub(super) fn register(module: &Bound<'_, PyModule>) -> PyResult<()> {
    module.add_class::<ValueIteration>()?;
    module.add_class::<ValueIterationResult>()?;
    module.add_class::<RelativeValueIteration>()?;
    module.add_class::<RelativeValueIterationResult>()?;
    module.add_class::<ModifiedPolicyIteration>()?;
    module.add_class::<ModifiedPolicyIterationResult>()?;
    module.add_class::<FiniteHorizon>()?;
    module.add_class::<FiniteHorizonResult>()?;
    Ok(())
}

/// Rebuilds pickled settings of these classes.
pub(super) fn restore(
    py: Python<'_>,
    name: &str,
    text: &str,
    given: &[String],
) -> Option<PyResult<Py<PyAny>>> {
    restore_classes!(py, name, text, given;
        ValueIteration(rlcontrol::dp::ValueIteration),
        RelativeValueIteration(rlcontrol::dp::RelativeValueIteration),
        ModifiedPolicyIteration(rlcontrol::dp::ModifiedPolicyIteration),
        FiniteHorizon(rlcontrol::dp::FiniteHorizon),
    )
}
