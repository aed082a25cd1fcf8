//! The settings of local linear regression: the number of neighbours K, the distance weights
//! `W`, the number of actions and the rank threshold of the local fit.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// Default of [`LlrSettings::rcond`]: local systems whose pivoted QR has
/// `|R_kk| ≤ 1e-8 · |R_00|` fall back to the mean.
pub const DEFAULT_RCOND: f64 = 1e-8;

/// Settings of local linear regression (chapter 7 of the notes): K, the weights `W` and the number of actions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LlrSettings {
    /// Number of nearest neighbours `K` of each local fit (at least 1).
    pub neighbours: usize,
    /// Diagonal of the distance weighting `W` in `‖W (x − x')‖`, one positive finite entry per
    /// state dimension; its length is the state dimension `D`.
    pub weights: Vec<f64>,
    /// Number of discrete actions `M` (one memory each; at least 1).
    pub actions: usize,
    /// Reciprocal-condition threshold of the local fit: a pivot `|R_kk| ≤ rcond · |R_00|` makes
    /// the system singular and the query falls back to the neighbours' mean. In `[0, 1)`.
    #[serde(default = "default_rcond")]
    pub rcond: f64,
}

fn default_rcond() -> f64 {
    DEFAULT_RCOND
}

impl LlrSettings {
    /// K neighbours, weights `W = diag(weights)`, `M` actions, [`DEFAULT_RCOND`].
    pub fn new(neighbours: usize, weights: Vec<f64>, actions: usize) -> Self {
        LlrSettings {
            neighbours,
            weights,
            actions,
            rcond: DEFAULT_RCOND,
        }
    }

    /// Checks every setting; the error names the first one out of its domain.
    pub fn validate(&self) -> Result<()> {
        if self.neighbours == 0 {
            return Err(Error::setting("neighbours", 0, "at least 1 (K of LLR)"));
        }
        if self.weights.is_empty() {
            return Err(Error::setting(
                "weights",
                "[]",
                "one positive weight per state dimension",
            ));
        }
        if let Some(w) = self.weights.iter().find(|w| !(w.is_finite() && **w > 0.0)) {
            return Err(Error::setting(
                "weights",
                w,
                "positive finite weights (W = diag(weights))",
            ));
        }
        if self.actions == 0 {
            return Err(Error::setting("actions", 0, "at least 1 discrete action"));
        }
        if !(self.rcond.is_finite() && (0.0..1.0).contains(&self.rcond)) {
            return Err(Error::setting("rcond", self.rcond, "a number in [0, 1)"));
        }
        Ok(())
    }

    /// State dimension `D` (the number of weights).
    pub fn dimension(&self) -> usize {
        self.weights.len()
    }
}
