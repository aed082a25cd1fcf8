//! The offline approximate methods: fuzzy Q-iteration (on a system's model), fitted
//! Q-iteration with every regressor (linear bases, LLR, extra-trees), LSPI, LSTD-Q,
//! approximate policy iteration and fitted policy evaluation (on samples), cross-entropy policy
//! search over RBF policies (on a system's simulation), one settings class each; transition
//! samples as a `Samples` class (arrays in, arrays out, the library's files) and
//! `collect_samples` on the built-in systems. Every method returns a `FitResult` holding
//! the learned `QFunction`, its greedy `Policy` and the history.
//!
//! The state box (over which bases are laid and LLR's distance is scaled) and γ come from the
//! system the samples belong to, or from `bounds=`/`gamma=`; without either the box is that of
//! the samples.

mod methods;
mod policy_search;
mod samples;

pub(crate) use crate::settings::approximator_spec;
pub(crate) use samples::{PySamples, collect_samples};

use pyo3::prelude::*;
use pyo3::types::PyDict;
use rlcontrol::approx::ApproximatorSpec;
use rlcontrol::data::Samples;
use rlcontrol::experiment::{FitDomain, FitResult as LibraryFit, SampleMethod};
use rlcontrol::mdp::{ActionList, Embedded, System, state_box};

use crate::actions::Actions;
use crate::arrays::{index_vector, vector};
use crate::arrays::{indices, reals};
use crate::errors::{IntoPy, invalid};
use crate::learned::PyQFunction;
use crate::mdp::PyFiniteMdp;
use crate::observer::run_detached;
use crate::results::{plot_with, plotted_result};
use crate::systems::PySystem;
use rlcontrol::experiment::presets;
use samples::samples_from_arrays;

/// The continuous system behind `system`, or a type error naming it (the callers that also
/// take a FiniteMdp have taken it before).
pub(crate) fn continuous<'a>(system: &'a Bound<'_, PyAny>) -> PyResult<&'a PySystem> {
    if let Ok(s) = system.cast::<PySystem>() {
        return Ok(s.get());
    }
    let message = if system.cast::<PyFiniteMdp>().is_ok() {
        "system is a FiniteMdp; this method needs a continuous System \
         (rlcontrol.systems.build(name))"
            .to_string()
    } else {
        format!(
            "system is a {}; expected a System (rlcontrol.systems.build(name)), or a FiniteMdp \
             where the method takes one",
            system.get_type().name()?
        )
    };
    Err(pyo3::exceptions::PyTypeError::new_err(message))
}

/// What a sample-based method runs on: the samples, γ and the state box.
pub(crate) struct Problem {
    pub(crate) samples: PySamples,
    pub(crate) domain: FitDomain,
}

/// The samples (a `Samples` or the five arrays), γ and the state box of a fit.
fn problem(
    py: Python<'_>,
    samples: &Bound<'_, PyAny>,
    actions: Option<Actions>,
    system: Option<&Bound<'_, PyAny>>,
    gamma: Option<f64>,
    bounds: Option<(Vec<f64>, Vec<f64>)>,
) -> PyResult<Problem> {
    let samples = if let Ok(s) = samples.cast::<PySamples>() {
        if actions.is_some() {
            return Err(invalid(
                py,
                "actions applies to sample arrays; Samples have their action values",
            ));
        }
        let s = s.get();
        PySamples {
            inner: s.inner.clone(),
            action_values: s.action_values.clone(),
        }
    } else {
        let items: Vec<Bound<'_, PyAny>> =
            samples.try_iter().and_then(|i| i.collect()).map_err(|_| {
                invalid(
                    py,
                    "samples: a Samples, or the five arrays (x, u, r, x_next, terminal)",
                )
            })?;
        let [x, u, r, xn, t] = &items[..] else {
            return Err(invalid(
                py,
                format!(
                    "samples: {} arrays; expected (x, u, r, x_next, terminal)",
                    items.len()
                ),
            ));
        };
        // The action values: those given, else the system's own (its preset's discrete
        // actions, a finite model's indices), so that `u` holding indices means the system's
        // actions and an index beyond them is refused.
        let values = match (actions, system) {
            (Some(values), _) => Some(ActionList::from(values)),
            (None, Some(s)) => Some(system_actions(s)?),
            (None, None) => None,
        };
        samples_from_arrays(py, [x, u, r, xn, t], values)?
    };
    let (system_gamma, system_box) = match system {
        None => (None, None),
        Some(s) => match s.cast::<PyFiniteMdp>() {
            Ok(mdp) => {
                let e = Embedded(mdp.get().inner.clone());
                (Some(e.gamma()), Some(state_box(&e).py_err(py)?))
            }
            Err(_) => rlcontrol::with_continuous_system!(&continuous(s)?.system, c => {
                (Some(c.gamma()), Some(state_box(c).py_err(py)?))
            }),
        },
    };
    let Some(gamma) = gamma.or(system_gamma) else {
        return Err(invalid(
            py,
            "give gamma, or the system the samples come from",
        ));
    };
    let (low, high) = match bounds.or(system_box) {
        Some(b) => b,
        None => sample_box(&samples.inner),
    };
    let d = samples.inner.dimension;
    if low.len() != d || high.len() != d {
        return Err(invalid(
            py,
            format!(
                "bounds of dimension {} for samples of dimension {d}",
                low.len()
            ),
        ));
    }
    let actions = samples.action_values.len();
    Ok(Problem {
        samples,
        domain: FitDomain {
            low,
            high,
            gamma,
            actions,
        },
    })
}

