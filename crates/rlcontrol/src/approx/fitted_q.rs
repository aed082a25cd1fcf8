//! The Q-function a fit returns, whichever approximator made it: [`FittedQ`] and its buffers
//! [`FittedScratch`], one [`QApproximator`] over linear bases, LLR, extra-trees, the neural
//! network (feature `neural`) and cross-entropy's RBF policies; serializable with serde and
//! evaluable on batches of states.

use serde::{Deserialize, Serialize};

use super::nonparametric::{ExtraTrees, Llr, LlrScratch};
use super::{AnyFeatures, LinearQ, QApproximator, RbfPolicy, SparseFeatures};
use crate::error::Result;

/// A fitted Q-function of any of the approximators. Non-exhaustive: the variant `Neural`
/// exists with the feature `neural` only, so code outside this crate matches with a `_` arm
/// (or uses [`FittedQ::kind`] and [`FittedQ::dimension`]).
///
/// In files (serde) it is tagged by [`FittedQ::kind`] with the approximator's own fields:
/// a linear approximator writes its basis (what builds it) and `θ`, LLR its settings and
/// memory, extra-trees its trees, the network its weights, an RBF policy its RBFs. Floats are
/// written exactly (JSON with `float_roundtrip`, MessagePack), so a function read back is equal
/// to the one written and gives the same values bit for bit.
///
/// ```
/// use rlcontrol::approx::{ApproximatorSpec, FittedQ, LinearQ};
/// let features = ApproximatorSpec::Triangular { centres: vec![3] }.build(&[-1.0], &[1.0])?;
/// let q = FittedQ::Linear(LinearQ { features, actions: 2, theta: vec![0.1, 0.2, 0.3, -0.1, 0.0, 0.1] });
/// let text = serde_json::to_string(&q).unwrap();
/// assert!(text.starts_with(r#"{"kind":"linear","features":{"kind":"triangular""#));
/// assert_eq!(serde_json::from_str::<FittedQ>(&text).unwrap(), q);
/// // Q̂(x, u_j) of a batch of states, row-major; the greedy actions.
/// assert_eq!(q.q_values_batch(&[-1.0, 0.5])?, [0.1, -0.1, 0.25, 0.05]);
/// assert_eq!(q.greedy_batch(&[-1.0, 0.5])?, [0, 0]);
/// # Ok::<(), rlcontrol::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
#[non_exhaustive]
pub enum FittedQ {
    /// A linear approximator (fuzzy Q-iteration, LSPI, fitted QI with a basis).
    Linear(LinearQ<AnyFeatures>),
    /// Local linear regression.
    Llr(Llr),
    /// Extremely randomized trees.
    #[serde(rename = "extra-trees")]
    Trees(ExtraTrees),
    /// Neural fitted Q-iteration's network (Riedmiller 2005; feature `neural`).
    #[cfg(feature = "neural")]
    Neural(crate::approx::nonparametric::NeuralQ),
    /// A policy of cross-entropy policy search (its "Q-values" are the RBFs' log-activations
    /// per action, so the greedy action is the policy's).
    #[serde(rename = "rbf-policy")]
    Policy(RbfPolicy),
}

impl FittedQ {
    /// The approximator's name: `linear`, `llr`, `extra-trees`, `neural` or `rbf-policy`.
    pub fn kind(&self) -> &'static str {
        match self {
            FittedQ::Linear(_) => "linear",
            FittedQ::Llr(_) => "llr",
            FittedQ::Trees(_) => "extra-trees",
            #[cfg(feature = "neural")]
            FittedQ::Neural(_) => "neural",
            FittedQ::Policy(_) => "rbf-policy",
        }
    }

    /// The state dimension `D` it takes.
    pub fn dimension(&self) -> usize {
        match self {
            FittedQ::Linear(q) => crate::approx::Features::dimension(&q.features),
            FittedQ::Llr(q) => q.dimension(),
            FittedQ::Trees(q) => q.dimension(),
            #[cfg(feature = "neural")]
            FittedQ::Neural(q) => q.dimension(),
            FittedQ::Policy(p) => p.dimension(),
        }
    }

    /// `Q̂(x_i, u_j)` for every state of `states` (row-major, [`FittedQ::dimension`]
    /// coordinates each) and action, row-major `n × M`, in parallel on rayon for large
    /// batches with the same bits as one state at a time and for any number of threads
    /// ([`q_values_batch`](super::q_values_batch)). Errors when `states` is not whole states.
    pub fn q_values_batch(&self, states: &[f64]) -> Result<Vec<f64>> {
        super::q_values_batch(self, self.dimension(), states)
    }

    /// The greedy action index `argmax_j Q̂(x_i, u_j)` (ties to the first action) of every
    /// state, computed as [`FittedQ::q_values_batch`] computes the values.
    pub fn greedy_batch(&self, states: &[f64]) -> Result<Vec<usize>> {
        super::greedy_batch(self, self.dimension(), states)
    }
}

/// Buffers of one evaluation of a [`FittedQ`].
#[derive(Debug, Clone, Default)]
pub struct FittedScratch {
    pub(super) features: SparseFeatures,
    pub(super) llr: LlrScratch,
    #[cfg(feature = "neural")]
    pub(super) neural: crate::approx::nonparametric::NeuralScratch,
}

impl QApproximator for FittedQ {
    type Scratch = FittedScratch;

    fn num_actions(&self) -> usize {
        match self {
            FittedQ::Linear(q) => q.num_actions(),
            FittedQ::Llr(q) => q.num_actions(),
            FittedQ::Trees(q) => q.num_actions(),
            #[cfg(feature = "neural")]
            FittedQ::Neural(q) => q.num_actions(),
            FittedQ::Policy(p) => p.num_actions(),
        }
    }

    fn q_values(&self, x: &[f64], scratch: &mut FittedScratch, out: &mut [f64]) {
        match self {
            FittedQ::Linear(q) => q.q_values(x, &mut scratch.features, out),
            FittedQ::Llr(q) => q.q_values(x, &mut scratch.llr, out),
            FittedQ::Trees(q) => q.q_values(x, &mut (), out),
            #[cfg(feature = "neural")]
            FittedQ::Neural(q) => q.q_values(x, &mut scratch.neural, out),
            FittedQ::Policy(p) => p.q_values(x, &mut (), out),
        }
    }

    fn q_values_many(&self, states: &[f64], scratch: &mut FittedScratch, out: &mut [f64]) {
        match self {
            FittedQ::Linear(q) => q.q_values_many(states, &mut scratch.features, out),
            FittedQ::Llr(q) => q.q_values_many(states, &mut scratch.llr, out),
            FittedQ::Trees(q) => q.q_values_many(states, &mut (), out),
            #[cfg(feature = "neural")]
            FittedQ::Neural(q) => q.q_values_many(states, &mut scratch.neural, out),
            FittedQ::Policy(p) => p.q_values_many(states, &mut (), out),
        }
    }
}
