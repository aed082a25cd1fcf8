//! Optimistic planning (Alg. 3.6) on the built-in deterministic systems: finite models
//! (a state index) and the continuous systems with a list of discrete actions (a state as its
//! coordinates, `[angle, velocity]` for the DC motor); stochastic optimistic planning (OP-MDP,
//! Buşoniu & Munos 2012, or an open-loop tree) on stochastic finite models.

use pyo3::prelude::*;
use rlcontrol::Solver;
use rlcontrol::data::VectorState;
use rlcontrol::dp::{
    ClosedLoop, FINITE_CLOSED_LOOP_STEPS, PlanDecision as Decision,
    PlannedTrajectory as Trajectory, RootValues, StochasticDecision,
};
use rlcontrol::mdp::{ActionList, ActionValue, DiscreteActions, System};
use rlcontrol::systems::ContinuousSystem;
use rlcontrol::with_continuous_system;

use crate::actions::Actions;
use crate::arguments::Steps;
use crate::arrays::vector;
use crate::arrays::{Real, index_array, reals};
use crate::errors::{IntoPy, invalid, to_py};
use crate::mdp::PyFiniteMdp;
use crate::observer::run_detached;
use crate::results::result_class;
use crate::settings::{SettingsView, restore_classes, settings_class};
use crate::systems::PySystem;

impl SettingsView for rlcontrol::dp::OptimisticPlanning {
    const NAME: &'static str = "OptimisticPlanning";
}

impl SettingsView for rlcontrol::dp::StochasticPlanning {
    const NAME: &'static str = "StochasticOptimisticPlanning";
}

result_class! {
    /// One decision of optimistic planning.
    PlanDecision {
        /// The chosen action index.
        action: usize,
        /// `r_u + γ V(child_u)` of each root action, in rewards rescaled to `[0, 1]`,
        /// float64 `(M,)`.
        values: Py<PyAny>,
        /// Expansions performed (fewer than asked when a terminal path was proven best).
        expansions: usize,
        /// Depth of the deepest node of the tree.
        depth: usize,
        /// The notes' cost: one evaluation of `f` and of `ρ` per created node.
        evaluations: u64,
    }
}

result_class! {
    /// A trajectory of receding-horizon control by optimistic planning.
    PlannedTrajectory {
        /// The states `x_0 … x_{K−1}`: int64 `(K,)` for a finite system, float64 `(K, D)`
        /// for a continuous one.
        states: Py<PyAny>,
        /// The applied action indices, int64 `(K,)`.
        actions: Py<PyAny>,
        /// The rewards `r_1 … r_K`, float64 `(K,)`.
        rewards: Py<PyAny>,
        /// Each decision's root values (the lower bounds `L(x_k, u)` of the stochastic
        /// planner), float64 `(K, M)`.
        values: Py<PyAny>,
        /// The state reached after the last step (an int, or a float64 array `(D,)`).
        final_state: Py<PyAny>,
        /// `Σ_k γ^k r_{k+1}` over the steps taken.
        discounted_return: f64,
        /// Whether a terminal state ended the trajectory early.
        terminated: bool,
        /// The total cost of all decisions.
        evaluations: u64,
        /// `converged` (the steps were taken or a terminal state reached) or `stopped`.
        termination: String,
    }
}

impl PlanDecision {
    fn from(py: Python<'_>, d: Decision) -> PyResult<Self> {
        Ok(PlanDecision {
            action: d.action,
            values: vector(py, d.values)?,
            expansions: d.expansions,
            depth: d.depth,
            evaluations: d.evaluations,
        })
    }
}

/// A trajectory's arrays; `state` gives the components of a state.
fn trajectory<X: Clone, D: RootValues>(
    py: Python<'_>,
    t: Trajectory<X, D>,
    actions: usize,
    states: impl Fn(&[X]) -> PyResult<Py<PyAny>>,
    final_state: Py<PyAny>,
) -> PyResult<PlannedTrajectory> {
    let k = t.steps.len();
    let visited: Vec<X> = t.steps.iter().map(|s| s.state.clone()).collect();
    let mut values = Vec::with_capacity(k * actions);
    for step in &t.steps {
        values.extend_from_slice(step.decision.root_values());
    }
    Ok(PlannedTrajectory {
        states: states(&visited)?,
        actions: index_array(py, &[k], t.steps.iter().map(|s| s.action))?,
        rewards: vector(py, t.steps.iter().map(|s| s.reward).collect())?,
        values: reals(py, &[k, actions], values)?,
        final_state,
        discounted_return: t.discounted_return,
        terminated: t.terminated,
        evaluations: t.evaluations,
        termination: t.termination.name().to_string(),
    })
}

