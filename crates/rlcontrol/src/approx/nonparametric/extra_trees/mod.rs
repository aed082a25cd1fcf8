//! Extremely randomized trees (extra-trees; Ernst, Geurts & Wehenkel 2005, "Tree-based batch
//! mode reinforcement learning", and Geurts, Ernst & Wehenkel 2006): the tree ensemble of fitted
//! Q-iteration.
//!
//! Growing rule, for each of the `M` trees, on the whole sample (no bootstrap): a node with at
//! least `n_min` samples whose outputs are not all equal, and with at least one input that is not
//! constant on it, is split; otherwise it is a leaf predicting the mean of its outputs. To split,
//! draw `K` of the node's non-constant inputs at random without replacement (all of them if fewer
//! than `K`), for each draw a cut-point `c` uniformly in `[min, max)` of that input over the
//! node, and keep the test `x_a ≤ c` with the largest variance reduction
//! `Var(S) − |S_l|/|S| Var(S_l) − |S_r|/|S| Var(S_r)` (the first one on ties). The prediction
//! is the average of the trees' leaf values.
//!
//! - [`ExtraTreesRegressor`]: one ensemble for a scalar function `g(x)`; tree `t` is grown with
//!   the generator `seeded(derive_seed(seed, t))`.
//! - [`ExtraTrees`]: the Q approximator, one ensemble per discrete action `u_j`, fitted on the
//!   samples whose action is `u_j`, grown as an [`ExtraTreesRegressor`] with seed
//!   `derive_seed(seed, j)`; an action without samples has `Q̂ = 0`.
//!
//! Trees are flat node arrays in preorder (the left child of node `i` is `i + 1`), all trees of
//! an ensemble in one array; growing allocates, prediction does not. Trees are grown in parallel
//! on rayon's current pool; each has its own seeded generator, so the ensemble is bit-identical
//! whatever the thread count (install a one-thread pool to grow them on one thread).

use crate::approx::{QApproximator, QRegressor, StateActions};
use crate::error::{Error, Result};
use crate::random::{derive_seed, seeded};
use rand::RngExt;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Marks a leaf in [`TreeNode::attribute`].
const LEAF: u32 = u32::MAX;

/// Settings of extremely randomized trees (Ernst et al. 2005).
///
/// The defaults are those of the paper for fitted Q-iteration: `M = 50` trees, `n_min = 2`
/// (fully grown trees), `K` = all inputs.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExtraTreesSettings {
    /// Ensemble size `M` (at least 1).
    pub trees: usize,
    /// `n_min`: nodes with fewer samples are leaves (at least 2).
    pub min_split: usize,
    /// `K`: inputs drawn per split; `None` means all input dimensions. Between 1 and `D`.
    pub attributes: Option<usize>,
    /// Master seed; tree `t` uses `derive_seed(seed, t)`.
    pub seed: u64,
}

impl Default for ExtraTreesSettings {
    fn default() -> Self {
        ExtraTreesSettings {
            trees: 50,
            min_split: 2,
            attributes: None,
            seed: 0,
        }
    }
}

impl ExtraTreesSettings {
    /// Checks every setting for inputs of dimension `dimension`; the error names the first one
    /// out of its domain.
    pub fn validate(&self, dimension: usize) -> Result<()> {
        if self.trees == 0 {
            return Err(Error::setting(
                "trees",
                0,
                "at least 1 tree (ensemble size M)",
            ));
        }
        if self.min_split < 2 {
            return Err(Error::setting(
                "min_split",
                self.min_split,
                "at least 2 (n_min: a split needs two samples)",
            ));
        }
        if dimension == 0 {
            return Err(Error::setting("dimension", 0, "at least 1 input dimension"));
        }
        if let Some(k) = self.attributes.filter(|k| !(1..=dimension).contains(k)) {
            return Err(Error::setting(
                "attributes",
                k,
                &format!("between 1 and the input dimension {dimension} (K)"),
            ));
        }
        Ok(())
    }

    /// `K`, with `None` resolved to `dimension`.
    fn attributes_for(&self, dimension: usize) -> usize {
        self.attributes.unwrap_or(dimension)
    }
}

/// A node of a tree: a test `x_a ≤ c` (left child next, right child at `right`) or a leaf.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct TreeNode {
    /// Tested input `a`, or [`LEAF`].
    attribute: u32,
    /// Index of the right child (`x_a > c`) in the ensemble's node array.
    right: u32,
    /// Cut-point `c`, or the leaf's prediction.
    value: f64,
}

