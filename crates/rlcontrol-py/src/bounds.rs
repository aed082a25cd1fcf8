//! Library functions beside the solver classes: MDPToolbox's iteration bound of value
//! iteration (what `rlcontrol.mdptoolbox`'s `ValueIteration` replaces `max_iter` with).

use pyo3::prelude::*;

use crate::arrays::Real;
use crate::errors::{IntoPy, invalid};
use crate::mdp::PyFiniteMdp;

/// MDPToolbox's bound on the iterations value iteration needs for an `epsilon`-optimal policy
/// with the span rule (Puterman 1994, Theorem 6.6.6 and Proposition 6.6.5):
/// `k = 1 − Σ_x' min_{x,u} f̃(x,u,x')`, `s = span(T V_0 − V_0)`,
/// `K = ⌈log(ε(1−γ)/γ / s) / log(γ k)⌉`, at least 1 (1 where the formula is undefined).
/// `initial_value` is `V_0` (None: 0). Needs `γ < 1` and `epsilon > 0`.
#[pyfunction]
#[pyo3(signature = (mdp, epsilon, initial_value=None))]
pub(crate) fn value_iteration_bound(
    py: Python<'_>,
    mdp: &Bound<'_, PyFiniteMdp>,
    epsilon: crate::arguments::Epsilon,
    initial_value: Option<&Bound<'_, PyAny>>,
) -> PyResult<usize> {
    let values = match initial_value {
        None => None,
        Some(object) => {
            let array = Real::new(object, "initial_value")?;
            if array.shape().len() != 1 {
                return Err(invalid(
                    py,
                    format!(
                        "initial_value has shape {:?}; expected one value per state",
                        array.shape()
                    ),
                ));
            }
            Some(array.to_vec())
        }
    };
    let model = &mdp.get().inner;
    py.detach(|| {
        rlcontrol::dp::ValueIteration::iteration_bound(model, epsilon.0, values.as_deref())
    })
    .py_err(py)
}
