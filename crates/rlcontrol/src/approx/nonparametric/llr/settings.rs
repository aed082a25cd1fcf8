//! The settings of local linear regression: the number of neighbours K, the distance weights
//! `W`, the number of actions, the rank threshold of the local fit and the safeguard that
//! clips each prediction to its neighbours' values.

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
    /// Clip each prediction to the range `[min_k q_k, max_k q_k]` of its K neighbours' values
    /// (on by default). The affine fit extrapolates: near the edges of the sampled box (the
    /// saturated states of the DC motor) it can predict beyond every neighbour, and fitted
    /// Q-iteration feeds such predictions back as targets, so with few neighbours (K ≤ 6 on
    /// the DC motor) the iterates grow without bound. Clipped, LLR never leaves its
    /// neighbours' range, like an averager, and the iteration stays bounded. Off, it is the
    /// plain affine fit of the notes.
    #[serde(default = "default_clip")]
    pub clip: bool,
}

fn default_rcond() -> f64 {
    DEFAULT_RCOND
}

fn default_clip() -> bool {
    true
}

impl LlrSettings {
    /// K neighbours, weights `W = diag(weights)`, `M` actions, [`DEFAULT_RCOND`], predictions
    /// clipped to the neighbours' range.
    pub fn new(neighbours: usize, weights: Vec<f64>, actions: usize) -> Self {
        LlrSettings {
            neighbours,
            weights,
            actions,
            rcond: DEFAULT_RCOND,
            clip: true,
        }
    }

    /// The same settings with the safeguard on or off (see [`LlrSettings::clip`]).
    pub fn with_clip(self, clip: bool) -> Self {
        LlrSettings { clip, ..self }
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