/// A fitted ensemble of extremely randomized trees over inputs of dimension `D`: prediction
/// `ĝ(x) = (1/M) Σ_t ĝ_t(x)`, each `ĝ_t` the mean output of the leaf of tree `t` holding `x`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(try_from = "ForestData")]
pub struct Forest {
    dimension: usize,
    /// All trees' nodes, tree after tree, each in preorder.
    nodes: Vec<TreeNode>,
    /// Index of each tree's root in `nodes`.
    roots: Vec<u32>,
}

impl Forest {
    /// Grows an ensemble on `states` (row-major, `dimension` values each) and `targets`.
    /// Tree `t` uses the generator `seeded(derive_seed(settings.seed, t))`.
    pub fn grow(
        settings: &ExtraTreesSettings,
        dimension: usize,
        states: &[f64],
        targets: &[f64],
    ) -> Result<Forest> {
        settings.validate(dimension)?;
        check_samples(dimension, states, targets)?;
        // A tree has at most 2 n − 1 nodes for n samples.
        crate::memory::ensure(
            "trees",
            settings.trees,
            crate::memory::Size::of(settings.trees, 2 * targets.len().max(1))
                .times(std::mem::size_of::<TreeNode>()),
        )?;
        let trees: Vec<Vec<TreeNode>> = (0..settings.trees)
            .into_par_iter()
            .map(|t| {
                grow_tree(
                    settings,
                    dimension,
                    states,
                    targets,
                    derive_seed(settings.seed, t as u64),
                )
            })
            .collect();
        Forest::assemble(dimension, trees)
    }

    /// Concatenates trees into one node array.
    fn assemble(dimension: usize, trees: Vec<Vec<TreeNode>>) -> Result<Forest> {
        let total: usize = trees.iter().map(Vec::len).sum();
        if total > u32::MAX as usize {
            return Err(Error::TooLarge {
                what: "the extra-trees ensemble".to_string(),
                detail: format!("{total} nodes, at most {}", u32::MAX),
            });
        }
        let mut nodes = Vec::with_capacity(total);
        let mut roots = Vec::with_capacity(trees.len());
        for tree in trees {
            if tree.is_empty() {
                continue;
            }
            let offset = nodes.len() as u32;
            roots.push(offset);
            nodes.extend(tree.into_iter().map(|node| TreeNode {
                right: if node.attribute == LEAF {
                    0
                } else {
                    node.right + offset
                },
                ..node
            }));
        }
        Ok(Forest {
            dimension,
            nodes,
            roots,
        })
    }

    /// Input dimension `D`.
    pub fn dimension(&self) -> usize {
        self.dimension
    }

    /// Number of trees (0 for an ensemble grown on no samples).
    pub fn num_trees(&self) -> usize {
        self.roots.len()
    }

    /// Total number of nodes (tests and leaves) of all trees.
    pub fn num_nodes(&self) -> usize {
        self.nodes.len()
    }

    /// Total number of leaves of all trees.
    pub fn num_leaves(&self) -> usize {
        self.nodes.iter().filter(|n| n.attribute == LEAF).count()
    }

    /// `ĝ(x) = (1/M) Σ_t ĝ_t(x)`, 0 without trees. Allocates nothing. The average is clamped to
    /// the range of the trees' values, so rounding never takes it outside `[min, max]` of the
    /// targets.
    pub fn predict(&self, x: &[f64]) -> f64 {
        debug_assert_eq!(x.len(), self.dimension);
        if self.roots.is_empty() {
            return 0.0;
        }
        let (mut sum, mut low, mut high) = (0.0, f64::INFINITY, f64::NEG_INFINITY);
        for &root in &self.roots {
            let mut index = root as usize;
            loop {
                let node = self.nodes[index];
                if node.attribute == LEAF {
                    sum += node.value;
                    low = low.min(node.value);
                    high = high.max(node.value);
                    break;
                }
                let coordinate = x.get(node.attribute as usize).copied().unwrap_or(0.0);
                index = if coordinate <= node.value {
                    index + 1
                } else {
                    node.right as usize
                };
            }
        }
        (sum / self.roots.len() as f64).clamp(low, high)
    }
}

/// Checks a scalar-regression sample: shapes, finiteness, size.
fn check_samples(dimension: usize, states: &[f64], targets: &[f64]) -> Result<()> {
    if states.len() != targets.len() * dimension {
        return Err(Error::setting(
            "targets",
            format!("{} values", targets.len()),
            &format!(
                "one target per state ({} values of dimension {dimension} given)",
                states.len()
            ),
        ));
    }
    if targets.len() > u32::MAX as usize {
        return Err(Error::TooLarge {
            what: "the extra-trees sample".to_string(),
            detail: format!("{} samples, at most {}", targets.len(), u32::MAX),
        });
    }
    if let Some(x) = states.iter().find(|x| !x.is_finite()) {
        return Err(Error::setting("states", x, "finite inputs"));
    }
    if let Some(y) = targets.iter().find(|y| !y.is_finite()) {
        return Err(Error::setting("targets", y, "finite values"));
    }
    Ok(())
}

