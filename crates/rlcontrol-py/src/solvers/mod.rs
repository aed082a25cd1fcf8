//! The exact DP solvers: one settings class each (constructed from keywords that mirror the
//! library's settings and defaults) with a `solve` method that runs the library's solver with
//! the interpreter released and returns a result class of NumPy arrays.

use pyo3::prelude::*;
use rlcontrol::Solver;
use rlcontrol::dp::{EvaluationMethod, FixedPolicy};
use rlcontrol::tabular::QTable;
use serde_json::{Map, Value};

use crate::arrays::{index_array, indices, reals};
use crate::errors::{IntoPy, invalid};
use crate::mdp::PyFiniteMdp;
use crate::observer::run_detached;
use crate::results::result_class;
use crate::settings::{SettingsView, settings_class};

impl SettingsView for rlcontrol::dp::QIteration {
    const NAME: &'static str = "QIteration";
}

impl SettingsView for rlcontrol::dp::PolicySearch {
    const NAME: &'static str = "PolicySearch";
}

/// The keywords of an evaluation method inside a flat view: the method's name and, for the
/// iterative method, its tolerance and sweep limit (None for the exact method).
struct EvaluationKeys {
    method: &'static str,
    tolerance: &'static str,
    max_sweeps: &'static str,
}

impl EvaluationKeys {
    /// Moves the library's `{"kind": ..., "tolerance": ..., "max_sweeps": ...}` at
    /// `self.method` into the three flat keywords.
    fn flatten(&self, view: &mut Map<String, Value>) {
        let nested = view.remove(self.method).unwrap_or(Value::Null);
        let kind = nested.get("kind").cloned().unwrap_or(Value::Null);
        let tolerance = nested.get("tolerance").cloned().unwrap_or(Value::Null);
        let sweeps = nested.get("max_sweeps").cloned().unwrap_or(Value::Null);
        view.insert(self.method.into(), kind);
        view.insert(self.tolerance.into(), tolerance);
        view.insert(self.max_sweeps.into(), sweeps);
    }

    /// The view with `given` applied: a tolerance or sweep limit given with the exact method
    /// is an error; switching to the iterative method restores their defaults.
    fn merge(
        &self,
        mut base: Map<String, Value>,
        mut given: Map<String, Value>,
    ) -> rlcontrol::Result<Map<String, Value>> {
        let method = given
            .get(self.method)
            .or_else(|| base.get(self.method))
            .cloned()
            .unwrap_or(Value::Null);
        let was_iterative = base.get(self.method) == Some(&Value::from("iterative"));
        let defaults = match EvaluationMethod::default() {
            EvaluationMethod::Iterative {
                tolerance,
                max_sweeps,
            } => (Value::from(tolerance), Value::from(max_sweeps)),
            EvaluationMethod::Exact => (Value::Null, Value::Null),
        };
        match method.as_str() {
            Some("exact") => {
                for key in [self.tolerance, self.max_sweeps] {
                    if let Some(value) = given.remove(key).filter(|v| !v.is_null()) {
                        return Err(rlcontrol::Error::setting(
                            key,
                            value,
                            &format!(
                                "None with {}='exact' (it applies to 'iterative')",
                                self.method
                            ),
                        ));
                    }
                    base.insert(key.into(), Value::Null);
                }
            }
            Some("iterative") => {
                for (key, default) in [
                    (self.tolerance, &defaults.0),
                    (self.max_sweeps, &defaults.1),
                ] {
                    let value = match given.remove(key) {
                        Some(v) if !v.is_null() => v,
                        _ if was_iterative && base.get(key).is_some_and(|v| !v.is_null()) => {
                            base[key].clone()
                        }
                        _ => default.clone(),
                    };
                    base.insert(key.into(), value);
                }
            }
            _ => {
                return Err(rlcontrol::Error::setting(
                    self.method,
                    method,
                    "'iterative' or 'exact'",
                ));
            }
        }
        base.extend(given);
        Ok(base)
    }

    /// The library's nested object from the three flat keywords.
    fn nest(&self, view: &mut Map<String, Value>) {
        let kind = view.remove(self.method).unwrap_or(Value::Null);
        let tolerance = view.remove(self.tolerance).unwrap_or(Value::Null);
        let sweeps = view.remove(self.max_sweeps).unwrap_or(Value::Null);
        let mut nested = Map::new();
        nested.insert("kind".into(), kind.clone());
        if kind.as_str() == Some("iterative") {
            nested.insert("tolerance".into(), tolerance);
            nested.insert("max_sweeps".into(), sweeps);
        }
        view.insert(self.method.into(), Value::Object(nested));
    }
}

const EVALUATION_OF_PE: EvaluationKeys = EvaluationKeys {
    method: "method",
    tolerance: "tolerance",
    max_sweeps: "max_sweeps",
};