/// The system a planner runs on.
enum Target<'a> {
    Finite(&'a rlcontrol::mdp::FiniteMdp),
    /// A continuous system with the discrete actions to plan over.
    Continuous(&'a ContinuousSystem, ActionList),
}

fn target<'a>(
    py: Python<'_>,
    system: &'a Bound<'_, PyAny>,
    actions: Option<Actions>,
) -> PyResult<(Target<'a>, usize)> {
    if let Ok(mdp) = system.cast::<PyFiniteMdp>() {
        if actions.is_some() {
            return Err(invalid(
                py,
                "actions applies to continuous systems; a FiniteMdp has its own finite actions",
            ));
        }
        let mdp: &'a PyFiniteMdp = mdp.get();
        return Ok((Target::Finite(&mdp.inner), mdp.inner.num_actions()));
    }
    if let Ok(continuous) = system.cast::<PySystem>() {
        let continuous: &'a PySystem = continuous.get();
        let actions = match actions {
            Some(values) => values.0,
            None => continuous.system.preset().planning_actions,
        };
        let count = actions.len();
        return Ok((Target::Continuous(&continuous.system, actions), count));
    }
    Err(pyo3::exceptions::PyTypeError::new_err(format!(
        "system is a {}; expected a FiniteMdp or a System (rlcontrol.systems.build(name))",
        system.get_type().name()?
    )))
}

/// A state index of a finite model.
fn finite_state(
    py: Python<'_>,
    state: &Bound<'_, PyAny>,
    mdp: &rlcontrol::mdp::FiniteMdp,
) -> PyResult<usize> {
    let index: i64 = state.extract().map_err(|_| {
        invalid(
            py,
            format!(
                "state {} is not a state index",
                state.repr().map(|r| r.to_string()).unwrap_or_default()
            ),
        )
    })?;
    let states = mdp.num_states();
    if index < 0 || index as usize >= states {
        return Err(to_py(
            py,
            rlcontrol::Error::setting("state", index, &format!("a state index below {states}")),
        ));
    }
    Ok(index as usize)
}

/// A state `[angle, velocity]` of a continuous system.
fn continuous_state<X: VectorState>(
    py: Python<'_>,
    state: &Bound<'_, PyAny>,
    system: &ContinuousSystem,
) -> PyResult<X> {
    let values = Real::new(state, "state")?.to_vec();
    let labels = system.preset().state_labels;
    if values.len() != labels.len() || values.iter().any(|v| !v.is_finite()) {
        return Err(invalid(
            py,
            format!(
                "state {} is not {} finite numbers [{}] of {}",
                state.repr()?,
                labels.len(),
                labels.join(", "),
                system.name()
            ),
        ));
    }
    Ok(X::from_slice(&values))
}

