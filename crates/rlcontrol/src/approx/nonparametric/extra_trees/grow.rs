//! Growing one tree (Geurts, Ernst & Wehenkel 2006, Alg. "Build_an_extra_tree"): `K` random
//! cut-points per node, the best by variance reduction, with scikit-learn's minimum sample
//! counts to split a node and per leaf.

use super::ExtraTreesSettings;
use super::forest::{LEAF, TreeNode};
use crate::random::seeded;
use rand::RngExt;

/// Grows one tree (see the module documentation of `extra_trees` for the rule) with the
/// generator `seeded(seed)`, every leaf holding at least `min_leaf` samples. Nodes in
/// preorder; `right` indices are relative to the tree.
pub(super) fn grow_tree(
    settings: &ExtraTreesSettings,
    min_leaf: usize,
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
    // A node needs n_min samples, and two leaves of min_leaf, to be split.
    let min_split = settings.min_samples_split.max(2 * min_leaf);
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
        if count < min_split || low == high {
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
        // cut-point in [min, max) for each, the best variance reduction among the cuts leaving
        // at least min_leaf samples on each side.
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
            if left < min_leaf || right < min_leaf {
                continue;
            }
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
