//! Local linear regression (LLR, chapter 7 of the notes): a memory of samples and, for each query, an affine
//! least-squares fit to the K nearest of them.
//!
//! Rule: for a query `x`, take the K samples `x_1 … x_K` of the memory nearest to `x` under the
//! weighted Euclidean distance `‖W (x − x')‖` (`W = diag(w)`, e.g. `diag(1/2, 1/1.5)` maps the
//! box `[−2,2]×[−1.5,1.5]` to `[−1,1]²`), fit `β = argmin Σ_i (q_i − [x_iᵀ, 1] β)²` and return
//! `[xᵀ, 1] β`, clipped to the range of the K neighbours' values ([`LlrSettings::clip`], on by
//! default: the affine fit extrapolates beyond its neighbours near the edges of the sampled
//! box, which fitted Q-iteration can amplify until it diverges; clipped, LLR is an averager).
//!
//! - [`Llr`]: the Q approximator of fitted Q-iteration with LLR: one memory (and one k-d tree)
//!   per discrete action, `Q̂(x, u_j)` regressed on the samples whose action is `u_j`.
//!   [`Llr::set_values`] replaces the memory's Q-values and keeps the samples and trees, which is
//!   how fitted Q-iteration with LLR updates its memory every iteration.
//! - [`LlrRegressor`]: the same for a scalar function `g(x)` (one memory), as in the Rosenbrock
//!   example of chapter 7 of the notes.
//!
//! The local fit is computed in the scaled coordinates `z = W x`, centred on the query and
//! divided by the distance `r` of the farthest neighbour, `[(z_i − z)/r, 1]`, so the prediction
//! is the fitted intercept and the columns are of order 1. The small `K × (D+1)` least-squares
//! problem is solved by faer's Householder QR with column pivoting (no normal equations, no
//! inverse), in buffers kept in the [`LlrScratch`], so that queries allocate nothing. Fallbacks,
//! in order:
//!
//! 1. no sample with that action in the memory: `Q̂ = 0` ([`LocalFit::NoSamples`]);
//! 2. fewer samples than K: the fit uses all of them;
//! 3. the local system is singular or ill-conditioned — fewer than `D + 1` neighbours, all
//!    neighbours at the query, coincident or collinear (coplanar …) neighbours, i.e. a pivot
//!    `|R_kk| ≤ rcond · |R_00|` of the pivoted QR: the plain mean `(1/K) Σ q_i` of the
//!    neighbours' values ([`LocalFit::Mean`]).
//!
//! Files:
//!
//! - `mod.rs`: [`Llr`], its memories (one k-d tree per action) and the [`QApproximator`] and
//!   [`QRegressor`] implementations;
//! - `settings.rs`: [`LlrSettings`] and [`DEFAULT_RCOND`];
//! - `local_fit.rs`: one query — the neighbour search, the local affine fit and its fallbacks,
//!   as a value or as smoother weights — with [`LocalFit`] and [`LlrScratch`];
//! - `qr.rs`: the local least-squares problem on faer's column-pivoting QR, in reusable buffers;
//! - `regressor.rs`: [`LlrRegressor`], the scalar (one-action) variant;
//! - `tests.rs`: unit tests of the local fit and its QR workspace.

mod local_fit;
mod qr;
mod regressor;
mod settings;
#[cfg(test)]
mod tests;

pub use local_fit::{LlrScratch, LocalFit};
pub(crate) use qr::PivotedQr;
pub use regressor::LlrRegressor;
pub use settings::{DEFAULT_RCOND, LlrSettings};

use super::kd_tree::KdTree;
use crate::approx::{QApproximator, QRegressor, StateActions};
use crate::error::{Error, Result};
use rayon::prelude::*;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// The memory of one action: its samples' scaled states in a k-d tree and their values.
#[derive(Debug, Clone, PartialEq, Default)]
struct Memory {
    tree: KdTree,
    /// `q` of each sample, in tree order.
    values: Vec<f64>,
    /// The index of each sample (tree order) among the inputs of the last fit.
    input: Vec<u32>,
}

