//! Local linear regression (LLR, chapter 7 of the notes): a memory of samples and, for each query, an affine
//! least-squares fit to the K nearest of them.
//!
//! Rule: for a query `x`, take the K samples `x_1 … x_K` of the memory nearest to `x` under the
//! weighted Euclidean distance `‖W (x − x')‖` (`W = diag(w)`, e.g. `diag(1/2, 1/1.5)` maps the
//! box `[−2,2]×[−1.5,1.5]` to `[−1,1]²`), fit `β = argmin Σ_i (q_i − [x_iᵀ, 1] β)²` and return
//! `[xᵀ, 1] β`.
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
//! problem is solved by a hand-written Householder QR with column pivoting (no normal
//! equations, no inverse, no allocation). Fallbacks, in order:
//!
//! 1. no sample with that action in the memory: `Q̂ = 0` ([`LocalFit::NoSamples`]);
//! 2. fewer samples than K: the fit uses all of them;
//! 3. the local system is singular or ill-conditioned — fewer than `D + 1` neighbours, all
//!    neighbours at the query, coincident or collinear (coplanar …) neighbours, i.e. a pivot
//!    `|R_kk| ≤ rcond · |R_00|` of the pivoted QR: the plain mean `(1/K) Σ q_i` of the
//!    neighbours' values ([`LocalFit::Mean`]).

use super::kd_tree::{KdTree, Neighbour, QueryStack};
use crate::approx::{QApproximator, QRegressor, StateActions};
use crate::error::{Error, Result};
use rayon::prelude::*;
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

/// How a query's value was obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LocalFit {
    /// The affine least-squares fit `[xᵀ, 1] β` of the neighbours.
    Affine,
    /// The local system was singular or ill-conditioned: the plain mean of the neighbours' values.
    Mean,
    /// The memory holds no sample of that action: `0`.
    NoSamples,
}