/// The discrete actions of the system samples come from: a continuous system's preset
/// actions, or a finite model's action indices as values.
fn system_actions(system: &Bound<'_, PyAny>) -> PyResult<ActionList> {
    if let Ok(mdp) = system.cast::<PyFiniteMdp>() {
        let count = mdp.get().inner.num_actions();
        return Ok(ActionList::scalars((0..count).map(|j| j as f64).collect()));
    }
    Ok(continuous(system)?.system.preset().actions)
}

/// The smallest box holding every state and next state.
fn sample_box(s: &Samples) -> (Vec<f64>, Vec<f64>) {
    let d = s.dimension.max(1);
    let mut low = vec![f64::INFINITY; d];
    let mut high = vec![f64::NEG_INFINITY; d];
    for x in s.states.chunks(d).chain(s.next_states.chunks(d)) {
        for k in 0..d {
            low[k] = low[k].min(x[k]);
            high[k] = high[k].max(x[k]);
        }
    }
    (low, high)
}

plotted_result! {
    /// What the offline methods return.
    FitResult("FitResult") {
        /// The fitted Q-function (`QFunction`).
        q: Py<PyAny>,
        /// Its greedy policy (`Policy`), callable on states.
        policy: Py<PyAny>,
        /// The method: `fuzzy-q-iteration`, `fitted-q-iteration`, `lspi`, `lstd-q`,
        /// `approximate-policy-iteration`, `fitted-policy-evaluation` or `cross-entropy`.
        algorithm: String,
        /// Iterations (fits, policy evaluations, sweeps) performed.
        iterations: usize,
        /// The residual of each iteration (change of θ or of the targets; the spread of the
        /// sampling distribution for cross-entropy policy search), float64.
        residuals: Py<PyAny>,
        /// `converged`, `oscillating`, `iteration-limit`, `diverged` or `stopped`.
        termination: String,
        /// The period of an oscillation, else None.
        period: Option<usize>,
        /// The amplitude of an oscillation, else None.
        amplitude: Option<f64>,
        /// The ridge term used (LSPI, LSTD-Q), else None.
        ridge: Option<f64>,
        /// The number of parameters of a linear approximator (of an RBF policy: `N (2D + 1)`),
        /// else None.
        parameters: Option<usize>,
        /// Samples whose greedy next action changed, per iteration (LSPI, approximate policy
        /// iteration), int64.
        policy_changes: Py<PyAny>,
        /// Fitted sweeps of each policy evaluation (approximate policy iteration), int64.
        evaluation_sweeps: Py<PyAny>,
        /// The number of samples (0 for fuzzy Q-iteration).
        samples: usize,
    }
    methods {
        /// Heat maps of the greedy policy and of `V(x) = max_u Q(x, u)` over the 2-D state box
        /// (bars for a one-dimensional, finite state set); `system=` or `bounds=` give the box
        /// (a matplotlib Figure).
        #[pyo3(signature = (**kwargs))]
        fn plot<'py>(slf: &Bound<'py, Self>, kwargs: Option<&Bound<'py, PyDict>>) -> PyResult<Bound<'py, PyAny>> {
            plot_with(slf.as_any(), "plot_fit", kwargs)
        }

        /// `policy.rollout(system, initial, steps)`: the greedy trajectory.
        #[pyo3(signature = (system, initial=None, steps=None))]
        fn rollout<'py>(slf: &Bound<'py, Self>, system: &Bound<'py, PyAny>, initial: Option<&Bound<'py, PyAny>>, steps: Option<crate::arguments::Steps>) -> PyResult<Bound<'py, PyAny>> {
            let steps = steps.map(|s| s.0);
            slf.getattr("policy")?.call_method1("rollout", (system, initial, steps))
        }
    }
}

