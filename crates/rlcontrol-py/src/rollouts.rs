//! The `Trajectory` result class: what `Policy.rollout` (a library rollout of a learned
//! policy) and the online learners (the library's trajectory records) return.

use pyo3::prelude::*;
use pyo3::types::PyDict;
use rlcontrol::eval::PolicyTrajectory;

use crate::actions::rows_shape;
use crate::arrays::reals;
use crate::results::{plot_with, plotted_result};

plotted_result! {
    /// A simulated trajectory: what `Policy.rollout` and the online learners return.
    TrajectoryResult("Trajectory") {
        /// The states `x_0 … x_K`, float64 `(K+1, D)`.
        states: Py<PyAny>,
        /// The applied actions `u_0 … u_{K−1}` (action values), float64 `(K,)`; `(K, D)` for
        /// actions of `D` inputs (the robot arm's torque pairs).
        actions: Py<PyAny>,
        /// The rewards `r_1 … r_K`, float64 `(K,)`.
        rewards: Py<PyAny>,
        /// `Σ_k γ^k r_{k+1}` with the system's γ (NaN when it is not known).
        discounted_return: f64,
        /// Whether the last state is terminal.
        terminated: bool,
        /// The sampling time `Ts` (s) of the system for time axes (NaN for a finite MDP).
        sampling_time: f64,
    }
    methods {
        /// The states, actions and rewards against time, one panel each (a matplotlib Figure).
        #[pyo3(signature = (**kwargs))]
        fn plot<'py>(slf: &Bound<'py, Self>, kwargs: Option<&Bound<'py, PyDict>>) -> PyResult<Bound<'py, PyAny>> {
            plot_with(slf.as_any(), "plot_trajectory", kwargs)
        }
    }
}

/// A library trajectory of coordinates (`D` per state, `inputs` per action) as the result
/// class, its return discounted by `gamma`.
pub(crate) fn trajectory(
    py: Python<'_>,
    t: PolicyTrajectory,
    dimension: usize,
    inputs: usize,
    gamma: f64,
    sampling_time: f64,
) -> PyResult<TrajectoryResult> {
    let k = t.rewards.len();
    let discounted_return = t.discounted_return(gamma);
    let rows = t.states.len();
    let states: Vec<f64> = t.states.into_iter().flatten().collect();
    let actions: Vec<f64> = t.actions.into_iter().flatten().collect();
    Ok(TrajectoryResult {
        states: reals(py, &[rows, dimension], states)?,
        discounted_return,
        actions: reals(py, &rows_shape(k, inputs), actions)?,
        rewards: reals(py, &[k], t.rewards)?,
        terminated: t.terminated,
        sampling_time,
    })
}

/// A trajectory from the library's flat record.
pub(crate) fn trajectory_of_record(
    py: Python<'_>,
    record: &rlcontrol::experiment::TrajectoryRecord,
    gamma: f64,
    sampling_time: f64,
    terminated: bool,
) -> PyResult<TrajectoryResult> {
    let d = record.dimension.max(1);
    let k = record.rewards.len();
    let inputs = record.action_dimension.max(1);
    Ok(TrajectoryResult {
        states: reals(py, &[record.states.len() / d, d], record.states.clone())?,
        actions: reals(py, &rows_shape(k, inputs), record.actions.clone())?,
        rewards: reals(py, &[k], record.rewards.clone())?,
        discounted_return: rlcontrol::eval::discounted_return(&record.rewards, gamma),
        terminated,
        sampling_time,
    })
}