/// The system with its discrete actions.
fn discrete<S>(py: Python<'_>, system: &S, actions: &ActionList) -> PyResult<DiscreteActions<S>>
where
    S: System + Clone,
    S::Action: ActionValue,
{
    DiscreteActions::from_list(system.clone(), actions).py_err(py)
}

settings_class! {
    /// Optimistic planning (Alg. 3.6) for deterministic systems: at every step a look-ahead
    /// tree grown by `expansions` expansions of the b-greedy leaf.
    OptimisticPlanning(rlcontrol::dp::OptimisticPlanning) {
        /// Plans at `state` of `system` (a FiniteMdp and a state index, or a continuous
        /// System and its coordinates, `[angle, velocity]` for the DC motor, with the
        /// discrete `actions`, by default the system's planning actions such as
        /// `[-u_max, 0, u_max]`; rows of numbers, e.g. `[[-1.5, -1], [1.5, 1]]`, for a system
        /// of several inputs such as the robot arm) and returns the decision.
        #[pyo3(signature = (system, state, *, actions=None))]
        fn decide(
            &self,
            py: Python<'_>,
            system: &Bound<'_, PyAny>,
            state: &Bound<'_, PyAny>,
            actions: Option<Actions>,
        ) -> PyResult<PlanDecision> {
            let (target, _) = target(py, system, actions)?;
            let planner = &self.inner;
            let decision = match &target {
                Target::Finite(mdp) => {
                    let x = finite_state(py, state, mdp)?;
                    py.detach(|| planner.decide(*mdp, &x))
                }
                Target::Continuous(system, actions) => with_continuous_system!(*system, s => {
                    let d = discrete(py, s, actions)?;
                    let x = continuous_state(py, state, system)?;
                    py.detach(|| planner.decide(&d, &x))
                }),
            };
            PlanDecision::from(py, decision.py_err(py)?)
        }

        /// Receding-horizon control of `system` from `initial` (default: the system's test
        /// state; the first initial state of a FiniteMdp) for `steps` steps (default: 100
        /// for a FiniteMdp, the test trajectory's length for a continuous system), stopping
        /// early at a terminal state. `observer(step, reward)` sees every step and stops the
        /// run by returning False.
        #[pyo3(signature = (system, initial=None, steps=None, *, actions=None, observer=None))]
        fn control(
            &self,
            py: Python<'_>,
            system: &Bound<'_, PyAny>,
            initial: Option<&Bound<'_, PyAny>>,
            steps: Option<Steps>,
            actions: Option<Actions>,
            observer: Option<Py<PyAny>>,
        ) -> PyResult<PlannedTrajectory> {
            let steps = steps.map(|s| s.0);
            let (target, count) = target(py, system, actions)?;
            let planner = &self.inner;
            match &target {
                Target::Finite(mdp) => {
                    let x = match initial {
                        Some(state) => finite_state(py, state, mdp)?,
                        None => mdp.test_state(),
                    };
                    let problem = ClosedLoop { system: *mdp, initial: x, steps: steps.unwrap_or(FINITE_CLOSED_LOOP_STEPS) };
                    let t = run_detached(py, observer, |w| planner.solve_observed(&problem, w))?.py_err(py)?;
                    let final_state = t.final_state.into_pyobject(py)?.into_any().unbind();
                    trajectory(py, t, count, |xs| index_array(py, &[xs.len()], xs.iter().copied()), final_state)
                }
                Target::Continuous(system, actions) => with_continuous_system!(*system, s => {
                    let d = discrete(py, s, actions)?;
                    let problem = closed_loop(py, &d, system, initial, steps)?;
                    let t = run_detached(py, observer, |w| planner.solve_observed(&problem, w))?.py_err(py)?;
                    continuous_trajectory(py, t, count)
                }),
            }
        }
    }
}

/// The closed loop of a continuous system.
fn closed_loop<'a, S>(
    py: Python<'_>,
    system: &'a DiscreteActions<S>,
    continuous: &ContinuousSystem,
    initial: Option<&Bound<'_, PyAny>>,
    steps: Option<usize>,
) -> PyResult<ClosedLoop<'a, DiscreteActions<S>>>
where
    S: System,
    S::Action: ActionValue,
    S::State: VectorState,
{
    let initial = match initial {
        Some(state) => {
            let x: S::State = continuous_state(py, state, continuous)?;
            // A closed loop is a rollout: it starts inside the state box.
            rlcontrol::eval::check_start(system, x.as_slice()).py_err(py)?;
            x
        }
        None => system.test_state(),
    };
    Ok(ClosedLoop {
        system,
        initial,
        steps: steps.unwrap_or_else(|| continuous.preset().test_steps),
    })
}

fn continuous_trajectory<X: VectorState + std::fmt::Debug>(
    py: Python<'_>,
    t: Trajectory<X>,
    count: usize,
) -> PyResult<PlannedTrajectory> {
    let d = t.final_state.as_slice().len();
    let final_state = reals(py, &[d], t.final_state.as_slice().to_vec())?;
    trajectory(
        py,
        t,
        count,
        |xs| {
            let flat = xs
                .iter()
                .flat_map(|x| x.as_slice().iter().copied())
                .collect();
            reals(py, &[xs.len(), d], flat)
        },
        final_state,
    )
}

result_class! {
    /// One decision of stochastic optimistic planning; bounds in rewards rescaled to `[0, 1]`
    /// per step.
    StochasticPlanDecision {
        /// The chosen action index, `argmax_u L(x_0, u)` (ties to the first).
        action: usize,
        /// The lower bound `L(x_0, u)` of each root action, float64 `(M,)`.
        lower: Py<PyAny>,
        /// The upper bound `U(x_0, u)` of each root action, float64 `(M,)`.
        upper: Py<PyAny>,
        /// `max_u L(x_0, u)`: a lower bound of `V*(x_0)` (closed loop) or of the best action
        /// sequence's value (open loop).
        root_lower: f64,
        /// `max_u U(x_0, u)`: the matching upper bound.
        root_upper: f64,
        /// Expansions performed (fewer than asked when the optimistic plan became exact).
        expansions: usize,
        /// Depth of the deepest state node (closed loop) or action sequence (open loop).
        depth: usize,
        /// The notes' cost: one evaluation of `f̃` and of `ρ̃` per successor entry read.
        evaluations: u64,
    }
}

