//! [`RbfPolicy`]: the policy class of cross-entropy policy search (Busoniu, Babuska, De
//! Schutter & Ernst 2010, ch. 6), `N` Gaussian RBFs with a centre, a width per state dimension
//! and a discrete action each, also a [`QApproximator`] whose greedy action is the policy's.
//! The search itself (its sampling distribution and loop) is in the offline methods.

use serde::{Deserialize, Serialize};

use super::QApproximator;

/// A policy of `N` axis-aligned Gaussian RBFs, each with a discrete action (the policy class of
/// cross-entropy policy search, Busoniu et al. 2010, ch. 6):
/// `h(x) = u_{i*}`, `i* = argmax_i φ_i(x)`, `φ_i(x) = exp(−½ Σ_d ((x_d − c_{i,d}) / b_{i,d})²)`
/// (the Gaussian of [`RbfGrid`](crate::approx::basis::RbfGrid), with its own centre and widths
/// per RBF; normalizing the RBFs would not change the argmax).
///
/// The argmax is taken on the exponents, so states far from every centre (where all `φ_i`
/// underflow to 0) still get the action of the nearest RBF in the scaled distance (as long as
/// the scaled squared distances differ in floating point). Ties go to the smaller action
/// index. As a [`QApproximator`], `Q̂(x, u_j) = max_{i: u_i = j} ln φ_i(x)`
/// (`−∞` for an action no RBF carries), so its greedy action is `h(x)` and the greedy rollouts
/// of the evaluation module run it.
///
/// ```
/// use rlcontrol::approx::RbfPolicy;
/// // Two RBFs on a line: action 0 around −1, action 1 around +1 (at 50 both φ underflow).
/// let h = RbfPolicy::new(1, 2, vec![-1.0, 1.0], vec![0.5, 0.5], vec![0, 1])?;
/// assert_eq!((h.action(&[-2.0]), h.action(&[0.3]), h.action(&[50.0])), (0, 1, 1));
/// # Ok::<(), rlcontrol::Error>(())
/// ```
///
/// In files (serde): `{"dimension", "num_actions", "centres", "widths", "actions"}`; reading
/// one validates it as [`RbfPolicy::new`] does.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RbfPolicyParts")]
pub struct RbfPolicy {
    dimension: usize,
    num_actions: usize,
    centres: Vec<f64>,
    widths: Vec<f64>,
    actions: Vec<usize>,
}

/// An [`RbfPolicy`] as read, before it is validated.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RbfPolicyParts {
    dimension: usize,
    num_actions: usize,
    centres: Vec<f64>,
    widths: Vec<f64>,
    actions: Vec<usize>,
}

impl TryFrom<RbfPolicyParts> for RbfPolicy {
    type Error = crate::Error;

    fn try_from(p: RbfPolicyParts) -> crate::Result<Self> {
        RbfPolicy::new(p.dimension, p.num_actions, p.centres, p.widths, p.actions)
    }
}

impl RbfPolicy {
    /// A policy from parts the caller has made valid (the draws of the cross-entropy
    /// distribution: finite centres, positive widths, actions below `num_actions`).
    pub(crate) fn from_parts(
        dimension: usize,
        num_actions: usize,
        centres: Vec<f64>,
        widths: Vec<f64>,
        actions: Vec<usize>,
    ) -> Self {
        RbfPolicy {
            dimension,
            num_actions,
            centres,
            widths,
            actions,
        }
    }

    /// A policy in dimension `D` over `num_actions` discrete actions from the centres and
    /// widths of its RBFs (row-major, `D` values per RBF) and their actions.
    ///
    /// Errors: no RBF, arrays of different lengths, a non-finite centre, a width that is not
    /// finite and positive, an action index `≥ num_actions`.
    pub fn new(
        dimension: usize,
        num_actions: usize,
        centres: Vec<f64>,
        widths: Vec<f64>,
        actions: Vec<usize>,
    ) -> crate::Result<Self> {
        let n = actions.len();
        if n == 0
            || dimension == 0
            || centres.len() != n * dimension
            || widths.len() != n * dimension
        {
            return Err(crate::Error::Shape(format!(
                "an RBF policy needs at least one RBF and D = {dimension} ≥ 1 centre and width values per RBF: {} centres, {} widths, {n} actions",
                centres.len(),
                widths.len()
            )));
        }
        if let Some(c) = centres.iter().find(|c| !c.is_finite()) {
            return Err(crate::Error::setting("centre", c, "a finite number"));
        }
        if let Some(b) = widths.iter().find(|b| !(b.is_finite() && **b > 0.0)) {
            return Err(crate::Error::setting("width", b, "a finite number > 0"));
        }
        if let Some(&u) = actions.iter().find(|&&u| u >= num_actions) {
            crate::validate::index("action", u, num_actions, "action")?;
        }
        Ok(RbfPolicy {
            dimension,
            num_actions,
            centres,
            widths,
            actions,
        })
    }

    /// Number of RBFs `N`.
    pub fn len(&self) -> usize {
        self.actions.len()
    }

    /// Whether the policy has no RBF (never true for a policy from [`RbfPolicy::new`]).
    pub fn is_empty(&self) -> bool {
        self.actions.is_empty()
    }

    /// State dimension `D`.
    pub fn dimension(&self) -> usize {
        self.dimension
    }

    /// Centres `c_{i,d}`, row-major.
    pub fn centres(&self) -> &[f64] {
        &self.centres
    }

    /// Widths `b_{i,d}`, row-major.
    pub fn widths(&self) -> &[f64] {
        &self.widths
    }

    /// The action index `u_i` of each RBF.
    pub fn actions(&self) -> &[usize] {
        &self.actions
    }

    /// `ln φ_i(x) = −½ Σ_d ((x_d − c_{i,d}) / b_{i,d})²`.
    pub fn log_activation(&self, i: usize, x: &[f64]) -> f64 {
        let d = self.dimension;
        let (c, b) = (
            &self.centres[i * d..(i + 1) * d],
            &self.widths[i * d..(i + 1) * d],
        );
        -0.5 * x
            .iter()
            .zip(c.iter().zip(b))
            .map(|(x, (c, b))| ((x - c) / b).powi(2))
            .sum::<f64>()
    }

    /// `h(x)`: the action of the RBF with the largest activation (ties to the smaller action;
    /// the greedy action of the [`QApproximator`] view, bit for bit).
    pub fn action(&self, x: &[f64]) -> usize {
        let (mut best, mut action) = (f64::NEG_INFINITY, 0);
        for (i, &u) in self.actions.iter().enumerate() {
            let e = self.log_activation(i, x);
            if e > best || (e == best && u < action) {
                (best, action) = (e, u);
            }
        }
        action
    }
}

impl QApproximator for RbfPolicy {
    type Scratch = ();

    fn num_actions(&self) -> usize {
        self.num_actions
    }

    /// `Q̂(x, u_j) = max_{i: u_i = j} ln φ_i(x)`, `−∞` for an action of no RBF.
    fn q_values(&self, x: &[f64], _scratch: &mut (), out: &mut [f64]) {
        out.fill(f64::NEG_INFINITY);
        for (i, &u) in self.actions.iter().enumerate() {
            let e = self.log_activation(i, x);
            if e > out[u] {
                out[u] = e;
            }
        }
    }
}