const EVALUATION_OF_PI: EvaluationKeys = EvaluationKeys {
    method: "evaluation",
    tolerance: "evaluation_tolerance",
    max_sweeps: "max_sweeps",
};

impl SettingsView for rlcontrol::dp::PolicyEvaluation {
    const NAME: &'static str = "PolicyEvaluation";

    fn view(&self) -> Map<String, Value> {
        let mut view = serialized(self);
        EVALUATION_OF_PE.flatten(&mut view);
        ordered(view, &["method", "tolerance", "max_sweeps", "parallelism"])
    }

    fn merge(
        base: Map<String, Value>,
        given: Map<String, Value>,
    ) -> rlcontrol::Result<Map<String, Value>> {
        EVALUATION_OF_PE.merge(base, given)
    }

    fn unview(mut view: Map<String, Value>) -> rlcontrol::Result<Map<String, Value>> {
        EVALUATION_OF_PE.nest(&mut view);
        Ok(view)
    }
}

impl SettingsView for rlcontrol::dp::PolicyIteration {
    const NAME: &'static str = "PolicyIteration";

    fn view(&self) -> Map<String, Value> {
        let mut view = serialized(self);
        EVALUATION_OF_PI.flatten(&mut view);
        ordered(
            view,
            &[
                "evaluation",
                "evaluation_tolerance",
                "max_sweeps",
                "max_iterations",
                "initial_policy",
                "tie_tolerance",
                "warm_start",
                "record_q",
                "parallelism",
            ],
        )
    }

    fn merge(
        base: Map<String, Value>,
        given: Map<String, Value>,
    ) -> rlcontrol::Result<Map<String, Value>> {
        EVALUATION_OF_PI.merge(base, given)
    }

    fn unview(mut view: Map<String, Value>) -> rlcontrol::Result<Map<String, Value>> {
        EVALUATION_OF_PI.nest(&mut view);
        Ok(view)
    }
}

/// The serde object of `settings`.
pub(crate) fn serialized<S: serde::Serialize>(settings: &S) -> Map<String, Value> {
    match serde_json::to_value(settings) {
        Ok(Value::Object(map)) => map,
        _ => Map::new(),
    }
}

/// `view` with the keys in `order` first, in that order.
pub(crate) fn ordered(mut view: Map<String, Value>, order: &[&str]) -> Map<String, Value> {
    let mut out = Map::new();
    for key in order {
        if let Some(v) = view.remove(*key) {
            out.insert((*key).to_string(), v);
        }
    }
    out.extend(view);
    out
}

/// A Q-table as a `(S, A)` array.
pub(crate) fn q_array(py: Python<'_>, q: &QTable) -> PyResult<Py<PyAny>> {
    reals(py, &[q.num_states(), q.num_actions()], q.values().to_vec())
}

/// Q-tables as one `(L, S, A)` array.
pub(crate) fn q_stack(
    py: Python<'_>,
    tables: &[QTable],
    states: usize,
    actions: usize,
) -> PyResult<Py<PyAny>> {
    let mut values = Vec::with_capacity(tables.len() * states * actions);
    for q in tables {
        values.extend_from_slice(q.values());
    }
    reals(py, &[tables.len(), states, actions], values)
}

/// A vector of reals as a 1-D array.
pub(crate) fn vector(py: Python<'_>, values: Vec<f64>) -> PyResult<Py<PyAny>> {
    let n = values.len();
    reals(py, &[n], values)
}

/// A vector of indices as a 1-D int64 array.
pub(crate) fn index_vector(py: Python<'_>, values: &[usize]) -> PyResult<Py<PyAny>> {
    index_array(py, &[values.len()], values.iter().copied())
}

