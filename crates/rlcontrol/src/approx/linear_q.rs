//! [`LinearQ`]: the discrete-action linear Q approximator (Eq. 7.5).

use serde::{Deserialize, Serialize};

use super::{Features, QApproximator, SparseFeatures};

/// `Q̂(x, u_j) = φ(x)ᵀ θ_j` with `θ = [θ_1; …; θ_M]`, one block of `N` parameters per discrete
/// action: `φ(x, u_j)` is zero except block `j`, which holds `φ(x)`.
///
/// In files (serde): `{"features": ..., "actions": M, "theta": [...]}`; reading checks that
/// `θ` has `N·M` entries.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(
    try_from = "LinearQParts<F>",
    bound(deserialize = "F: Features + Deserialize<'de>")
)]
pub struct LinearQ<F> {
    /// The state basis functions.
    pub features: F,
    /// Number of discrete actions `M`.
    pub actions: usize,
    /// Parameters, `θ[j·N + i]` for BF `i` and action `j`.
    pub theta: Vec<f64>,
}

/// A [`LinearQ`] as read, before its sizes are checked.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LinearQParts<F> {
    features: F,
    actions: usize,
    theta: Vec<f64>,
}

impl<F: Features> TryFrom<LinearQParts<F>> for LinearQ<F> {
    type Error = crate::Error;

    fn try_from(p: LinearQParts<F>) -> crate::Result<Self> {
        let expected = p.features.len().checked_mul(p.actions);
        if expected != Some(p.theta.len()) {
            return Err(crate::Error::Shape(format!(
                "{} parameters for {} features × {} actions",
                p.theta.len(),
                p.features.len(),
                p.actions
            )));
        }
        Ok(LinearQ {
            features: p.features,
            actions: p.actions,
            theta: p.theta,
        })
    }
}

impl<F: Features> LinearQ<F> {
    /// `θ = 0`.
    pub fn zeros(features: F, actions: usize) -> Self {
        let theta = vec![0.0; features.len() * actions];
        LinearQ {
            features,
            actions,
            theta,
        }
    }

    /// Number of parameters `n = N·M`.
    pub fn num_parameters(&self) -> usize {
        self.theta.len()
    }

    /// The index in `θ` of BF `i` of action `j`.
    pub fn parameter(&self, basis: usize, action: usize) -> usize {
        action * self.features.len() + basis
    }

    /// `φ(x, u_j)` as a sparse vector over all `n` parameters (block `j` holds `φ(x)`).
    pub fn state_action_features(&self, x: &[f64], action: usize, out: &mut SparseFeatures) {
        self.features.eval(x, out);
        let offset = action * self.features.len();
        for i in &mut out.indices {
            *i += offset;
        }
    }
}

impl<F: Features> QApproximator for LinearQ<F> {
    type Scratch = SparseFeatures;

    fn num_actions(&self) -> usize {
        self.actions
    }

    fn q_values(&self, x: &[f64], scratch: &mut SparseFeatures, out: &mut [f64]) {
        self.features.eval(x, scratch);
        let n = self.features.len();
        for (j, q) in out.iter_mut().enumerate() {
            *q = scratch.dot(&self.theta, j * n);
        }
    }
}
