//! [`OneHot`]: tabular features of integer-valued 1-D states.

use crate::approx::{Features, Interpolating, SparseFeatures};
use serde::{Deserialize, Serialize};

/// What rebuilds a [`OneHot`].
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct OneHotParts {
    states: usize,
}

impl From<OneHot> for OneHotParts {
    fn from(f: OneHot) -> Self {
        OneHotParts { states: f.states }
    }
}

impl From<OneHotParts> for OneHot {
    fn from(p: OneHotParts) -> Self {
        OneHot::new(p.states)
    }
}

/// `φ_k(x) = 1` for `k = round(x)` (clamped to `0 … n−1`), 0 otherwise: a table as a linear
/// approximator. With the integer states as centres it is also interpolating, so fuzzy
/// Q-iteration, LSTD-Q and the approximate TD methods on an [`Embedded`](crate::mdp::Embedded)
/// finite MDP reduce to their tabular counterparts.
///
/// ```
/// use rlcontrol::approx::{Features, SparseFeatures, basis::OneHot};
/// let mut phi = SparseFeatures::default();
/// OneHot::new(6).eval(&[3.0], &mut phi);
/// assert_eq!((phi.indices.as_slice(), phi.values.as_slice()), (&[3][..], &[1.0][..]));
/// ```
///
/// In files (serde): `{"states": n}` (at least 1 when read back, as [`OneHot::new`] makes it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(into = "OneHotParts", from = "OneHotParts")]
pub struct OneHot {
    states: usize,
}

impl OneHot {
    /// One-hot features over `states` states (at least 1).
    pub fn new(states: usize) -> Self {
        OneHot {
            states: states.max(1),
        }
    }
}

impl Features for OneHot {
    fn len(&self) -> usize {
        self.states
    }

    fn dimension(&self) -> usize {
        1
    }

    fn eval(&self, x: &[f64], out: &mut SparseFeatures) {
        out.clear();
        let k = x[0].round().clamp(0.0, (self.states - 1) as f64) as usize;
        out.push(k, 1.0);
    }
}

impl Interpolating for OneHot {
    /// The centre of `φ_i` is the state `i`.
    fn centre_into(&self, i: usize, out: &mut [f64]) {
        out[0] = i as f64;
    }
}
