//! [`AnyRegressor`]: the regressor of a sample-based fit built from an [`ApproximatorSpec`] —
//! a linear basis (with its factored least squares), local linear regression, extra-trees or
//! the neural network (feature `neural`) — one [`QRegressor`] whichever it is, so that fitted
//! Q-iteration, approximate policy iteration and fitted policy evaluation run on any of them
//! through one call.

use super::fitted_q::FittedScratch;
use super::least_squares::FactoredLinearQ;
use super::nonparametric::{ExtraTrees, ExtraTreesSettings, Llr, LlrSettings};
use super::{AnyFeatures, ApproximatorSpec, FittedQ, LinearQ, QApproximator, QRegressor};
use super::{Features, StateActions};
use crate::error::Result;

/// A regressor of fitted Q-iteration (Alg. 8.2) of any kind, built by [`AnyRegressor::new`]
/// from a specification over a state box; it fits `Q̂(x_i, u_i) ≈ q_i` as the regressor it
/// wraps does (the same bits), and [`AnyRegressor::into_fitted`] gives the learned
/// [`FittedQ`].
///
/// Non-exhaustive: the variant `Neural` exists with the feature `neural` only.
///
/// ```
/// use rlcontrol::approx::{AnyRegressor, ApproximatorSpec, FittedQ};
/// let spec = ApproximatorSpec::Llr { neighbours: 3, weights: None };
/// let llr = AnyRegressor::new(&spec, &[-1.0, -2.0], &[1.0, 2.0], 3)?;
/// assert!(matches!(llr.into_fitted(), FittedQ::Llr(_)));
/// // A linear basis: its parameters are N·M.
/// let rbf = ApproximatorSpec::Rbf { centres: vec![3, 2], width_factor: 1.0 };
/// assert_eq!(AnyRegressor::new(&rbf, &[-1.0, -2.0], &[1.0, 2.0], 3)?.num_parameters(), Some(18));
/// # Ok::<(), rlcontrol::Error>(())
/// ```
#[derive(Debug, Clone)]
#[non_exhaustive]
pub enum AnyRegressor {
    /// A linear basis whose least-squares fits reuse one factorization per set of inputs.
    Linear(FactoredLinearQ<AnyFeatures>),
    /// Local linear regression (a linear smoother).
    Llr(Llr),
    /// Extremely randomized trees.
    Trees(ExtraTrees),
    /// Neural fitted Q-iteration's network (Riedmiller 2005; feature `neural`).
    #[cfg(feature = "neural")]
    Neural(super::nonparametric::NeuralQ),
}

impl AnyRegressor {
    /// The regressor of `spec` over the state box `[low, high]` with `actions` discrete
    /// actions, all parameters zero: a linear basis laid over the box; LLR with its distance
    /// scaled to `[−1, 1]^D` (weights `2 / (high_k − low_k)`) unless `spec` gives weights;
    /// extra-trees with their settings; the network with its inputs scaled by the box.
    pub fn new(spec: &ApproximatorSpec, low: &[f64], high: &[f64], actions: usize) -> Result<Self> {
        Ok(match spec {
            ApproximatorSpec::Llr {
                neighbours,
                weights,
            } => {
                let weights = weights.clone().unwrap_or_else(|| {
                    low.iter()
                        .zip(high)
                        .map(|(l, h)| if h > l { 2.0 / (h - l) } else { 1.0 })
                        .collect()
                });
                AnyRegressor::Llr(Llr::new(LlrSettings::new(*neighbours, weights, actions))?)
            }
            ApproximatorSpec::ExtraTrees {
                trees,
                min_samples_split,
                max_features,
                min_samples_leaf,
                seed,
            } => {
                let settings = ExtraTreesSettings {
                    trees: *trees,
                    min_samples_split: *min_samples_split,
                    max_features: *max_features,
                    seed: *seed,
                };
                let forest = ExtraTrees::new(settings, low.len(), actions)?
                    .with_min_samples_leaf(*min_samples_leaf)?;
                AnyRegressor::Trees(forest)
            }
            #[cfg(feature = "neural")]
            ApproximatorSpec::Neural(neural) => AnyRegressor::Neural(
                super::nonparametric::NeuralQ::new(neural.clone(), low, high, actions)?,
            ),
            linear => {
                let features = linear.build(low, high)?;
                AnyRegressor::Linear(FactoredLinearQ::new(LinearQ::zeros(features, actions)))
            }
        })
    }

    /// The number of parameters of a linear basis (`N·M`) or of the network; `None` for the
    /// nonparametric regressors.
    pub fn num_parameters(&self) -> Option<usize> {
        match self {
            AnyRegressor::Linear(q) => Some(q.q.num_parameters()),
            AnyRegressor::Llr(_) | AnyRegressor::Trees(_) => None,
            #[cfg(feature = "neural")]
            AnyRegressor::Neural(q) => Some(q.num_parameters()),
        }
    }

