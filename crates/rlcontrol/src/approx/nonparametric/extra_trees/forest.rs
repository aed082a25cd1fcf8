//! The fitted ensemble: all trees as one flat node array in preorder, prediction point by point
//! or tree-major over a batch of points, and the checks of an ensemble read from a file.

use super::ExtraTreesSettings;
use super::grow::{Scratch, grow_tree};
use crate::error::{Error, Result};
use crate::random::derive_seed;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Marks a leaf in [`TreeNode::attribute`].
pub(super) const LEAF: u32 = u32::MAX;

/// Traversals interleaved by prediction: `LANES` independent root-to-leaf walks advance one
/// node each per round, so their dependent loads overlap instead of waiting for each other.
const LANES: usize = 16;

/// Points per chunk of [`Forest::predict_batch`]: each tree runs over a whole chunk before the
/// next, so its nodes stay in cache; the chunk's accumulators live on the stack.
pub(super) const CHUNK: usize = 256;

/// A node of a tree: a test `x_a ≤ c` (left child next, right child at `right`) or a leaf.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(super) struct TreeNode {
    /// Tested input `a`, or [`LEAF`].
    pub(super) attribute: u32,
    /// Index of the right child (`x_a > c`) in the ensemble's node array.
    pub(super) right: u32,
    /// Cut-point `c`, or the leaf's prediction.
    pub(super) value: f64,
}

/// A fitted ensemble of extremely randomized trees over inputs of dimension `D`: prediction
/// `ĝ(x) = (1/M) Σ_t ĝ_t(x)`, each `ĝ_t` the mean output of the leaf of tree `t` holding `x`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(try_from = "ForestData")]
pub struct Forest {
    pub(super) dimension: usize,
    /// All trees' nodes, tree after tree, each in preorder.
    nodes: Vec<TreeNode>,
    /// Index of each tree's root in `nodes`.
    roots: Vec<u32>,
}

impl Forest {
    /// An ensemble without trees (`ĝ = 0`) over inputs of dimension `dimension`.
    pub(super) fn empty(dimension: usize) -> Forest {
        Forest {
            dimension,
            ..Forest::default()
        }
    }

    /// Grows an ensemble on `states` (row-major, `dimension` values each) and `targets`, with
    /// at least one sample per leaf. Tree `t` uses the generator
    /// `seeded(derive_seed(settings.seed, t))`.
    pub fn grow(
        settings: &ExtraTreesSettings,
        dimension: usize,
        states: &[f64],
        targets: &[f64],
    ) -> Result<Forest> {
        Forest::grow_with_leaf(settings, 1, dimension, states, targets)
    }

    /// [`Forest::grow`] with at least `min_samples_leaf` samples in every leaf: a cut-point
    /// leaving fewer on one side is discarded (it still counts among the `K` draws), and a node
    /// without a valid cut-point, or with fewer than `2 min_samples_leaf` samples, is a leaf
    /// (scikit-learn's rule). `min_samples_leaf = 1` is [`Forest::grow`].
    pub fn grow_with_leaf(
        settings: &ExtraTreesSettings,
        min_samples_leaf: usize,
        dimension: usize,
        states: &[f64],
        targets: &[f64],
    ) -> Result<Forest> {
        settings.validate(dimension)?;
        super::validate_leaf(min_samples_leaf)?;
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
            .map_init(Scratch::default, |scratch, t| {
                grow_tree(
                    settings,
                    min_samples_leaf,
                    dimension,
                    states,
                    targets,
                    derive_seed(settings.seed, t as u64),
                    scratch,
                    None,
                )
            })
            .collect();
        Forest::assemble(dimension, trees)
    }