/// A policy given from Python: one action index per state of `mdp`.
fn policy_of(py: Python<'_>, policy: &Bound<'_, PyAny>, states: usize) -> PyResult<Vec<usize>> {
    let (shape, values) = indices(policy, "policy")?;
    if shape.len() != 1 {
        return Err(invalid(
            py,
            format!(
                "policy has {} dimensions; expected one action per state ({states},)",
                shape.len()
            ),
        ));
    }
    Ok(values)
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
    ///
    /// Keywords (defaults): `tolerance=1e-9` (ε_QI ≥ 0), `stopping='residual'` (or
    /// `'distance-to-optimum'`: `γ/(1−γ)` times the residual), `max_iterations=10000`,
    /// `record_iterates=False`, `parallelism='rayon'` (or `'sequential'`; same results).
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
                q: q_array(py, &r.q)?,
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
    ///
    /// Keywords (defaults): `method='iterative'` (or `'exact'`), `tolerance=1e-9` and
    /// `max_sweeps=100000` (iterative only), `parallelism='rayon'`.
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
                q: q_array(py, &r.q)?,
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
    ///
    /// Keywords (defaults): `evaluation='iterative'` (or `'exact'`),
    /// `evaluation_tolerance=1e-9` and `max_sweeps=100000` (iterative only),
    /// `max_iterations=1000`, `initial_policy=None` (action 0 everywhere),
    /// `tie_tolerance=None` (from the evaluation's accuracy), `warm_start=False`,
    /// `record_q=False`, `parallelism='rayon'`.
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
                q: q_array(py, &r.q)?,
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
    ///
    /// Keywords (defaults): `accuracy=0.01` (ε_MC > 0, which gives K), `horizon=None` (a K of
    /// your own), `max_policies=16777216`, `parallelism='rayon'`.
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
            let solved = run_detached(py, observer, |w| {
                let r = settings.solve_observed(model, w)?;
                // Q_K^h(x,u) = r̄(x,u) + γ Σ f̃ R^h_{K−1}(x'): K policy backups from 0, so that
                // Q_K^h(x, h(x)) is the K-step return the search scored (as the CLI reports).
                let q = if r.horizon == 0 {
                    QTable::zeros(model.num_states(), model.num_actions())
                } else {
                    let evaluation = rlcontrol::dp::PolicyEvaluation {
                        method: EvaluationMethod::Iterative {
                            tolerance: 0.0,
                            max_sweeps: r.horizon,
                        },
                        ..Default::default()
                    };
                    evaluation.solve(&FixedPolicy { mdp: model, policy: &r.policy })?.q
                };
                Ok((r, q))
            })?;
            let (r, q) = solved.py_err(py)?;
            Ok(PolicySearchResult {
                v: vector(py, q.policy_values(&r.policy))?,
                policy: index_vector(py, &r.policy)?,
                q: q_array(py, &q)?,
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
    ///
    /// Keywords (defaults): `tolerance=1e-9`, `stopping='sup-norm'` (or `'span'`),
    /// `max_iterations=10000`, `sweep='jacobi'` (or `'gauss-seidel'`), `initial_value=None`
    /// (`V_0 = 0`), `parallelism='rayon'`.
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
    ///
    /// Keywords (defaults): `tolerance=1e-9`, `max_iterations=10000`,
    /// `reference_state=None` (the last state), `parallelism='rayon'`.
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
    ///
    /// Keywords (defaults): `tolerance=1e-9`, `evaluation_tolerance=1e-9`,
    /// `evaluation_sweeps=10`, `max_iterations=100000`, `initial_value=None`
    /// (`(min r̄)/(1−γ)`), `parallelism='rayon'`.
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
            })
        }
    }
}

settings_class! {
    /// Finite-horizon backward induction: `V_N = terminal_values`,
    /// `V_n(x) = max_u [r̄(x,u) + γ Σ f̃ V_{n+1}(x')]` for `n = N−1 … 0`.
    ///
    /// Keywords (defaults): `horizon=10` (N ≥ 1), `terminal_values=None` (0),
    /// `parallelism='rayon'`.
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

/// Registers the solver classes.
pub(crate) fn register(module: &Bound<'_, PyModule>) -> PyResult<()> {
    module.add_class::<QIteration>()?;
    module.add_class::<QIterationResult>()?;
    module.add_class::<PolicyEvaluation>()?;
    module.add_class::<PolicyEvaluationResult>()?;
    module.add_class::<PolicyIteration>()?;
    module.add_class::<PolicyIterationResult>()?;
    module.add_class::<PolicySearch>()?;
    module.add_class::<PolicySearchResult>()?;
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

/// Rebuilds pickled settings (what unpickling calls): the class name and the library's JSON.
#[pyfunction]
#[pyo3(name = "_restore_settings")]
pub(crate) fn restore_settings(py: Python<'_>, name: &str, text: &str) -> PyResult<Py<PyAny>> {
    use crate::settings::from_text;
    macro_rules! restore {
        ($($class:ident($inner:ty)),* $(,)?) => {
            match name {
                $(<$inner as SettingsView>::NAME => {
                    Ok(Py::new(py, $class { inner: from_text::<$inner>(py, text)? })?.into_any())
                })*
                "OptimisticPlanning" => crate::planning::restore(py, text),
                _ => Err(invalid(py, format!("no settings class named {name:?}"))),
            }
        };
    }
    restore!(
        QIteration(rlcontrol::dp::QIteration),
        PolicyEvaluation(rlcontrol::dp::PolicyEvaluation),
        PolicyIteration(rlcontrol::dp::PolicyIteration),
        PolicySearch(rlcontrol::dp::PolicySearch),
        ValueIteration(rlcontrol::dp::ValueIteration),
        RelativeValueIteration(rlcontrol::dp::RelativeValueIteration),
        ModifiedPolicyIteration(rlcontrol::dp::ModifiedPolicyIteration),
        FiniteHorizon(rlcontrol::dp::FiniteHorizon),
    )
}
