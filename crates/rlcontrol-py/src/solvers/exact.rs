//! Q-iteration, policy evaluation, policy iteration and exhaustive policy search: their
//! settings classes and results.

use pyo3::prelude::*;
use rlcontrol::Solver;
use rlcontrol::dp::FixedPolicy;

use super::{index_vector, policy_of, q_array, q_stack, vector};
use crate::arrays::index_array;
use crate::errors::IntoPy;
use crate::mdp::PyFiniteMdp;
use crate::observer::run_detached;
use crate::results::result_class;
use crate::settings::{SettingsView, restore_classes, settings_class};

impl SettingsView for rlcontrol::dp::QIteration {
    const NAME: &'static str = "QIteration";
}

impl SettingsView for rlcontrol::dp::PolicySearch {
    const NAME: &'static str = "PolicySearch";
}

result_class! {
    /// What `QIteration.solve` returns.
    QIterationResult {
        /// `Q_L`, float64 `(S, A)`.
        q: Py<PyAny>,
        /// `V(x) = max_u Q(x, u)`, float64 `(S,)`.
        v: Py<PyAny>,
        /// The greedy policy (ties to the first action), int64 `(S,)`.
        policy: Py<PyAny>,
        /// Number of iterations `L`.
        iterations: usize,
        /// `‖Q_ℓ − Q_{ℓ−1}‖∞` for `ℓ = 1 … L`, float64 `(L,)`.
        residuals: Py<PyAny>,
        /// The guaranteed distance to the optimum, `γ/(1−γ) ‖Q_L − Q_{L−1}‖∞`.
        error_bound: f64,
        /// The notes' cost: `L |X||U| (2+|U|)` function evaluations.
        evaluations: u64,
        /// How the run ended: `converged`, `iteration-limit` or `stopped`.
        termination: String,
        /// `Q_1, …, Q_L` as float64 `(L, S, A)` with `record_iterates=True`, else `(0, S, A)`.
        iterates: Py<PyAny>,
    }
}

result_class! {
    /// What `PolicyEvaluation.solve` returns.
    PolicyEvaluationResult {
        /// `Q^h`, float64 `(S, A)`.
        q: Py<PyAny>,
        /// `V^h(x) = Q^h(x, h(x))`, float64 `(S,)`.
        v: Py<PyAny>,
        /// The evaluated policy `h`, int64 `(S,)`.
        policy: Py<PyAny>,
        /// Sweeps performed (0 for the exact method).
        iterations: usize,
        /// `‖Q^h_τ − Q^h_{τ−1}‖∞` per sweep, float64.
        residuals: Py<PyAny>,
        /// The notes' cost: `4 |X||U|` per sweep (`|X||U|` for the exact method).
        evaluations: u64,
        /// `converged`, `iteration-limit` (the sweep limit) or `stopped`.
        termination: String,
    }
}

result_class! {
    /// What `PolicyIteration.solve` returns.
    PolicyIterationResult {
        /// `Q^h` of the final policy, float64 `(S, A)`.
        q: Py<PyAny>,
        /// `V^h(x) = Q^h(x, h(x))`, float64 `(S,)`.
        v: Py<PyAny>,
        /// The final policy, int64 `(S,)`.
        policy: Py<PyAny>,
        /// Number of evaluated policies `L`.
        iterations: usize,
        /// The evaluated policies `h_0 … h_{L−1}`, int64 `(L, S)`.
        policies: Py<PyAny>,
        /// Sweeps of each evaluation (0 for exact evaluation), int64 `(L,)`.
        evaluation_sweeps: Py<PyAny>,
        /// `‖Q^{h_ℓ} − Q^{h_{ℓ−1}}‖∞` per iteration, float64 `(L,)`.
        residuals: Py<PyAny>,
        /// States whose action each improvement changed, int64 `(L,)`.
        policy_changes: Py<PyAny>,
        /// The notes' cost: sweeps × `4|X||U|` + improvements × `|X||U|`.
        evaluations: u64,
        /// `converged` (the policy is stable), `iteration-limit` or `stopped`.
        termination: String,
        /// `Q^{h_ℓ}` of every iteration as float64 `(L, S, A)` with `record_q=True`, else
        /// `(0, S, A)`.
        q_history: Py<PyAny>,
    }
}

