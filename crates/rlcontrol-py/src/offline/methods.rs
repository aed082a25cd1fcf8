//! The settings classes of the offline methods, each with its `fit` (`evaluate`, `solve`).

use pyo3::prelude::*;
use rlcontrol::approx::ApproximatorSpec;
use rlcontrol::experiment::{SampleMethod, fuzzy_q_iteration};
use rlcontrol::mdp::{ActionList, DiscreteActions, Embedded, state_box};

use super::{FitResult, approximator_spec, continuous, fit_result, next_actions, prepare};
use crate::actions::Actions;
use crate::errors::IntoPy;
use crate::mdp::PyFiniteMdp;
use crate::observer::run_detached;
use crate::settings::{SettingsView, restore_classes, settings_class};

impl SettingsView for rlcontrol::offline::FittedQIteration {
    const NAME: &'static str = "FittedQIteration";
}

impl SettingsView for rlcontrol::offline::Lspi {
    const NAME: &'static str = "Lspi";
}

impl SettingsView for rlcontrol::offline::ApproximatePolicyIteration {
    const NAME: &'static str = "ApproximatePolicyIteration";
}

impl SettingsView for rlcontrol::offline::FittedPolicyEvaluation {
    const NAME: &'static str = "FittedPolicyEvaluation";
}

impl SettingsView for rlcontrol::offline::FuzzyQIteration {
    const NAME: &'static str = "FuzzyQIteration";
}

use rlcontrol::offline::LstdQSettings;

impl SettingsView for LstdQSettings {
    const NAME: &'static str = "LstdQ";
}

settings_class! {
    /// Fitted Q-iteration (Alg. 8.2): targets `q_i = r_i + γ max_u' Q̂_ℓ(x'_i, u')` (0 at a
    /// terminal `x'_i`), then `Q̂_{ℓ+1}` fitted to them, until the targets change by at most
    /// `tolerance` or cycle (reported as `oscillating`).
    FittedQIteration(rlcontrol::offline::FittedQIteration) {
        /// Fits `approximator` (a name or a dict: `'llr'` with K = 10 by default, `'extra-trees'`,
        /// or a linear basis such as `{'kind': 'rbf', 'centres': [15, 9]}`) to `samples` (a
        /// `Samples`, or `(x, u, r, x_next, terminal)` with `actions` the action values when
        /// `u` holds values). γ and the state box come from `system`, or `gamma` and
        /// `bounds=(low, high)`. `observer(iteration, residual)` may stop the fit. With
        /// extra-trees, `max_iterations` and `tolerance` not given are 20 and 0: trees stop
        /// after a fixed number of iterations, as Ernst et al. (2005) do.
        #[pyo3(signature = (samples, *, approximator=None, actions=None, system=None, gamma=None, bounds=None, observer=None))]
        #[allow(clippy::too_many_arguments)]
        fn fit(
            &self,
            py: Python<'_>,
            samples: &Bound<'_, PyAny>,
            approximator: Option<&Bound<'_, PyAny>>,
            actions: Option<Actions>,
            system: Option<&Bound<'_, PyAny>>,
            gamma: Option<crate::arguments::Gamma>,
            bounds: Option<(Vec<f64>, Vec<f64>)>,
            observer: Option<Py<PyAny>>,
        ) -> PyResult<FitResult> {
            let (p, spec) = prepare(py, samples, actions, approximator, "fitted-q-iteration", system, gamma.map(|g| g.0), bounds)?;
            // Extra-trees stop after a fixed number of iterations unless the keywords say.
            let given: Vec<&str> = self.given.iter().map(String::as_str).collect();
            let settings = rlcontrol::experiment::presets::fitted_q_stopping(self.inner, &spec, &given);
            super::fit_samples(py, SampleMethod::FittedQIteration(settings), &p, &spec, observer)
        }
    }
}

settings_class! {
    /// Least-squares policy iteration (Alg. 8.4): `θ_{k+1} = LSTD-Q(h_k)`, `h_{k+1}` greedy,
    /// until θ or the policy on the samples stops changing.
    Lspi(rlcontrol::offline::Lspi) {
        /// Fits a linear `approximator` (default: the system's normalized RBFs, 15 × 9 on the
        /// DC motor) to `samples`; the other arguments as `FittedQIteration.fit`. With a
        /// `system` and no `ridge` keyword, the system's ridge (1e-6 on the double integrator,
        /// 0 elsewhere). `observer(iteration, residual)` sees `‖θ_{k+1} − θ_k‖∞`.
        #[pyo3(signature = (samples, *, approximator=None, actions=None, system=None, gamma=None, bounds=None, observer=None))]
        #[allow(clippy::too_many_arguments)]
        fn fit(
            &self,
            py: Python<'_>,
            samples: &Bound<'_, PyAny>,
            approximator: Option<&Bound<'_, PyAny>>,
            actions: Option<Actions>,
            system: Option<&Bound<'_, PyAny>>,
            gamma: Option<crate::arguments::Gamma>,
            bounds: Option<(Vec<f64>, Vec<f64>)>,
            observer: Option<Py<PyAny>>,
        ) -> PyResult<FitResult> {
            // The system's ridge (the double integrator's) unless `ridge` was given.
            let settings = match system.and_then(|s| s.cast::<crate::systems::PySystem>().ok()) {
                Some(system) => {
                    let given: Vec<&str> = self.given.iter().map(String::as_str).collect();
                    rlcontrol::experiment::presets::lspi_ridge(self.inner.clone(), &system.get().system.preset(), &given)
                }
                None => self.inner.clone(),
            };
            let (p, spec) = prepare(py, samples, actions, approximator, "lspi", system, gamma.map(|g| g.0), bounds)?;
            super::fit_samples(py, SampleMethod::Lspi(settings), &p, &spec, observer)
        }
    }
}

