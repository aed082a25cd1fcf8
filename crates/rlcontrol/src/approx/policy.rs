//! [`Policy`]: a learned policy, greedy in a [`FittedQ`] over a list of action values or an
//! actor `sat(φ(x)ᵀϑ)` saturated to its bounds; callable on one state or on a batch of states
//! (in parallel, the same bits), serializable with serde.

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::{FittedQ, FittedScratch, LinearFunction, QApproximator, SparseFeatures};
use crate::error::{Error, Result};
use crate::mdp::ActionList;
use crate::numeric::first_argmax;

/// A policy learned by an approximate method.
///
/// - **Greedy**: `h(x) = u_{j*}` with `j* = argmax_j Q̂(x, u_j)` (ties to the first action),
///   applied as its value in the [`ActionList`] (`M` actions, as many as the Q-function has).
/// - **Actor**: `h(x) = sat(φ(x)ᵀϑ)` clamped into `[low, high]` (actor-critic's policy, one
///   input).
///
/// In files (serde): `{"kind": "greedy", "q": ..., "actions": [...]}` or
/// `{"kind": "actor", "actor": ..., "low": ..., "high": ...}`; reading one checks it as the
/// constructors do.
///
/// ```
/// use rlcontrol::approx::{ApproximatorSpec, FittedQ, LinearFunction, LinearQ, Policy};
/// use rlcontrol::mdp::ActionList;
/// let features = ApproximatorSpec::Triangular { centres: vec![2] }.build(&[0.0], &[1.0])?;
/// // Q(x, u_0) = 1 − x, Q(x, u_1) = x: the greedy action switches at x = 0.5.
/// let q = LinearQ { features: features.clone(), actions: 2, theta: vec![1.0, 0.0, 0.0, 1.0] };
/// let greedy = Policy::greedy(FittedQ::Linear(q), ActionList::scalars(vec![-2.0, 2.0]))?;
/// assert_eq!(greedy.action(&[0.25]), [-2.0]);
/// assert_eq!(greedy.actions_batch(&[0.25, 0.5, 0.75])?, [-2.0, -2.0, 2.0]);
/// assert_eq!(greedy.indices_batch(&[0.25, 0.75])?, [0, 1]);
/// // An actor 4x − 2 saturated to [−1, 1].
/// let actor = Policy::actor(LinearFunction::new(features, vec![-2.0, 2.0])?, -1.0, 1.0)?;
/// assert_eq!(actor.actions_batch(&[0.0, 0.625, 1.0])?, [-1.0, 0.5, 1.0]);
/// let text = serde_json::to_string(&actor).unwrap();
/// assert_eq!(serde_json::from_str::<Policy>(&text).unwrap(), actor);
/// # Ok::<(), rlcontrol::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Policy(Kind);

/// What a policy computes (and how it is written).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
enum Kind {
    Greedy {
        q: FittedQ,
        actions: ActionList,
    },
    Actor {
        actor: LinearFunction,
        low: f64,
        high: f64,
    },
}

/// Buffers of one evaluation of a [`Policy`]: keep one per thread.
#[derive(Debug, Clone, Default)]
pub struct PolicyScratch {
    q: FittedScratch,
    values: Vec<f64>,
    features: SparseFeatures,
}