/// Buffers of one LLR query (neighbour list, search stack, the local least-squares system), so
/// that queries allocate nothing once the buffers have grown. Keep one per thread.
#[derive(Debug, Clone, Default)]
pub struct LlrScratch {
    scaled: Vec<f64>,
    stack: QueryStack,
    neighbours: Vec<Neighbour>,
    matrix: Vec<f64>,
    rhs: Vec<f64>,
    permutation: Vec<usize>,
    beta: Vec<f64>,
}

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
/// let mut llr = Llr::new(LlrSettings::new(3, vec![1.0], 2)).unwrap();
/// llr.fit(&inputs, &targets).unwrap();
/// let mut scratch = Default::default();
/// let mut q = [0.0; 2];
/// llr.q_values(&[10.0], &mut scratch, &mut q);
/// assert!((q[0] - 11.0).abs() < 1e-9 && (q[1] + 8.0).abs() < 1e-9);
/// ```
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
        let Some(memory) = self.memories.get(action) else {
            return (0.0, LocalFit::NoSamples);
        };
        scratch.scaled.clear();
        scratch
            .scaled
            .extend(x.iter().zip(&self.settings.weights).map(|(x, w)| w * x));
        local_fit(memory, &self.settings, scratch)
    }

    /// The prediction at `(x, u_j)` as a linear combination of the memory's values:
    /// `Q̂(x, u_j) = Σ_k w_k q_{i_k}` over the neighbours, written into `out` as
    /// `(i_k, w_k)` with `i_k` the index of the sample among the inputs of the last fit.
    ///
    /// Both the affine fit and its fallback (the mean) are linear in the neighbours' values, so
    /// for a fixed query the weights do not depend on `q`: fitted Q-iteration computes them
    /// once for every next state and then each iteration costs `K` multiply-adds per query.
    pub fn query_weights(
        &self,
        x: &[f64],
        action: usize,
        scratch: &mut LlrScratch,
        out: &mut Vec<(u32, f64)>,
    ) -> LocalFit {
        out.clear();
        let Some(memory) = self.memories.get(action) else {
            return LocalFit::NoSamples;
        };
        scratch.scaled.clear();
        scratch
            .scaled
            .extend(x.iter().zip(&self.settings.weights).map(|(x, w)| w * x));
        // The fit is linear in the values: probe it with each unit vector.
        memory.tree.nearest(
            &scratch.scaled,
            self.settings.neighbours,
            &mut scratch.stack,
            &mut scratch.neighbours,
        );
        let mut kind = LocalFit::NoSamples;
        for k in 0..scratch.neighbours.len() {
            let slot = scratch.neighbours[k].slot;
            let (weight, fit) = fit_neighbours(memory, &self.settings, scratch, |s| {
                f64::from(u8::from(s == slot))
            });
            kind = fit;
            out.push((memory.input[slot as usize], weight));
        }
        kind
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
    /// Replaces the memory with `(x_i, u_i, q_i)` and builds one k-d tree per action (in
    /// parallel on rayon; the trees do not depend on the thread count). When `inputs` equal
    /// those of the memory, only the values are replaced, as by [`Llr::set_values`].
    fn is_linear_smoother(&self) -> bool {
        true
    }

    fn smoother_weights(
        &self,
        x: &[f64],
        action: usize,
        scratch: &mut LlrScratch,
        out: &mut Vec<(u32, f64)>,
    ) {
        self.query_weights(x, action, scratch, out);
    }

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

/// The local fit at the scaled query `scratch.scaled` in `memory`.
fn local_fit(memory: &Memory, settings: &LlrSettings, scratch: &mut LlrScratch) -> (f64, LocalFit) {
    memory.tree.nearest(
        &scratch.scaled,
        settings.neighbours,
        &mut scratch.stack,
        &mut scratch.neighbours,
    );
    fit_neighbours(memory, settings, scratch, |slot| {
        memory.values[slot as usize]
    })
}

/// The local fit to the neighbours already found in `scratch.neighbours`, with the value of
/// each neighbour given by `value` (a function of its tree slot).
fn fit_neighbours(
    memory: &Memory,
    settings: &LlrSettings,
    scratch: &mut LlrScratch,
    value: impl Fn(u32) -> f64,
) -> (f64, LocalFit) {
    let LlrScratch {
        scaled,
        neighbours,
        matrix,
        rhs,
        permutation,
        beta,
        ..
    } = scratch;
    let n = neighbours.len();
    if n == 0 {
        return (0.0, LocalFit::NoSamples);
    }
    let mean = neighbours.iter().map(|nb| value(nb.slot)).sum::<f64>() / n as f64;
    let dimension = scaled.len();
    let p = dimension + 1;
    let radius = neighbours[n - 1].distance2.sqrt();
    if n < p || !(radius > 0.0 && radius.is_finite()) {
        return (mean, LocalFit::Mean);
    }
    // Column-major n × p: [(z_i − z)/r, 1]; right-hand side q_i − mean. Capacity for the
    // largest neighbour count of this memory, so later queries do not grow the buffers.
    let most = settings.neighbours.min(memory.values.len());
    matrix.clear();
    matrix.reserve(most * p);
    matrix.resize(n * p, 1.0);
    rhs.clear();
    rhs.reserve(most);
    for (i, nb) in neighbours.iter().enumerate() {
        let point = memory.tree.point(nb.slot);
        for d in 0..dimension {
            matrix[d * n + i] = (point[d] - scaled[d]) / radius;
        }
        rhs.push(value(nb.slot) - mean);
    }
    match solve_least_squares(matrix, rhs, n, p, settings.rcond, permutation, beta) {
        // The intercept (last column) is the prediction at the query (z − z = 0).
        Some(()) => {
            let prediction = mean + beta[dimension];
            if prediction.is_finite() {
                (prediction, LocalFit::Affine)
            } else {
                (mean, LocalFit::Mean)
            }
        }
        None => (mean, LocalFit::Mean),
    }
}

/// Least squares `min ‖A β − b‖` for a column-major `n × p` matrix `A` (`n ≥ p`) by Householder
/// QR with column pivoting (Businger & Golub). Overwrites `A` and `b`; writes `β` into `beta`.
/// Returns `None` when a pivot `|R_kk| ≤ rcond · |R_00|` (numerically rank deficient).
fn solve_least_squares(
    a: &mut [f64],
    b: &mut [f64],
    n: usize,
    p: usize,
    rcond: f64,
    permutation: &mut Vec<usize>,
    beta: &mut Vec<f64>,
) -> Option<()> {
    permutation.clear();
    permutation.extend(0..p);
    beta.reserve(p);
    let mut r00 = 0.0;
    for k in 0..p {
        // Pivot: the remaining column with the largest norm below row k.
        let mut best = (k, -1.0);
        for j in k..p {
            let s: f64 = a[j * n + k..(j + 1) * n].iter().map(|v| v * v).sum();
            if s > best.1 {
                best = (j, s);
            }
        }
        let (j, s) = best;
        if j != k {
            for i in 0..n {
                a.swap(k * n + i, j * n + i);
            }
            permutation.swap(k, j);
        }
        let alpha = s.sqrt();
        if k == 0 {
            r00 = alpha;
        }
        if alpha.is_nan() || alpha <= rcond * r00 {
            return None;
        }
        // Householder reflector H = I − τ v vᵀ with H a_k = β e_k.
        let x0 = a[k * n + k];
        let diagonal = if x0 >= 0.0 { -alpha } else { alpha };
        let v0 = x0 - diagonal;
        // vᵀv = v0² + Σ_{i>k} a_ik² = v0² + s − x0².
        let vnorm2 = v0 * v0 + (s - x0 * x0).max(0.0);
        if vnorm2 > 0.0 {
            let tau = 2.0 / vnorm2;
            let reflect = |column: &mut [f64], a_k: &[f64]| {
                let mut dot = v0 * column[k];
                for i in k + 1..n {
                    dot += a_k[i] * column[i];
                }
                let f = tau * dot;
                column[k] -= f * v0;
                for i in k + 1..n {
                    column[i] -= f * a_k[i];
                }
            };
            let (head, tail) = a.split_at_mut((k + 1) * n);
            let a_k = &head[k * n..];
            for column in tail.chunks_mut(n) {
                reflect(column, a_k);
            }
            reflect(b, a_k);
        }
        a[k * n + k] = diagonal;
    }
    // Back substitution R y = (Qᵀ b)[..p], then β[perm[k]] = y_k.
    beta.clear();
    beta.resize(p, 0.0);
    for k in (0..p).rev() {
        let mut sum = b[k];
        for j in k + 1..p {
            sum -= a[j * n + k] * beta[j];
        }
        beta[k] = sum / a[k * n + k];
    }
    // Undo the pivoting: y is in pivoted order (b[..p] is free now, n ≥ p).
    b[..p].copy_from_slice(beta);
    for (k, &column) in permutation.iter().enumerate() {
        beta[column] = b[k];
    }
    Some(())
}

/// Local linear regression of a scalar function `g(x)` over a memory of samples `(x_i, g_i)`
/// (Ex. 7.1–7.2): `ĝ(x) = [xᵀ, 1] β`, `β` the least-squares fit to the K samples
/// nearest to `x` under `‖W (x − x')‖`. An [`Llr`] with one action; same fallbacks.
///
/// ```
/// use rlcontrol::approx::nonparametric::LlrRegressor;
/// let mut llr = LlrRegressor::new(3, vec![1.0, 1.0]).unwrap();
/// // g(x) = 1 + 2 x_1 − x_2 at four points.
/// let states = [0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 1.0];
/// let g: Vec<f64> = states.chunks(2).map(|x| 1.0 + 2.0 * x[0] - x[1]).collect();
/// llr.fit(&states, &g).unwrap();
/// let mut scratch = Default::default();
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