/// Grows one tree (see the module documentation for the rule) with the generator `seeded(seed)`.
/// Nodes in preorder; `right` indices are relative to the tree.
fn grow_tree(
    settings: &ExtraTreesSettings,
    dimension: usize,
    states: &[f64],
    targets: &[f64],
    seed: u64,
) -> Vec<TreeNode> {
    let n = targets.len();
    if n == 0 {
        return Vec::new();
    }
    let mut rng = seeded(seed);
    let attributes = settings.attributes_for(dimension);
    let coordinate = |i: u32, a: usize| states[i as usize * dimension + a];
    let mut index: Vec<u32> = (0..n as u32).collect();
    let mut nodes: Vec<TreeNode> = Vec::new();
    // Non-constant inputs of the node: (input, min, max).
    let mut candidates: Vec<(usize, f64, f64)> = Vec::with_capacity(dimension);
    // (start, end, parent whose right child this is, or u32::MAX)
    let mut stack: Vec<(usize, usize, u32)> = vec![(0, n, u32::MAX)];
    while let Some((start, end, parent)) = stack.pop() {
        let here = nodes.len() as u32;
        if parent != u32::MAX {
            nodes[parent as usize].right = here;
        }
        let set = &index[start..end];
        let (mut low, mut high, mut sum) = (f64::INFINITY, f64::NEG_INFINITY, 0.0);
        for &i in set {
            let y = targets[i as usize];
            low = low.min(y);
            high = high.max(y);
            sum += y;
        }
        let count = set.len();
        let mean = sum / count as f64;
        let leaf = TreeNode {
            attribute: LEAF,
            right: 0,
            value: if low == high {
                low
            } else {
                mean.clamp(low, high)
            },
        };
        if count < settings.min_split || low == high {
            nodes.push(leaf);
            continue;
        }
        candidates.clear();
        for a in 0..dimension {
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for &i in set {
                let c = coordinate(i, a);
                lo = lo.min(c);
                hi = hi.max(c);
            }
            if hi > lo {
                candidates.push((a, lo, hi));
            }
        }
        if candidates.is_empty() {
            nodes.push(leaf);
            continue;
        }
        // K of the non-constant inputs without replacement (partial Fisher–Yates), a uniform
        // cut-point in [min, max) for each, the best variance reduction.
        let mut best: Option<(f64, usize, f64)> = None;
        for c in 0..attributes.min(candidates.len()) {
            let pick = rng.random_range(c..candidates.len());
            candidates.swap(c, pick);
            let (a, lo, hi) = candidates[c];
            let mut cut = lo + rng.random::<f64>() * (hi - lo);
            if cut >= hi {
                cut = lo;
            }
            // With centred outputs y − ȳ, s_r = −s_l and the reduction of the sum of squares
            // is s_l²/n_l + s_r²/n_r = s_l² (1/n_l + 1/n_r); n_l, n_r ≥ 1 as lo ≤ c < hi.
            let (mut left, mut s_left) = (0usize, 0.0);
            for &i in set {
                if coordinate(i, a) <= cut {
                    left += 1;
                    s_left += targets[i as usize] - mean;
                }
            }
            let right = count - left;
            let score = s_left * s_left * (1.0 / left as f64 + 1.0 / right as f64);
            if best.is_none_or(|(s, _, _)| score > s) {
                best = Some((score, a, cut));
            }
        }
        let Some((_, a, cut)) = best else {
            nodes.push(leaf);
            continue;
        };
        // Partition index[start..end] into x_a ≤ c, then x_a > c.
        let set = &mut index[start..end];
        let mut middle = 0;
        for k in 0..set.len() {
            if coordinate(set[k], a) <= cut {
                set.swap(middle, k);
                middle += 1;
            }
        }
        nodes.push(TreeNode {
            attribute: a as u32,
            right: 0,
            value: cut,
        });
        stack.push((start + middle, end, here));
        stack.push((start, start + middle, u32::MAX));
    }
    nodes
}

