//! [`LlrRegressor`]: local linear regression of a scalar function `g(x)` over one memory of
//! samples, a thin wrapper around a one-action [`Llr`].

use super::{Llr, LlrScratch, LlrSettings, LocalFit};
use crate::approx::{QRegressor, StateActions};
use crate::error::{Error, Result};

/// Local linear regression of a scalar function `g(x)` over a memory of samples `(x_i, g_i)`
/// (Ex. 7.1–7.2): `ĝ(x) = [xᵀ, 1] β`, `β` the least-squares fit to the K samples
/// nearest to `x` under `‖W (x − x')‖`, clipped to their values unless the settings say
/// otherwise. An [`Llr`] with one action; same fallbacks.
///
/// ```
/// use rlcontrol::approx::nonparametric::LlrRegressor;
/// use rlcontrol::approx::nonparametric::LlrSettings;
/// // g(x) = 1 + 2 x_1 − x_2 at four points (values 0 … 3).
/// let states = [0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 1.0];
/// let g: Vec<f64> = states.chunks(2).map(|x| 1.0 + 2.0 * x[0] - x[1]).collect();
/// let mut scratch = Default::default();
/// let mut llr = LlrRegressor::new(3, vec![1.0, 1.0]).unwrap();
/// llr.fit(&states, &g).unwrap();
/// assert!((llr.predict(&[0.5, 0.25], &mut scratch) - 1.75).abs() < 1e-9);
/// // Beyond the samples the prediction stops at the neighbours' largest value ...
/// assert_eq!(llr.predict(&[3.0, -1.0], &mut scratch), 3.0);
/// // ... where the plain affine fit extrapolates.
/// let plain = LlrSettings::new(3, vec![1.0, 1.0], 1).with_clip(false);
/// let mut llr = LlrRegressor::with_settings(plain).unwrap();
/// llr.fit(&states, &g).unwrap();
/// assert!((llr.predict(&[3.0, -1.0], &mut scratch) - 8.0).abs() < 1e-9);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct LlrRegressor {
    llr: Llr,
}

impl LlrRegressor {
    /// K neighbours and `W = diag(weights)` (its length is the dimension `D`); empty memory.
    pub fn new(neighbours: usize, weights: Vec<f64>) -> Result<Self> {
        Self::with_settings(LlrSettings::new(neighbours, weights, 1))
    }

    /// From full settings; `settings.actions` must be 1.
    pub fn with_settings(settings: LlrSettings) -> Result<Self> {
        if settings.actions != 1 {
            return Err(Error::setting(
                "actions",
                settings.actions,
                "1 for a scalar regressor",
            ));
        }
        Ok(LlrRegressor {
            llr: Llr::new(settings)?,
        })
    }

    /// Replaces the memory with the samples `x_i` (row-major, `D` values each) and values `g_i`.
    pub fn fit(&mut self, states: &[f64], targets: &[f64]) -> Result<()> {
        let dimension = self.llr.dimension();
        let inputs = StateActions {
            dimension,
            states: states.to_vec(),
            actions: vec![0; states.len() / dimension],
        };
        self.llr.fit(&inputs, targets)
    }

    /// Replaces the values `g_i`, keeping the samples and the k-d tree.
    pub fn set_values(&mut self, targets: &[f64]) -> Result<()> {
        self.llr.set_values(targets)
    }

    /// `ĝ(x)`.
    pub fn predict(&self, x: &[f64], scratch: &mut LlrScratch) -> f64 {
        self.llr.query(x, 0, scratch).0
    }

    /// `ĝ(x)` and how it was obtained.
    pub fn query(&self, x: &[f64], scratch: &mut LlrScratch) -> (f64, LocalFit) {
        self.llr.query(x, 0, scratch)
    }

    /// The underlying one-action [`Llr`].
    pub fn as_llr(&self) -> &Llr {
        &self.llr
    }

    /// Number of samples in the memory.
    pub fn len(&self) -> usize {
        self.llr.len()
    }

    /// Whether the memory is empty.
    pub fn is_empty(&self) -> bool {
        self.llr.is_empty()
    }
}