result_class! {
    /// What `PolicySearch.solve` returns.
    PolicySearchResult {
        /// `Q_K^h` of the best policy (K policy backups from 0), float64 `(S, A)`.
        q: Py<PyAny>,
        /// `Q_K^h(x, h(x))`, the K-step returns of the best policy, float64 `(S,)`.
        v: Py<PyAny>,
        /// The best policy, int64 `(S,)`.
        policy: Py<PyAny>,
        /// Its K-step returns from every state, float64 `(S,)`.
        returns: Py<PyAny>,
        /// The horizon K.
        horizon: usize,
        /// Number of policies scored (`|U|^|X|` unless stopped).
        policies: u64,
        /// The same number: the search's iterations.
        iterations: u64,
        /// Empty: the search has no residuals.
        residuals: Py<PyAny>,
        /// The notes' cost: `3 K |U|^|X| |X|`.
        evaluations: u64,
        /// `converged` (every policy scored) or `stopped`.
        termination: String,
    }
}

settings_class! {
    /// Q-iteration (Alg. 3.1/3.2): `Q_{ℓ+1} = T Q_ℓ` from `Q_0 = 0` until the stopping rule
    /// holds.
    QIteration(rlcontrol::dp::QIteration) {
        /// Runs Q-iteration on `mdp`; `observer(iteration, residual)` is called after every
        /// iteration and stops the run by returning False.
        #[pyo3(signature = (mdp, *, observer=None))]
        fn solve(
            &self,
            py: Python<'_>,
            mdp: &Bound<'_, PyFiniteMdp>,
            observer: Option<Py<PyAny>>,
        ) -> PyResult<QIterationResult> {
            let (model, settings) = (&mdp.get().inner, &self.inner);
            let r = run_detached(py, observer, |w| settings.solve_observed(model, w))?.py_err(py)?;
            let (s, a) = (model.num_states(), model.num_actions());
            Ok(QIterationResult {
                v: vector(py, r.q.state_values())?,
                policy: index_vector(py, &r.q.greedy_policy())?,
                q: q_array(py, r.q)?,
                iterations: r.iterations,
                residuals: vector(py, r.residuals)?,
                error_bound: r.error_bound,
                evaluations: r.evaluations,
                termination: r.termination.name().to_string(),
                iterates: q_stack(py, &r.iterates, s, a)?,
            })
        }
    }
}

settings_class! {
    /// Policy evaluation (Alg. 3.4/3.5 or one sparse linear solve): `Q^h` of a fixed policy.
    PolicyEvaluation(rlcontrol::dp::PolicyEvaluation) {
        /// Evaluates `policy` (one action index per state) on `mdp` from `Q = 0`;
        /// `observer(sweep, residual)` sees every sweep.
        #[pyo3(signature = (mdp, policy, *, observer=None))]
        fn solve(
            &self,
            py: Python<'_>,
            mdp: &Bound<'_, PyFiniteMdp>,
            policy: &Bound<'_, PyAny>,
            observer: Option<Py<PyAny>>,
        ) -> PyResult<PolicyEvaluationResult> {
            let (model, settings) = (&mdp.get().inner, &self.inner);
            let policy = policy_of(py, policy, model.num_states())?;
            let problem = FixedPolicy { mdp: model, policy: &policy };
            let r = run_detached(py, observer, |w| settings.solve_observed(&problem, w))?.py_err(py)?;
            Ok(PolicyEvaluationResult {
                v: vector(py, r.q.policy_values(&policy))?,
                policy: index_vector(py, &policy)?,
                q: q_array(py, r.q)?,
                iterations: r.sweeps,
                residuals: vector(py, r.residuals)?,
                evaluations: r.evaluations,
                termination: r.termination.name().to_string(),
            })
        }
    }
}