/// Extremely randomized trees for a scalar function `g(x)` (Ernst et al. 2005): an ensemble of
/// `M` randomized trees grown on the whole sample, prediction the average of the trees.
///
/// ```
/// use rlcontrol::approx::nonparametric::{ExtraTreesRegressor, ExtraTreesSettings};
/// let mut trees = ExtraTreesRegressor::new(ExtraTreesSettings::default(), 1).unwrap();
/// let states = [0.0, 1.0, 2.0, 3.0];
/// trees.fit(&states, &[1.0, 1.0, 5.0, 5.0]).unwrap();
/// assert_eq!(trees.predict(&[0.5]), 1.0); // pure leaves with n_min = 2
/// assert_eq!(trees.predict(&[2.5]), 5.0);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ExtraTreesRegressor {
    settings: ExtraTreesSettings,
    forest: Forest,
}

impl ExtraTreesRegressor {
    /// An unfitted regressor (`ĝ = 0`) for inputs of dimension `dimension`.
    pub fn new(settings: ExtraTreesSettings, dimension: usize) -> Result<Self> {
        settings.validate(dimension)?;
        Ok(ExtraTreesRegressor {
            settings,
            forest: Forest {
                dimension,
                ..Forest::default()
            },
        })
    }

    /// The settings.
    pub fn settings(&self) -> &ExtraTreesSettings {
        &self.settings
    }

    /// Grows a new ensemble on `states` (row-major, `D` values each) and `targets`.
    pub fn fit(&mut self, states: &[f64], targets: &[f64]) -> Result<()> {
        self.forest = Forest::grow(&self.settings, self.forest.dimension, states, targets)?;
        Ok(())
    }

    /// `ĝ(x)`; allocates nothing.
    pub fn predict(&self, x: &[f64]) -> f64 {
        self.forest.predict(x)
    }

    /// The fitted ensemble.
    pub fn forest(&self) -> &Forest {
        &self.forest
    }
}

/// Extremely randomized trees as a Q approximator (fitted Q-iteration, Ernst et al. 2005):
/// one ensemble per discrete action, `Q̂(x, u_j)` the ensemble fitted on the samples whose
/// action is `u_j` (grown with seed `derive_seed(seed, j)`); `Q̂(·, u_j) = 0` when there are no
/// such samples.
///
/// ```
/// use rlcontrol::approx::nonparametric::{ExtraTrees, ExtraTreesSettings};
/// use rlcontrol::approx::{QApproximator, QRegressor, StateActions};
/// let mut q = ExtraTrees::new(ExtraTreesSettings::default(), 1, 2).unwrap();
/// let inputs = StateActions { dimension: 1, states: vec![0.0, 1.0, 0.0, 1.0], actions: vec![0, 0, 1, 1] };
/// q.fit(&inputs, &[1.0, 2.0, -1.0, -1.0]).unwrap();
/// let mut out = [0.0; 2];
/// q.q_values(&[1.0], &mut (), &mut out);
/// assert_eq!(out, [2.0, -1.0]);
/// ```
///
/// It serializes to its settings and trees; reading checks that every tree's links stay
/// within it and lead forward, so a read ensemble predicts without panicking.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ExtraTreesData")]
pub struct ExtraTrees {
    settings: ExtraTreesSettings,
    dimension: usize,
    forests: Vec<Forest>,
}

/// [`Forest`] as read, before its links are checked.
#[derive(Deserialize)]
struct ForestData {
    dimension: usize,
    nodes: Vec<TreeNode>,
    roots: Vec<u32>,
}

impl TryFrom<ForestData> for Forest {
    type Error = Error;

    /// Checks the links: roots and right children inside the node array, every test's left
    /// child (the next node) and right child after it, tested inputs below the dimension.
    fn try_from(data: ForestData) -> Result<Self> {
        let n = data.nodes.len();
        let bad = |what: String| Err(Error::Format(format!("an extra-trees ensemble {what}")));
        if let Some(root) = data.roots.iter().find(|&&r| r as usize >= n) {
            return bad(format!("has a root {root} beyond its {n} nodes"));
        }
        for (i, node) in data.nodes.iter().enumerate() {
            if node.attribute == LEAF {
                continue;
            }
            if node.attribute as usize >= data.dimension {
                return bad(format!(
                    "tests input {} of {}",
                    node.attribute, data.dimension
                ));
            }
            if i + 1 >= n || (node.right as usize) <= i || node.right as usize >= n {
                return bad(format!("has a node {i} whose children are not after it"));
            }
        }
        Ok(Forest {
            dimension: data.dimension,
            nodes: data.nodes,
            roots: data.roots,
        })
    }
}

/// [`ExtraTrees`] as read, before its parts are checked.
#[derive(Deserialize)]
struct ExtraTreesData {
    settings: ExtraTreesSettings,
    dimension: usize,
    forests: Vec<Forest>,
}