/// The result class of a library fit (the Q-function with its action values).
pub(crate) fn fit_result(
    py: Python<'_>,
    algorithm: &str,
    r: LibraryFit,
    values: ActionList,
) -> PyResult<FitResult> {
    let q = PyQFunction::new(r.q, values).py_err(py)?;
    let policy = q.policy();
    Ok(FitResult {
        q: Py::new(py, q)?.into_any(),
        policy: Py::new(py, policy)?.into_any(),
        algorithm: algorithm.to_string(),
        iterations: r.iterations,
        residuals: vector(py, r.residuals)?,
        termination: r.termination.name().to_string(),
        period: r.termination.period(),
        amplitude: r.termination.amplitude(),
        ridge: r.ridge,
        parameters: r.parameters,
        policy_changes: index_vector(py, &r.policy_changes)?,
        evaluation_sweeps: index_vector(py, &r.evaluation_sweeps)?,
        samples: r.samples.len(),
    })
}

/// The problem of a sample-based method (the samples, γ, the box) and its approximator.
#[allow(clippy::too_many_arguments)]
fn prepare(
    py: Python<'_>,
    samples: &Bound<'_, PyAny>,
    actions: Option<Actions>,
    approximator: Option<&Bound<'_, PyAny>>,
    algorithm: &str,
    system: Option<&Bound<'_, PyAny>>,
    gamma: Option<f64>,
    bounds: Option<(Vec<f64>, Vec<f64>)>,
) -> PyResult<(Problem, ApproximatorSpec)> {
    let p = problem(py, samples, actions, system, gamma, bounds)?;
    // The default is the library's: the system's preset, or the one for samples of a dimension.
    let spec = match (approximator, system.and_then(|s| s.cast::<PySystem>().ok())) {
        (Some(a), _) => approximator_spec(py, a)?,
        (None, Some(system)) => presets::fit_approximator(algorithm, &system.get().system.preset()),
        (None, None) => presets::samples_approximator(algorithm, p.domain.low.len()),
    };
    Ok((p, spec))
}

/// Runs `method` on the problem's samples with `spec`, detached from the interpreter, with
/// Ctrl-C and the observer.
fn fit_samples(
    py: Python<'_>,
    method: SampleMethod<'_>,
    p: &Problem,
    spec: &ApproximatorSpec,
    observer: Option<Py<PyAny>>,
) -> PyResult<FitResult> {
    let samples = p.samples.inner.clone();
    let r = run_detached(py, observer, |w| method.fit(spec, samples, &p.domain, w))?.py_err(py)?;
    fit_result(py, method.name(), r, p.samples.action_values.clone())
}

/// The next actions `h(x'_i)` of an evaluated policy: an action index everywhere, one index per
/// sample, or a greedy `Policy` evaluated at the next states.
pub(crate) fn next_actions(
    py: Python<'_>,
    policy: &Bound<'_, PyAny>,
    samples: &Samples,
    actions: usize,
) -> PyResult<Vec<usize>> {
    if let Ok(p) = policy.cast::<crate::learned::PyPolicy>() {
        let next = reals(
            py,
            &[samples.len(), samples.dimension],
            samples.next_states.clone(),
        )?;
        let indices = p.call_method1("indices", (next,))?;
        return crate::arrays::indices(&indices, "policy").map(|(_, v)| v);
    }
    if let Ok(u) = policy.extract::<usize>() {
        if u >= actions {
            return Err(invalid(
                py,
                format!("policy = {u}: an action index below {actions} (the samples' actions)"),
            ));
        }
        return Ok(vec![u; samples.len()]);
    }
    let (shape, values) = indices(policy, "policy")?;
    if shape != [samples.len()] {
        return Err(invalid(
            py,
            format!(
                "policy of shape {shape:?}: give an action index, a Policy, or h(x'_i) for every sample ({},)",
                samples.len()
            ),
        ));
    }
    if let Some(u) = values.iter().find(|&&u| u >= actions) {
        return Err(invalid(
            py,
            format!("policy holds action {u}, out of range ({actions} actions)"),
        ));
    }
    Ok(values)
}

/// Registers the classes and functions.
pub(crate) fn register(module: &Bound<'_, PyModule>) -> PyResult<()> {
    module.add_class::<PySamples>()?;
    module.add_class::<FitResult>()?;
    methods::register(module)?;
    policy_search::register(module)?;
    module.add_function(wrap_pyfunction!(collect_samples, module)?)?;
    Ok(())
}

/// Rebuilds pickled settings of these classes.
pub(crate) fn restore(
    py: Python<'_>,
    name: &str,
    text: &str,
    given: &[String],
) -> Option<PyResult<Py<PyAny>>> {
    methods::restore(py, name, text, given)
        .or_else(|| policy_search::restore(py, name, text, given))
}