settings_class! {
    /// Policy iteration (Alg. 3.3): evaluate `Q^{h_ℓ}`, improve greedily, until the policy is
    /// stable.
    PolicyIteration(rlcontrol::dp::PolicyIteration) {
        /// Runs policy iteration on `mdp`; `observer(iteration, changed_actions)` is called
        /// after every improvement.
        #[pyo3(signature = (mdp, *, observer=None))]
        fn solve(
            &self,
            py: Python<'_>,
            mdp: &Bound<'_, PyFiniteMdp>,
            observer: Option<Py<PyAny>>,
        ) -> PyResult<PolicyIterationResult> {
            let (model, settings) = (&mdp.get().inner, &self.inner);
            let r = run_detached(py, observer, |w| settings.solve_observed(model, w))?.py_err(py)?;
            let (s, a) = (model.num_states(), model.num_actions());
            let policies: Vec<usize> = r.policies.iter().flatten().copied().collect();
            Ok(PolicyIterationResult {
                v: vector(py, r.q.policy_values(&r.policy))?,
                policy: index_vector(py, &r.policy)?,
                q: q_array(py, r.q)?,
                iterations: r.iterations,
                policies: index_array(py, &[r.policies.len(), s], policies)?,
                evaluation_sweeps: index_vector(py, &r.evaluation_sweeps)?,
                residuals: vector(py, r.residuals)?,
                policy_changes: index_vector(py, &r.policy_changes)?,
                evaluations: r.evaluations,
                termination: r.termination.name().to_string(),
                q_history: q_stack(py, &r.q_history, s, a)?,
            })
        }
    }
}

settings_class! {
    /// Exhaustive policy search: every deterministic policy scored by its K-step returns from
    /// every state, the best kept.
    PolicySearch(rlcontrol::dp::PolicySearch) {
        /// Scores every policy of `mdp`; `observer(block, best_score)` is called after every
        /// block of 65536 policies.
        #[pyo3(signature = (mdp, *, observer=None))]
        fn solve(
            &self,
            py: Python<'_>,
            mdp: &Bound<'_, PyFiniteMdp>,
            observer: Option<Py<PyAny>>,
        ) -> PyResult<PolicySearchResult> {
            let (model, settings) = (&mdp.get().inner, &self.inner);
            let r = run_detached(py, observer, |w| settings.solve_observed(model, w))?.py_err(py)?;
            Ok(PolicySearchResult {
                v: vector(py, r.q.policy_values(&r.policy))?,
                policy: index_vector(py, &r.policy)?,
                q: q_array(py, r.q)?,
                returns: vector(py, r.returns)?,
                horizon: r.horizon,
                policies: r.policies,
                iterations: r.policies,
                residuals: vector(py, Vec::new())?,
                evaluations: r.evaluations,
                termination: r.termination.name().to_string(),
            })
        }
    }
}

/// Registers the classes.
pub(super) fn register(module: &Bound<'_, PyModule>) -> PyResult<()> {
    module.add_class::<QIteration>()?;
    module.add_class::<QIterationResult>()?;
    module.add_class::<PolicyEvaluation>()?;
    module.add_class::<PolicyEvaluationResult>()?;
    module.add_class::<PolicyIteration>()?;
    module.add_class::<PolicyIterationResult>()?;
    module.add_class::<PolicySearch>()?;
    module.add_class::<PolicySearchResult>()?;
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
        QIteration(rlcontrol::dp::QIteration),
        PolicyEvaluation(rlcontrol::dp::PolicyEvaluation),
        PolicyIteration(rlcontrol::dp::PolicyIteration),
        PolicySearch(rlcontrol::dp::PolicySearch),
    )
}