impl Serialize for Policy {
    fn serialize<S: Serializer>(&self, serializer: S) -> std::result::Result<S::Ok, S::Error> {
        self.0.serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for Policy {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> std::result::Result<Self, D::Error> {
        match Kind::deserialize(deserializer)? {
            Kind::Greedy { q, actions } => Policy::greedy(q, actions),
            Kind::Actor { actor, low, high } => Policy::actor(actor, low, high),
        }
        .map_err(serde::de::Error::custom)
    }
}

impl Policy {
    /// The greedy policy of `q` over `actions` (`actions[j]` applied for action `j`); errors
    /// unless there are as many action values as `q` has actions and they are valid
    /// ([`ActionList::check`]).
    pub fn greedy(q: FittedQ, actions: ActionList) -> Result<Self> {
        actions.check()?;
        if actions.len() != q.num_actions() {
            return Err(Error::Shape(format!(
                "{} action values for a Q-function of {} actions",
                actions.len(),
                q.num_actions()
            )));
        }
        Ok(Policy(Kind::Greedy { q, actions }))
    }

    /// The actor `sat(φ(x)ᵀϑ)` into `[low, high]`; errors unless `low ≤ high`.
    pub fn actor(actor: LinearFunction, low: f64, high: f64) -> Result<Self> {
        if low.is_nan() || high.is_nan() || low > high {
            return Err(Error::setting(
                "actor bounds",
                format!("[{low}, {high}]"),
                "low ≤ high",
            ));
        }
        Ok(Policy(Kind::Actor { actor, low, high }))
    }

    /// `greedy` or `actor`.
    pub fn kind(&self) -> &'static str {
        match &self.0 {
            Kind::Greedy { .. } => "greedy",
            Kind::Actor { .. } => "actor",
        }
    }

    /// The state dimension `D`.
    pub fn dimension(&self) -> usize {
        match &self.0 {
            Kind::Greedy { q, .. } => q.dimension(),
            Kind::Actor { actor, .. } => actor.dimension(),
        }
    }

    /// Coordinates of each action the policy applies (the action list's dimension; 1 for an
    /// actor).
    pub fn inputs(&self) -> usize {
        match &self.0 {
            Kind::Greedy { actions, .. } => actions.dimension(),
            Kind::Actor { .. } => 1,
        }
    }

    /// The Q-function of a greedy policy (None for an actor).
    pub fn q(&self) -> Option<&FittedQ> {
        match &self.0 {
            Kind::Greedy { q, .. } => Some(q),
            Kind::Actor { .. } => None,
        }
    }

    /// The action values of a greedy policy (None for an actor).
    pub fn action_values(&self) -> Option<&ActionList> {
        match &self.0 {
            Kind::Greedy { actions, .. } => Some(actions),
            Kind::Actor { .. } => None,
        }
    }

    /// The linear function and the bounds `(low, high)` of an actor (None for a greedy
    /// policy).
    pub fn actor_parts(&self) -> Option<(&LinearFunction, f64, f64)> {
        match &self.0 {
            Kind::Actor { actor, low, high } => Some((actor, *low, *high)),
            Kind::Greedy { .. } => None,
        }
    }

    /// The greedy action index at `x` (None for an actor).
    pub fn index(&self, x: &[f64], scratch: &mut PolicyScratch) -> Option<usize> {
        match &self.0 {
            Kind::Greedy { q, .. } => {
                scratch.values.resize(q.num_actions(), 0.0);
                q.q_values(x, &mut scratch.q, &mut scratch.values);
                Some(first_argmax(&scratch.values))
            }
            Kind::Actor { .. } => None,
        }
    }

    /// Writes the action applied at `x` into `out` ([`Policy::inputs`] coordinates).
    pub fn action_into(&self, x: &[f64], scratch: &mut PolicyScratch, out: &mut [f64]) {
        match &self.0 {
            Kind::Greedy { actions, .. } => {
                let j = self.index(x, scratch).unwrap_or(0);
                out.copy_from_slice(actions.get(j));
            }
            Kind::Actor { actor, low, high } => {
                out[0] = actor.value(x, &mut scratch.features).clamp(*low, *high);
            }
        }
    }

    /// The action applied at `x`, [`Policy::inputs`] coordinates.
    pub fn action(&self, x: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.inputs()];
        self.action_into(x, &mut PolicyScratch::default(), &mut out);
        out
    }

    /// The greedy action indices of every state of `states` (row-major, `D` coordinates
    /// each), in parallel for large batches with the same bits for any number of threads; an
    /// [`Error::Unsupported`] for an actor, whose actions are continuous.
    pub fn indices_batch(&self, states: &[f64]) -> Result<Vec<usize>> {
        match &self.0 {
            Kind::Greedy { q, .. } => q.greedy_batch(states),
            Kind::Actor { .. } => Err(Error::Unsupported(
                "an actor's actions are continuous: it has no action indices".into(),
            )),
        }
    }

    /// The actions applied in every state of `states`, row-major `n × inputs`, in parallel
    /// for large batches with the same bits as [`Policy::action`] one state at a time.
    pub fn actions_batch(&self, states: &[f64]) -> Result<Vec<f64>> {
        match &self.0 {
            Kind::Greedy { actions, .. } => {
                let w = actions.dimension();
                let indices = self.indices_batch(states)?;
                let mut out = Vec::with_capacity(indices.len() * w);
                for j in indices {
                    out.extend_from_slice(actions.get(j));
                }
                Ok(out)
            }
            Kind::Actor { actor, low, high } => actor.map_batch(states, |y| y.clamp(*low, *high)),
        }
    }
}
