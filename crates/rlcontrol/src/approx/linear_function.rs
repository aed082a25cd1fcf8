//! [`LinearFunction`]: a learned function `φ(x)ᵀθ` of one output over a basis (actor-critic's
//! actor and critic), serializable and evaluable on batches of states.

use serde::{Deserialize, Serialize};

use super::batch::per_block;
use super::{AnyFeatures, Features, SparseFeatures};
use crate::error::{Error, Result};

/// `f(x) = φ(x)ᵀθ` on one of the bases: a critic's `V̂(x)` or an actor's output before
/// saturation.
///
/// In files (serde): `{"features": ..., "theta": [...]}`; reading checks that `θ` has one
/// entry per basis function.
///
/// ```
/// use rlcontrol::approx::{ApproximatorSpec, LinearFunction};
/// let features = ApproximatorSpec::Triangular { centres: vec![2] }.build(&[0.0], &[1.0])?;
/// let v = LinearFunction::new(features, vec![1.0, 3.0])?;
/// assert_eq!(v.values_batch(&[0.0, 0.5, 1.0])?, [1.0, 2.0, 3.0]);
/// let text = serde_json::to_string(&v).unwrap();
/// assert_eq!(serde_json::from_str::<LinearFunction>(&text).unwrap(), v);
/// # Ok::<(), rlcontrol::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "LinearParts")]
pub struct LinearFunction {
    features: AnyFeatures,
    theta: Vec<f64>,
}

/// A [`LinearFunction`] as read, before its sizes are checked.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LinearParts {
    features: AnyFeatures,
    theta: Vec<f64>,
}

impl TryFrom<LinearParts> for LinearFunction {
    type Error = Error;

    fn try_from(p: LinearParts) -> Result<Self> {
        LinearFunction::new(p.features, p.theta)
    }
}

impl LinearFunction {
    /// `φ(x)ᵀθ` on `features`; errors unless `θ` has one entry per basis function.
    pub fn new(features: AnyFeatures, theta: Vec<f64>) -> Result<Self> {
        if features.len() != theta.len() {
            return Err(Error::Shape(format!(
                "{} parameters for {} features",
                theta.len(),
                features.len()
            )));
        }
        Ok(LinearFunction { features, theta })
    }

    /// The basis `φ`.
    pub fn features(&self) -> &AnyFeatures {
        &self.features
    }

    /// The parameters `θ`, one per basis function.
    pub fn theta(&self) -> &[f64] {
        &self.theta
    }

    /// The state dimension `D`.
    pub fn dimension(&self) -> usize {
        self.features.dimension()
    }

    /// `φ(x)ᵀθ` at one state; `scratch` is a reused feature buffer.
    pub fn value(&self, x: &[f64], scratch: &mut SparseFeatures) -> f64 {
        self.features.eval(x, scratch);
        scratch.dot(&self.theta, 0)
    }

    /// `φ(x_i)ᵀθ` for every state of `states` (row-major, `D` coordinates each), in parallel
    /// for large batches with the same bits as [`LinearFunction::value`] one state at a time.
    pub fn values_batch(&self, states: &[f64]) -> Result<Vec<f64>> {
        self.map_batch(states, |y| y)
    }

    /// `map(φ(x_i)ᵀθ)` for every state, as [`LinearFunction::values_batch`].
    pub(crate) fn map_batch(
        &self,
        states: &[f64],
        map: impl Fn(f64) -> f64 + Sync,
    ) -> Result<Vec<f64>> {
        let d = self.dimension();
        per_block(
            states,
            d,
            1,
            |x, scratch: &mut SparseFeatures, out: &mut [f64]| {
                for (slot, x) in out.iter_mut().zip(x.chunks_exact(d)) {
                    *slot = map(self.value(x, scratch));
                }
            },
        )
    }
}