/// Local linear regression of `Q̂(x, u_j)` over a memory of samples `(x_i, u_i, q_i)` with one
/// k-d tree per discrete action (chapter 7 of the notes; the LLR variant of fitted Q-iteration, Alg. 8.2).
///
/// `Q̂(x, u_j) = [xᵀ, 1] β` with `β` the least-squares fit to the K samples with action `j`
/// nearest to `x` under `‖W (x − x')‖`; see the [module documentation](self) for the fallbacks.
///
/// ```
/// use rlcontrol::approx::nonparametric::{Llr, LlrSettings};
/// use rlcontrol::approx::{QApproximator, QRegressor, StateActions};
///
/// // Q(x, u_0) = x + 1 and Q(x, u_1) = 2 − x from four samples each.
/// let states: Vec<f64> = [0.0, 1.0, 2.0, 3.0, 0.5, 1.5, 2.5, 3.5].to_vec();
/// let actions = vec![0, 0, 0, 0, 1, 1, 1, 1];
/// let targets: Vec<f64> =
///     states.iter().zip(&actions).map(|(x, &u)| if u == 0 { x + 1.0 } else { 2.0 - x }).collect();
/// let inputs = StateActions { dimension: 1, states, actions };
/// let mut scratch = Default::default();
/// let mut q = [0.0; 2];
/// // The plain affine fit extrapolates: at x = 10 it gives x + 1 = 11 and 2 − x = −8.
/// let mut plain = Llr::new(LlrSettings::new(3, vec![1.0], 2).with_clip(false)).unwrap();
/// plain.fit(&inputs, &targets).unwrap();
/// plain.q_values(&[10.0], &mut scratch, &mut q);
/// assert!((q[0] - 11.0).abs() < 1e-9 && (q[1] + 8.0).abs() < 1e-9);
/// // By default each prediction is clipped to its neighbours' values (3 … 4 and −1.5 … −0.5).
/// let mut llr = Llr::new(LlrSettings::new(3, vec![1.0], 2)).unwrap();
/// llr.fit(&inputs, &targets).unwrap();
/// llr.q_values(&[10.0], &mut scratch, &mut q);
/// assert!((q[0] - 4.0).abs() < 1e-12 && (q[1] + 1.5).abs() < 1e-12);
/// llr.q_values(&[1.25], &mut scratch, &mut q); // inside: the affine values
/// assert!((q[0] - 2.25).abs() < 1e-9 && (q[1] - 0.75).abs() < 1e-9);
/// ```
///
/// In files (serde) an LLR approximator is its settings and its memory in the order of the
/// last fit, `{"settings": ..., "states": [...], "actions": [...], "values": [...]}`; reading
/// one fits a new approximator to that memory, which rebuilds the same trees (bit for bit).
#[derive(Debug, Clone, PartialEq)]
pub struct Llr {
    settings: LlrSettings,
    /// One memory per action.
    memories: Vec<Memory>,
    /// The inputs of the last [`QRegressor::fit`].
    inputs: StateActions,
    /// For each input `i`: its action's memory and its position in that memory's tree order.
    locations: Vec<(u32, u32)>,
}

impl Llr {
    /// An LLR approximator with an empty memory (`Q̂ = 0` everywhere until it is fitted).
    pub fn new(settings: LlrSettings) -> Result<Self> {
        settings.validate()?;
        let memories = vec![Memory::default(); settings.actions];
        Ok(Llr {
            inputs: StateActions {
                dimension: settings.dimension(),
                ..StateActions::default()
            },
            settings,
            memories,
            locations: Vec::new(),
        })
    }

    /// The settings.
    pub fn settings(&self) -> &LlrSettings {
        &self.settings
    }

    /// State dimension `D`.
    pub fn dimension(&self) -> usize {
        self.settings.dimension()
    }

    /// Number of samples in the memory.
    pub fn len(&self) -> usize {
        self.locations.len()
    }

    /// Whether the memory is empty.
    pub fn is_empty(&self) -> bool {
        self.locations.is_empty()
    }

    /// Number of samples in the memory of action `j`.
    pub fn samples_of(&self, action: usize) -> usize {
        self.memories.get(action).map_or(0, |m| m.values.len())
    }

    /// The inputs `(x_i, u_i)` of the memory, in the order of the last fit.
    pub fn inputs(&self) -> &StateActions {
        &self.inputs
    }

    /// The value `q_i` of sample `i` (in the order of the last fit).
    pub fn value(&self, i: usize) -> Option<f64> {
        let &(action, slot) = self.locations.get(i)?;
        Some(self.memories[action as usize].values[slot as usize])
    }