impl TryFrom<ExtraTreesData> for ExtraTrees {
    type Error = Error;

    fn try_from(data: ExtraTreesData) -> Result<Self> {
        data.settings.validate(data.dimension)?;
        if data.forests.is_empty() {
            return Err(Error::setting("actions", 0, "at least 1 discrete action"));
        }
        if let Some(f) = data.forests.iter().find(|f| f.dimension != data.dimension) {
            return Err(Error::Format(format!(
                "an extra-trees ensemble of dimension {} in an approximator of dimension {}",
                f.dimension, data.dimension
            )));
        }
        Ok(ExtraTrees {
            settings: data.settings,
            dimension: data.dimension,
            forests: data.forests,
        })
    }
}

impl ExtraTrees {
    /// An unfitted approximator (`Q̂ = 0`) for states of dimension `dimension` and `actions`
    /// discrete actions.
    pub fn new(settings: ExtraTreesSettings, dimension: usize, actions: usize) -> Result<Self> {
        settings.validate(dimension)?;
        if actions == 0 {
            return Err(Error::setting("actions", 0, "at least 1 discrete action"));
        }
        let empty = Forest {
            dimension,
            ..Forest::default()
        };
        Ok(ExtraTrees {
            settings,
            dimension,
            forests: vec![empty; actions],
        })
    }

    /// The settings.
    pub fn settings(&self) -> &ExtraTreesSettings {
        &self.settings
    }

    /// State dimension `D`.
    pub fn dimension(&self) -> usize {
        self.dimension
    }

    /// The ensemble of action `j`.
    pub fn forest(&self, action: usize) -> Option<&Forest> {
        self.forests.get(action)
    }

    /// `Q̂(x, u_j)` (0 for an action out of range); allocates nothing.
    pub fn q_value(&self, x: &[f64], action: usize) -> f64 {
        self.forests.get(action).map_or(0.0, |f| f.predict(x))
    }
}

impl QApproximator for ExtraTrees {
    type Scratch = ();

    fn num_actions(&self) -> usize {
        self.forests.len()
    }

    fn q_values(&self, x: &[f64], _scratch: &mut (), out: &mut [f64]) {
        debug_assert_eq!(out.len(), self.forests.len());
        for (q, forest) in out.iter_mut().zip(&self.forests) {
            *q = forest.predict(x);
        }
    }
}

impl QRegressor for ExtraTrees {
    /// Grows new ensembles, one per action on that action's samples; all trees of all actions
    /// are grown in parallel on rayon, bit-identically for any thread count.
    fn fit(&mut self, inputs: &StateActions, targets: &[f64]) -> Result<()> {
        let (dimension, actions) = (self.dimension, self.forests.len());
        if inputs.dimension != dimension {
            return Err(Error::setting(
                "dimension",
                inputs.dimension,
                &format!("the approximator's state dimension, {dimension}"),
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
        if targets.len() != inputs.len() {
            return Err(Error::setting(
                "targets",
                format!("{} values", targets.len()),
                &format!("one target per sample ({})", inputs.len()),
            ));
        }
        if let Some(&u) = inputs.actions.iter().find(|&&u| u >= actions) {
            return Err(Error::setting(
                "actions",
                u,
                &format!("action indices below M = {actions}"),
            ));
        }
        let mut states = vec![Vec::new(); actions];
        let mut values = vec![Vec::new(); actions];
        for (i, (&u, &q)) in inputs.actions.iter().zip(targets).enumerate() {
            states[u].extend_from_slice(inputs.state(i));
            values[u].push(q);
        }
        for (s, v) in states.iter().zip(&values) {
            check_samples(dimension, s, v)?;
        }
        let trees = self.settings.trees;
        // Every action's trees have at most 2 n − 1 nodes for its n samples.
        crate::memory::ensure(
            "trees",
            trees,
            crate::memory::Size::of(trees, 2 * inputs.len().max(1))
                .times(std::mem::size_of::<TreeNode>()),
        )?;
        let grown: Vec<Vec<TreeNode>> = (0..actions.saturating_mul(trees))
            .into_par_iter()
            .map(|job| {
                let (j, t) = (job / trees, job % trees);
                let seed = derive_seed(derive_seed(self.settings.seed, j as u64), t as u64);
                grow_tree(&self.settings, dimension, &states[j], &values[j], seed)
            })
            .collect();
        let mut grown = grown.into_iter();
        let mut forests = Vec::with_capacity(actions);
        for _ in 0..actions {
            forests.push(Forest::assemble(
                dimension,
                grown.by_ref().take(trees).collect(),
            )?);
        }
        self.forests = forests;
        Ok(())
    }
}