    /// Concatenates trees into one node array.
    pub(super) fn assemble(dimension: usize, trees: Vec<Vec<TreeNode>>) -> Result<Forest> {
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

    /// The nodes of all trees, tree after tree, each in preorder.
    #[cfg(test)]
    pub(super) fn nodes(&self) -> &[TreeNode] {
        &self.nodes
    }

    /// Index of each tree's root in [`Forest::nodes`].
    #[cfg(test)]
    pub(super) fn roots(&self) -> &[u32] {
        &self.roots
    }

    /// Total number of leaves of all trees.
    pub fn num_leaves(&self) -> usize {
        self.nodes.iter().filter(|n| n.attribute == LEAF).count()
    }

    /// The value of the leaf of the tree rooted at `root` that holds `x`.
    #[inline]
    fn leaf_value(&self, root: u32, x: &[f64]) -> f64 {
        let mut index = root as usize;
        loop {
            let node = self.nodes[index];
            if node.attribute == LEAF {
                return node.value;
            }
            let coordinate = x.get(node.attribute as usize).copied().unwrap_or(0.0);
            index = if coordinate <= node.value {
                index + 1
            } else {
                node.right as usize
            };
        }
    }

    /// The leaf values of `G ≤ LANES` walks, walk `k` from node `start[k]` with the point
    /// `points[k]`, advanced in lockstep (a walk at its leaf stays there).
    #[inline]
    fn leaf_values<const G: usize>(&self, start: [u32; G], points: [&[f64]; G]) -> [f64; G] {
        let mut index = start.map(|i| i as usize);
        loop {
            let mut moving = false;
            for k in 0..G {
                let node = self.nodes[index[k]];
                if node.attribute != LEAF {
                    moving = true;
                    let coordinate = points[k]
                        .get(node.attribute as usize)
                        .copied()
                        .unwrap_or(0.0);
                    index[k] = if coordinate <= node.value {
                        index[k] + 1
                    } else {
                        node.right as usize
                    };
                }
            }
            if !moving {
                return index.map(|i| self.nodes[i].value);
            }
        }
    }

    /// `ĝ(x) = (1/M) Σ_t ĝ_t(x)`, 0 without trees. Allocates nothing. The average is clamped to
    /// the range of the trees' values, so rounding never takes it outside `[min, max]` of the
    /// targets. The trees are walked 16 at a time, interleaved; their values are summed
    /// in tree order.
    pub fn predict(&self, x: &[f64]) -> f64 {
        debug_assert_eq!(x.len(), self.dimension);
        if self.roots.is_empty() {
            return 0.0;
        }
        let (mut sum, mut low, mut high) = (0.0, f64::INFINITY, f64::NEG_INFINITY);
        let mut add = |value: f64| {
            sum += value;
            low = low.min(value);
            high = high.max(value);
        };
        let mut groups = self.roots.chunks_exact(LANES);
        for group in groups.by_ref() {
            let start: [u32; LANES] = group.try_into().expect("LANES roots");
            self.leaf_values(start, [x; LANES])
                .into_iter()
                .for_each(&mut add);
        }
        for &root in groups.remainder() {
            add(self.leaf_value(root, x));
        }
        (sum / self.roots.len() as f64).clamp(low, high)
    }

    /// [`Forest::predict`] at every point of `states` (row-major, `D` values each) into `out`
    /// (one value per point), bit-identical to it: tree-major over chunks of points (each tree
    /// over the whole chunk, every point's sum accumulated in tree order), the chunks in
    /// parallel on rayon's current pool. Allocates nothing per point.
    ///
    /// # Panics
    ///
    /// If `states.len() != out.len() · D`.
    pub fn predict_batch(&self, states: &[f64], out: &mut [f64]) {
        let dimension = self.dimension;
        assert_eq!(
            states.len(),
            out.len() * dimension,
            "predict_batch: {} values for {} points of dimension {dimension}",
            states.len(),
            out.len()
        );
        out.par_chunks_mut(CHUNK)
            .enumerate()
            .for_each(|(c, chunk)| {
                let start = c * CHUNK * dimension;
                let points = &states[start..start + chunk.len() * dimension];
                self.predict_chunk(points, chunk);
            });
    }

    /// [`Forest::predict`] at the (at most [`CHUNK`]) points of `states` into `out`, tree-major.
    pub(super) fn predict_chunk(&self, states: &[f64], out: &mut [f64]) {
        let (n, dimension) = (out.len(), self.dimension);
        debug_assert!(n <= CHUNK);
        if self.roots.is_empty() {
            out.fill(0.0);
            return;
        }
        let mut sum = [0.0f64; CHUNK];
        let mut low = [f64::INFINITY; CHUNK];
        let mut high = [f64::NEG_INFINITY; CHUNK];
        let point = |p: usize| &states[p * dimension..(p + 1) * dimension];
        for &root in &self.roots {
            let mut add = |p: usize, value: f64| {
                sum[p] += value;
                low[p] = low[p].min(value);
                high[p] = high[p].max(value);
            };
            let whole = n - n % LANES;
            for first in (0..whole).step_by(LANES) {
                let points: [&[f64]; LANES] = std::array::from_fn(|k| point(first + k));
                let values = self.leaf_values([root; LANES], points);
                for (k, value) in values.into_iter().enumerate() {
                    add(first + k, value);
                }
            }
            for p in whole..n {
                add(p, self.leaf_value(root, point(p)));
            }
        }
        let trees = self.roots.len() as f64;
        for p in 0..n {
            out[p] = (sum[p] / trees).clamp(low[p], high[p]);
        }
    }
}

/// Checks a scalar-regression sample: shapes, finiteness, size.
pub(super) fn check_samples(dimension: usize, states: &[f64], targets: &[f64]) -> Result<()> {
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