    /// Replaces the memory's values `q_i` (in the order of the inputs of the last fit), keeping
    /// the samples and their k-d trees: the memory update of fitted Q-iteration with LLR,
    /// `q_i ← r_i + γ max_u' Q̂(x'_i, u')`. Costs `O(n)`.
    pub fn set_values(&mut self, targets: &[f64]) -> Result<()> {
        check_targets(targets, self.len())?;
        for (&(action, slot), &q) in self.locations.iter().zip(targets) {
            self.memories[action as usize].values[slot as usize] = q;
        }
        Ok(())
    }

    /// `Q̂(x, u_j)` and how it was obtained (see the [module documentation](self)).
    ///
    /// `x` has `D` entries and `action < M`; an action out of range counts as one with no
    /// samples.
    pub fn query(&self, x: &[f64], action: usize, scratch: &mut LlrScratch) -> (f64, LocalFit) {
        debug_assert_eq!(x.len(), self.dimension());
        match self.memories.get(action) {
            Some(memory) => local_fit::predict(memory, &self.settings, x, scratch),
            None => (0.0, LocalFit::NoSamples),
        }
    }

    /// The prediction at `(x, u_j)` as a linear combination of the memory's values:
    /// `Q̂(x, u_j) = Σ_k w_k q_{i_k}` over the neighbours, written into `out` as
    /// `(i_k, w_k)` with `i_k` the index of the sample among the inputs of the last fit; with
    /// the safeguard ([`LlrSettings::clip`]) the prediction is that sum clipped to the range of
    /// the `q_{i_k}`.
    ///
    /// Both the affine fit and its fallback (the mean) are linear in the neighbours' values, so
    /// for a fixed query the weights do not depend on `q`: fitted Q-iteration computes them
    /// once for every next state and then each iteration costs `K` multiply-adds per query.
    /// The weights of the affine fit come from one factorization of the local system (the row
    /// of its pseudo-inverse that gives the intercept); they sum to 1 and reproduce
    /// [`Llr::query`] up to rounding (after the clip, when the settings clip).
    pub fn query_weights(
        &self,
        x: &[f64],
        action: usize,
        scratch: &mut LlrScratch,
        out: &mut Vec<(u32, f64)>,
    ) -> LocalFit {
        debug_assert_eq!(x.len(), self.dimension());
        match self.memories.get(action) {
            Some(memory) => local_fit::weights(memory, &self.settings, x, scratch, out),
            None => {
                out.clear();
                LocalFit::NoSamples
            }
        }
    }

    fn check_inputs(&self, inputs: &StateActions, targets: &[f64]) -> Result<()> {
        let dimension = self.dimension();
        if inputs.dimension != dimension {
            return Err(Error::setting(
                "dimension",
                inputs.dimension,
                &format!("the state dimension of the weights, {dimension}"),
            ));
        }
        if inputs.states.len() != inputs.len() * dimension {
            return Err(Error::setting(
                "states",
                format!("{} values", inputs.states.len()),
                &format!(
                    "{} values ({} pairs × dimension {dimension})",
                    inputs.len() * dimension,
                    inputs.len()
                ),
            ));
        }
        check_targets(targets, inputs.len())?;
        if inputs.len() > u32::MAX as usize {
            return Err(Error::TooLarge {
                what: "the LLR memory".to_string(),
                detail: format!("{} samples, at most {}", inputs.len(), u32::MAX),
            });
        }
        if let Some(x) = inputs.states.iter().find(|x| !x.is_finite()) {
            return Err(Error::setting("states", x, "finite state coordinates"));
        }
        if let Some(&u) = inputs.actions.iter().find(|&&u| u >= self.settings.actions) {
            return Err(Error::setting(
                "actions",
                u,
                &format!("action indices below M = {}", self.settings.actions),
            ));
        }
        Ok(())
    }
}

/// Checks that there is one finite target per sample.
fn check_targets(targets: &[f64], samples: usize) -> Result<()> {
    if targets.len() != samples {
        return Err(Error::setting(
            "targets",
            format!("{} values", targets.len()),
            &format!("one target per sample ({samples})"),
        ));
    }
    if let Some(q) = targets.iter().find(|q| !q.is_finite()) {
        return Err(Error::setting("targets", q, "finite values"));
    }
    Ok(())
}

/// An [`Llr`] as written: what refits it.
#[derive(Serialize)]
struct LlrView<'a> {
    settings: &'a LlrSettings,
    states: &'a [f64],
    actions: &'a [usize],
    values: Vec<f64>,
}