settings_class! {
    /// Approximate policy iteration with fitted policy evaluation (Alg. 8.3): evaluate
    /// `Q̂^{h_k}` by fitted sweeps, improve greedily at the samples' next states, until the
    /// policy is stable or cycles.
    ApproximatePolicyIteration(rlcontrol::offline::ApproximatePolicyIteration) {
        /// Fits `approximator` (default LLR, K = 10) to `samples`; the other arguments as
        /// `FittedQIteration.fit`. The residuals are the changed next actions per policy.
        #[pyo3(signature = (samples, *, approximator=None, actions=None, system=None, gamma=None, bounds=None, observer=None))]
        #[allow(clippy::too_many_arguments)]
        fn fit(
            &self,
            py: Python<'_>,
            samples: &Bound<'_, PyAny>,
            approximator: Option<&Bound<'_, PyAny>>,
            actions: Option<Actions>,
            system: Option<&Bound<'_, PyAny>>,
            gamma: Option<crate::arguments::Gamma>,
            bounds: Option<(Vec<f64>, Vec<f64>)>,
            observer: Option<Py<PyAny>>,
        ) -> PyResult<FitResult> {
            let (p, spec) = prepare(py, samples, actions, approximator, "fitted-q-iteration", system, gamma.map(|g| g.0), bounds)?;
            super::fit_samples(py, SampleMethod::ApproximatePolicyIteration(self.inner), &p, &spec, observer)
        }
    }
}

settings_class! {
    /// Fitted policy evaluation: `q_i = r_i + γ Q̂(x'_i, h(x'_i))`, then `Q̂` fitted to the
    /// targets, until they change by at most `tolerance`.
    FittedPolicyEvaluation(rlcontrol::offline::FittedPolicyEvaluation) {
        /// Evaluates `policy` (an action index everywhere, a greedy `Policy`, or the action
        /// `h(x'_i)` of every sample, int `(N,)`) on `samples` with `approximator` (default
        /// LLR, K = 10); the other arguments as `FittedQIteration.fit`.
        #[pyo3(signature = (samples, policy, *, approximator=None, actions=None, system=None, gamma=None, bounds=None, observer=None))]
        #[allow(clippy::too_many_arguments)]
        fn evaluate(
            &self,
            py: Python<'_>,
            samples: &Bound<'_, PyAny>,
            policy: &Bound<'_, PyAny>,
            approximator: Option<&Bound<'_, PyAny>>,
            actions: Option<Actions>,
            system: Option<&Bound<'_, PyAny>>,
            gamma: Option<crate::arguments::Gamma>,
            bounds: Option<(Vec<f64>, Vec<f64>)>,
            observer: Option<Py<PyAny>>,
        ) -> PyResult<FitResult> {
            let (p, spec) = prepare(py, samples, actions, approximator, "fitted-q-iteration", system, gamma.map(|g| g.0), bounds)?;
            let next = next_actions(py, policy, &p.samples.inner, p.domain.actions)?;
            let method = SampleMethod::FittedPolicyEvaluation { settings: self.inner, next_actions: &next };
            super::fit_samples(py, method, &p, &spec, observer)
        }
    }
}