impl StochasticPlanDecision {
    /// The Python result of the library's decision.
    fn from(py: Python<'_>, d: StochasticDecision) -> PyResult<Self> {
        Ok(StochasticPlanDecision {
            action: d.action,
            lower: vector(py, d.lower)?,
            upper: vector(py, d.upper)?,
            root_lower: d.root_lower,
            root_upper: d.root_upper,
            expansions: d.expansions,
            depth: d.depth,
            evaluations: d.evaluations,
        })
    }
}

/// The finite model a stochastic planner runs on, or a type error.
fn finite_model<'a>(system: &'a Bound<'_, PyAny>) -> PyResult<&'a rlcontrol::mdp::FiniteMdp> {
    match system.cast::<PyFiniteMdp>() {
        Ok(mdp) => Ok(&mdp.get().inner),
        Err(_) => Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "system is a {}; expected a FiniteMdp (the stochastic planner plans on finite models)",
            system.get_type().name()?
        ))),
    }
}

settings_class! {
    /// Optimistic planning for stochastic finite MDPs, with a receding horizon: at every step
    /// `expansions` expansions of the optimistic leaf, then the action of largest lower bound.
    /// `lookahead='closed-loop'` is OP-MDP (Buşoniu & Munos 2012: state and chance nodes, a
    /// plan reacting to every successor); `'open-loop'` plans over action sequences valued
    /// under their exact state distributions (OLOP of Bubeck & Munos 2010 with a known model).
    StochasticOptimisticPlanning(rlcontrol::dp::StochasticPlanning) {
        /// Plans at `state` (a state index) of the FiniteMdp `system` (γ < 1) and returns the
        /// decision.
        #[pyo3(signature = (system, state))]
        fn decide(
            &self,
            py: Python<'_>,
            system: &Bound<'_, PyAny>,
            state: &Bound<'_, PyAny>,
        ) -> PyResult<StochasticPlanDecision> {
            let mdp = finite_model(system)?;
            let x = finite_state(py, state, mdp)?;
            let planner = &self.inner;
            let decision = py.detach(|| planner.decide(mdp, x)).py_err(py)?;
            StochasticPlanDecision::from(py, decision)
        }

        /// Receding-horizon control of the FiniteMdp `system` from `initial` (default: its
        /// first initial state) for `steps` steps (default 100), each successor drawn from the
        /// model with the generator seeded by `seed`, stopping early at a terminal state. The
        /// trajectory's `values` are the lower bounds of each decision. `observer(step,
        /// reward)` sees every step and stops the run by returning False.
        #[pyo3(signature = (system, initial=None, steps=None, *, observer=None))]
        fn control(
            &self,
            py: Python<'_>,
            system: &Bound<'_, PyAny>,
            initial: Option<&Bound<'_, PyAny>>,
            steps: Option<Steps>,
            observer: Option<Py<PyAny>>,
        ) -> PyResult<PlannedTrajectory> {
            let steps = steps.map(|s| s.0);
            let mdp = finite_model(system)?;
            let x = match initial {
                Some(state) => finite_state(py, state, mdp)?,
                None => mdp.test_state(),
            };
            let planner = &self.inner;
            let problem = ClosedLoop { system: mdp, initial: x, steps: steps.unwrap_or(FINITE_CLOSED_LOOP_STEPS) };
            let t = run_detached(py, observer, |w| planner.solve_observed(&problem, w))?.py_err(py)?;
            let final_state = t.final_state.into_pyobject(py)?.into_any().unbind();
            trajectory(py, t, mdp.num_actions(), |xs| index_array(py, &[xs.len()], xs.iter().copied()), final_state)
        }
    }
}

/// Rebuilds pickled planner settings: `name` is the class name.
pub(crate) fn restore(
    py: Python<'_>,
    name: &str,
    text: &str,
    given: &[String],
) -> Option<PyResult<Py<PyAny>>> {
    restore_classes!(py, name, text, given;
        OptimisticPlanning(rlcontrol::dp::OptimisticPlanning),
        StochasticOptimisticPlanning(rlcontrol::dp::StochasticPlanning),
    )
}

/// Registers the planner's classes.
pub(crate) fn register(module: &Bound<'_, PyModule>) -> PyResult<()> {
    module.add_class::<OptimisticPlanning>()?;
    module.add_class::<PlanDecision>()?;
    module.add_class::<PlannedTrajectory>()?;
    module.add_class::<StochasticOptimisticPlanning>()?;
    module.add_class::<StochasticPlanDecision>()?;
    Ok(())
}