/// An [`Llr`] as read.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LlrParts {
    settings: LlrSettings,
    states: Vec<f64>,
    actions: Vec<usize>,
    values: Vec<f64>,
}

impl Serialize for Llr {
    fn serialize<S: Serializer>(&self, serializer: S) -> std::result::Result<S::Ok, S::Error> {
        LlrView {
            settings: &self.settings,
            states: &self.inputs.states,
            actions: &self.inputs.actions,
            values: (0..self.len()).filter_map(|i| self.value(i)).collect(),
        }
        .serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for Llr {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> std::result::Result<Self, D::Error> {
        let parts = LlrParts::deserialize(deserializer)?;
        let rebuilt = || -> Result<Llr> {
            let mut llr = Llr::new(parts.settings)?;
            let inputs = StateActions {
                dimension: llr.dimension(),
                states: parts.states,
                actions: parts.actions,
            };
            if !(inputs.is_empty() && parts.values.is_empty()) {
                llr.fit(&inputs, &parts.values)?;
            }
            Ok(llr)
        };
        rebuilt().map_err(serde::de::Error::custom)
    }
}

impl QApproximator for Llr {
    type Scratch = LlrScratch;

    fn num_actions(&self) -> usize {
        self.settings.actions
    }

    fn q_values(&self, x: &[f64], scratch: &mut LlrScratch, out: &mut [f64]) {
        debug_assert_eq!(out.len(), self.settings.actions);
        for (j, q) in out.iter_mut().enumerate() {
            *q = self.query(x, j, scratch).0;
        }
    }
}

impl QRegressor for Llr {
    /// `true`: every prediction is a linear combination of the memory's values.
    fn is_linear_smoother(&self) -> bool {
        true
    }

    /// Whether the settings clip predictions to the neighbours' range.
    fn clips_to_neighbours(&self) -> bool {
        self.settings.clip
    }

    /// The weights of [`Llr::query_weights`].
    fn smoother_weights(
        &self,
        x: &[f64],
        action: usize,
        scratch: &mut LlrScratch,
        out: &mut Vec<(u32, f64)>,
    ) {
        self.query_weights(x, action, scratch, out);
    }

    /// Replaces the memory with `(x_i, u_i, q_i)` and builds one k-d tree per action (in
    /// parallel on rayon; the trees do not depend on the thread count). When `inputs` equal
    /// those of the memory, only the values are replaced, as by [`Llr::set_values`].
    fn fit(&mut self, inputs: &StateActions, targets: &[f64]) -> Result<()> {
        self.check_inputs(inputs, targets)?;
        if *inputs == self.inputs {
            return self.set_values(targets);
        }
        let (dimension, actions) = (self.dimension(), self.settings.actions);
        // The scaled states of each action, and each input's position in its action's list.
        let mut scaled: Vec<Vec<f64>> = vec![Vec::new(); actions];
        let mut position = Vec::with_capacity(inputs.len());
        for i in 0..inputs.len() {
            let list = &mut scaled[inputs.actions[i]];
            position.push((list.len() / dimension.max(1)) as u32);
            list.extend(
                inputs
                    .state(i)
                    .iter()
                    .zip(&self.settings.weights)
                    .map(|(x, w)| w * x),
            );
        }
        let trees: Vec<KdTree> = scaled
            .par_iter()
            .map(|points| KdTree::new(dimension, points))
            .collect();
        // slot_of[j][p] = tree-order position of the p-th sample of action j.
        let mut memories = Vec::with_capacity(actions);
        let mut slot_of = Vec::with_capacity(actions);
        for tree in trees {
            let mut slots = vec![0u32; tree.len()];
            for (slot, &id) in tree.ids().iter().enumerate() {
                slots[id as usize] = slot as u32;
            }
            slot_of.push(slots);
            memories.push(Memory {
                values: vec![0.0; tree.len()],
                input: vec![0; tree.len()],
                tree,
            });
        }
        for (i, (&u, &p)) in inputs.actions.iter().zip(&position).enumerate() {
            let slot = slot_of[u][p as usize] as usize;
            memories[u].input[slot] = i as u32;
        }
        self.locations = inputs
            .actions
            .iter()
            .zip(&position)
            .map(|(&u, &p)| (u as u32, slot_of[u][p as usize]))
            .collect();
        self.memories = memories;
        self.inputs = inputs.clone();
        self.set_values(targets)
    }
}