settings_class! {
    /// LSTD-Q (the evaluation step of Alg. 8.4): the linear `Q̂^h` whose θ solves
    /// `(A/n_s + ridge·I) θ = b/n_s`, `A = Σ φ(x_i,u_i)[φ(x_i,u_i) − γ φ(x'_i, h(x'_i))]ᵀ`,
    /// `b = Σ φ(x_i,u_i) r_i`.
    LstdQ(LstdQSettings) {
        /// Evaluates `policy` (an action index everywhere, a greedy `Policy`, or `h(x'_i)` of
        /// every sample) on `samples` with a linear `approximator` (default: 15 × 9 RBFs); the
        /// other arguments as `FittedQIteration.fit`. A singular system raises `SingularError`.
        #[pyo3(signature = (samples, policy, *, approximator=None, actions=None, system=None, gamma=None, bounds=None))]
        #[allow(clippy::too_many_arguments)]
        fn evaluate(
            &self,
            py: Python<'_>,
            samples: &Bound<'_, PyAny>,
            policy: &Bound<'_, PyAny>,
            approximator: Option<&Bound<'_, PyAny>>,
            actions: Option<Actions>,
            system: Option<&Bound<'_, PyAny>>,
            gamma: Option<crate::arguments::Gamma>,
            bounds: Option<(Vec<f64>, Vec<f64>)>,
        ) -> PyResult<FitResult> {
            let (p, spec) = prepare(py, samples, actions, approximator, "lspi", system, gamma.map(|g| g.0), bounds)?;
            let next = next_actions(py, policy, &p.samples.inner, p.domain.actions)?;
            let method = SampleMethod::LstdQ { settings: self.inner.clone(), next_actions: &next };
            super::fit_samples(py, method, &p, &spec, None)
        }
    }
}

settings_class! {
    /// Fuzzy Q-iteration (Alg. 8.1, model-based): `θ_{ℓ+1,[i,j]} = ρ(x_i,u_j) + γ max_j'
    /// Q̂(f(x_i,u_j), u_j'; θ_ℓ)` on the centres `x_i` of an interpolating basis, until
    /// `‖θ_{ℓ+1} − θ_ℓ‖∞ ≤ tolerance`.
    FuzzyQIteration(rlcontrol::offline::FuzzyQIteration) {
        /// Runs on the model of `system`: a continuous `System` with the discrete `actions`
        /// (default: the system's) and a triangular basis (default 41 × 21 centres), or a
        /// deterministic `FiniteMdp` with one-hot features (its Q-iteration).
        #[pyo3(signature = (system, *, actions=None, approximator=None, observer=None))]
        fn solve(
            &self,
            py: Python<'_>,
            system: &Bound<'_, PyAny>,
            actions: Option<Actions>,
            approximator: Option<&Bound<'_, PyAny>>,
            observer: Option<Py<PyAny>>,
        ) -> PyResult<FitResult> {
            let spec = approximator.map(|a| approximator_spec(py, a)).transpose()?;
            let settings = self.inner;
            if let Ok(mdp) = system.cast::<PyFiniteMdp>() {
                crate::errors::refuse_continuous_options(py, &[("actions", actions.is_some())])?;
                let embedded = Embedded(mdp.get().inner.clone());
                let spec = spec.unwrap_or(ApproximatorSpec::OneHot);
                let (low, high) = state_box(&embedded).py_err(py)?;
                let features = spec.build(&low, &high).py_err(py)?;
                let r = run_detached(py, observer, |w| fuzzy_q_iteration(&settings, &embedded, features, w))?.py_err(py)?;
                let values = ActionList::scalars((0..embedded.0.num_actions()).map(|j| j as f64).collect());
                return fit_result(py, "fuzzy-q-iteration", r, values);
            }
            let continuous = &continuous(system)?.system;
            let values = match actions {
                Some(values) => values.0,
                None => continuous.preset().actions,
            };
            let (low, high) =
                rlcontrol::with_continuous_system!(continuous, s => state_box(s)).py_err(py)?;
            // 41 × 21 centres on a plane; the preset's grid on more state variables (the arm).
            let centres = match low.len() {
                2 => vec![41, 21],
                _ => continuous.preset().triangular_centres,
            };
            let spec = spec.unwrap_or(ApproximatorSpec::Triangular { centres });
            let features = spec.build(&low, &high).py_err(py)?;
            let r = rlcontrol::with_continuous_system!(continuous, s => {
                let d = DiscreteActions::from_list(s.clone(), &values).py_err(py)?;
                run_detached(py, observer, |w| fuzzy_q_iteration(&settings, &d, features, w))?
            })
            .py_err(py)?;
            fit_result(py, "fuzzy-q-iteration", r, values)
        }
    }
}

/// Registers the classes.
pub(super) fn register(module: &Bound<'_, PyModule>) -> PyResult<()> {
    module.add_class::<FittedQIteration>()?;
    module.add_class::<Lspi>()?;
    module.add_class::<ApproximatePolicyIteration>()?;
    module.add_class::<FittedPolicyEvaluation>()?;
    module.add_class::<LstdQ>()?;
    module.add_class::<FuzzyQIteration>()?;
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
        FittedQIteration(rlcontrol::offline::FittedQIteration),
        Lspi(rlcontrol::offline::Lspi),
        ApproximatePolicyIteration(rlcontrol::offline::ApproximatePolicyIteration),
        FittedPolicyEvaluation(rlcontrol::offline::FittedPolicyEvaluation),
        LstdQ(LstdQSettings),
        FuzzyQIteration(rlcontrol::offline::FuzzyQIteration),
    )
}