    /// The learned Q-function (the linear approximator without its factorization).
    pub fn into_fitted(self) -> FittedQ {
        match self {
            AnyRegressor::Linear(q) => FittedQ::Linear(q.q),
            AnyRegressor::Llr(q) => FittedQ::Llr(q),
            AnyRegressor::Trees(q) => FittedQ::Trees(q),
            #[cfg(feature = "neural")]
            AnyRegressor::Neural(q) => FittedQ::Neural(q),
        }
    }
}

impl QApproximator for AnyRegressor {
    type Scratch = FittedScratch;

    fn num_actions(&self) -> usize {
        match self {
            AnyRegressor::Linear(q) => q.num_actions(),
            AnyRegressor::Llr(q) => q.num_actions(),
            AnyRegressor::Trees(q) => q.num_actions(),
            #[cfg(feature = "neural")]
            AnyRegressor::Neural(q) => q.num_actions(),
        }
    }

    fn q_values(&self, x: &[f64], scratch: &mut FittedScratch, out: &mut [f64]) {
        match self {
            AnyRegressor::Linear(q) => q.q_values(x, &mut scratch.features, out),
            AnyRegressor::Llr(q) => q.q_values(x, &mut scratch.llr, out),
            AnyRegressor::Trees(q) => q.q_values(x, &mut (), out),
            #[cfg(feature = "neural")]
            AnyRegressor::Neural(q) => q.q_values(x, &mut scratch.neural, out),
        }
    }

    fn q_values_many(&self, states: &[f64], scratch: &mut FittedScratch, out: &mut [f64]) {
        match self {
            AnyRegressor::Linear(q) => q.q_values_many(states, &mut scratch.features, out),
            AnyRegressor::Llr(q) => q.q_values_many(states, &mut scratch.llr, out),
            AnyRegressor::Trees(q) => q.q_values_many(states, &mut (), out),
            #[cfg(feature = "neural")]
            AnyRegressor::Neural(q) => q.q_values_many(states, &mut scratch.neural, out),
        }
    }
}

impl QRegressor for AnyRegressor {
    fn fit(&mut self, inputs: &StateActions, targets: &[f64]) -> Result<()> {
        match self {
            AnyRegressor::Linear(q) => q.fit(inputs, targets),
            AnyRegressor::Llr(q) => q.fit(inputs, targets),
            AnyRegressor::Trees(q) => q.fit(inputs, targets),
            #[cfg(feature = "neural")]
            AnyRegressor::Neural(q) => q.fit(inputs, targets),
        }
    }

    fn fit_and_evaluate(
        &mut self,
        inputs: &StateActions,
        targets: &[f64],
        states: &[f64],
        out: &mut [f64],
    ) -> Result<()> {
        match self {
            AnyRegressor::Linear(q) => q.fit_and_evaluate(inputs, targets, states, out),
            AnyRegressor::Llr(q) => q.fit_and_evaluate(inputs, targets, states, out),
            AnyRegressor::Trees(q) => q.fit_and_evaluate(inputs, targets, states, out),
            #[cfg(feature = "neural")]
            AnyRegressor::Neural(q) => q.fit_and_evaluate(inputs, targets, states, out),
        }
    }

    fn is_linear_smoother(&self) -> bool {
        match self {
            AnyRegressor::Linear(q) => q.is_linear_smoother(),
            AnyRegressor::Llr(q) => q.is_linear_smoother(),
            AnyRegressor::Trees(q) => q.is_linear_smoother(),
            #[cfg(feature = "neural")]
            AnyRegressor::Neural(q) => q.is_linear_smoother(),
        }
    }

    fn clips_to_neighbours(&self) -> bool {
        match self {
            AnyRegressor::Linear(q) => q.clips_to_neighbours(),
            AnyRegressor::Llr(q) => q.clips_to_neighbours(),
            AnyRegressor::Trees(q) => q.clips_to_neighbours(),
            #[cfg(feature = "neural")]
            AnyRegressor::Neural(q) => q.clips_to_neighbours(),
        }
    }

    fn smoother_weights(
        &self,
        x: &[f64],
        action: usize,
        scratch: &mut FittedScratch,
        out: &mut Vec<(u32, f64)>,
    ) {
        match self {
            AnyRegressor::Linear(q) => q.smoother_weights(x, action, &mut scratch.features, out),
            AnyRegressor::Llr(q) => q.smoother_weights(x, action, &mut scratch.llr, out),
            AnyRegressor::Trees(q) => q.smoother_weights(x, action, &mut (), out),
            #[cfg(feature = "neural")]
            AnyRegressor::Neural(q) => q.smoother_weights(x, action, &mut scratch.neural, out),
        }
    }
}

impl AnyRegressor {
    /// The state dimension `D` it takes.
    pub fn dimension(&self) -> usize {
        match self {
            AnyRegressor::Linear(q) => q.q.features.dimension(),
            AnyRegressor::Llr(q) => q.dimension(),
            AnyRegressor::Trees(q) => q.dimension(),
            #[cfg(feature = "neural")]
            AnyRegressor::Neural(q) => q.dimension(),
        }
    }
}
