//! Growing one tree (Geurts, Ernst & Wehenkel 2006, Alg. "Build_an_extra_tree"): `K` random
//! cut-points per node, the best by variance reduction, with scikit-learn's minimum sample
//! counts to split a node and per leaf.
//!
//! The samples are copied once per tree into columns (one array per input, one for the
//! outputs) that are partitioned in place as the tree grows, so every node reads its samples
//! as contiguous runs: one pass for the outputs' range and sum, one per input for its range,
//! one for the scores of all `K` cut-points together and one to partition. The tests and the
//! partition are branch-free (selects, not jumps: a cut-point sends a sample either way at
//! random). The partition is the same Lomuto pass as before on every column, so each node's
//! samples come in the same order and every sum is the same, bit for bit.
//!
//! Query points (fitted Q-iteration's next states) can be routed down the tree as it grows:
//! each node splits its queries by its test, and a leaf writes its value for its queries —
//! the leaf a walk from the root would reach, without a separate walk.

use super::ExtraTreesSettings;
use super::forest::{LEAF, TreeNode};
use crate::random::seeded;
use rand::RngExt;

/// Query points routed down a tree while it grows: `states` row-major (the tree's input
/// dimension), and `out[k]` receives the value of the leaf holding point `k`.
pub(super) struct Queries<'a> {
    pub(super) states: &'a [f64],
    pub(super) out: &'a mut [f64],
}

/// A node waiting to be grown: its samples `start..end` of the columns, its queries
/// `query_start..query_end` of the query order (in the spare order when `spare`), and the
/// test whose right child it is (`u32::MAX` for a left child or the root).
#[derive(Debug, Clone, Copy)]
struct Pending {
    start: usize,
    end: usize,
    query_start: usize,
    query_end: usize,
    spare: bool,
    parent: u32,
}

/// The buffers of growing a tree, reused from tree to tree on a thread.
#[derive(Debug, Default)]
pub(super) struct Scratch {
    /// Input `a` of the node's samples at `columns[a·n..(a+1)·n]`, partitioned in place.
    columns: Vec<f64>,
    /// The outputs, partitioned with the columns.
    outputs: Vec<f64>,
    /// The query points by node (a permutation of their indices): a node's queries are in
    /// one of the two orders, its children's in the other.
    queries: Vec<u32>,
    spare: Vec<u32>,
    stack: Vec<Pending>,
    /// Every input's range on the node.
    ranges: Vec<(f64, f64)>,
    /// Non-constant inputs of the node: (input, min, max).
    candidates: Vec<(usize, f64, f64)>,
    /// The drawn tests (input, cut-point), in draw order.
    draws: Vec<(usize, f64)>,
    /// The partition's tests, sample by sample (all ones: left).
    goes: Vec<u64>,
}

/// The smaller of `x` and `y` (`y` when they are equal), for values that are not NaN: one
/// `minsd` (`f64::min` also checks for NaN).
#[inline]
fn smaller(x: f64, y: f64) -> f64 {
    if x < y { x } else { y }
}

/// The larger of `x` and `y` (`y` when they are equal), for values that are not NaN.
#[inline]
fn larger(x: f64, y: f64) -> f64 {
    if x > y { x } else { y }
}

/// One pass over a node's samples `start..end`: `(min, max, Σ)` of the outputs (the sum in
/// sample order) and `(min, max)` of every input into `ranges`. `D` inputs at compile time up
/// to four.
fn node_stats(
    columns: &[f64],
    n: usize,
    start: usize,
    end: usize,
    outputs: &[f64],
    ranges: &mut Vec<(f64, f64)>,
) -> (f64, f64, f64) {
    let dimension = columns.len() / n;
    let ys = &outputs[start..end];
    ranges.clear();
    match dimension {
        1 => stats_fixed::<1>(columns, n, start, ys, ranges),
        2 => stats_fixed::<2>(columns, n, start, ys, ranges),
        3 => stats_fixed::<3>(columns, n, start, ys, ranges),
        4 => stats_fixed::<4>(columns, n, start, ys, ranges),
        _ => {
            let (mut lo, mut hi, mut sum) = (f64::INFINITY, f64::NEG_INFINITY, 0.0);
            for &y in ys {
                lo = smaller(y, lo);
                hi = larger(y, hi);
                sum += y;
            }
            for a in 0..dimension {
                let column = &columns[a * n + start..a * n + end];
                ranges.push(
                    column
                        .iter()
                        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &c| {
                            (smaller(c, lo), larger(c, hi))
                        }),
                );
            }
            (lo, hi, sum)
        }
    }
}

/// [`node_stats`] for `D` inputs, all folds in one loop (independent chains).
fn stats_fixed<const D: usize>(
    columns: &[f64],
    n: usize,
    start: usize,
    ys: &[f64],
    ranges: &mut Vec<(f64, f64)>,
) -> (f64, f64, f64) {
    let runs: [&[f64]; D] =
        std::array::from_fn(|a| &columns[a * n + start..a * n + start + ys.len()]);
    let (mut lo, mut hi, mut sum) = (f64::INFINITY, f64::NEG_INFINITY, 0.0);
    let mut input_lo = [f64::INFINITY; D];
    let mut input_hi = [f64::NEG_INFINITY; D];
    for (i, &y) in ys.iter().enumerate() {
        lo = smaller(y, lo);
        hi = larger(y, hi);
        sum += y;
        for a in 0..D {
            let c = runs[a][i];
            input_lo[a] = smaller(c, input_lo[a]);
            input_hi[a] = larger(c, input_hi[a]);
        }
    }
    ranges.extend(input_lo.into_iter().zip(input_hi));
    (lo, hi, sum)
}

/// All ones when `x ≤ c`, zero when `x > c`, for finite `x` and `c`: the sign of `c − x`
/// (`c − x` is `+0` when they are equal, and never rounds to zero when they differ), as
/// integer arithmetic — no comparison the compiler could turn into a branch, which a cut-point
/// would send either way at random.
#[inline]
fn left_mask(x: f64, cut: f64) -> u64 {
    !(((cut - x).to_bits() as i64 >> 63) as u64)
}

/// For `G` tests `x_{a_g} ≤ c_g` on a node's samples (`columns[g]` the tested input's run,
/// `outputs` the run of outputs): the samples sent left and the sum of their centred outputs
/// `Σ (y − ȳ)`, accumulated in sample order (adding `(y − ȳ)·0 = ±0` for a sample sent
/// right, which changes at most the sign of a zero sum; the sum is only squared).
fn scores<const G: usize>(
    columns: [&[f64]; G],
    cuts: [f64; G],
    outputs: &[f64],
    mean: f64,
) -> [(usize, f64); G] {
    let mut left = [0usize; G];
    let mut sum = [0.0f64; G];
    for column in &columns {
        assert_eq!(column.len(), outputs.len());
    }
    for (i, &y) in outputs.iter().enumerate() {
        let centred = y - mean;
        for g in 0..G {
            let difference = cuts[g] - columns[g][i];
            left[g] += (left_mask(columns[g][i], cuts[g]) & 1) as usize;
            // 1 when x ≤ c (c − x is +0 or positive), 0 otherwise, by the sign alone.
            let weight = 0.5 + 0.5 * 1.0f64.copysign(difference);
            sum[g] += centred * weight;
        }
    }
    std::array::from_fn(|g| (left[g], sum[g]))
}

/// Grows one tree (see the module documentation of `extra_trees` for the rule) with the
/// generator `seeded(seed)`, every leaf holding at least `min_leaf` samples, routing
/// `queries` (if any) to their leaves. Nodes in preorder; `right` indices are relative to the
/// tree.
#[allow(clippy::too_many_arguments)]
pub(super) fn grow_tree(
    settings: &ExtraTreesSettings,
    min_leaf: usize,
    dimension: usize,
    states: &[f64],
    targets: &[f64],
    seed: u64,
    scratch: &mut Scratch,
    queries: Option<Queries<'_>>,
) -> Vec<TreeNode> {
    let n = targets.len();
    let mut queries = queries;
    if n == 0 {
        return Vec::new();
    }
    let mut rng = seeded(seed);
    let attributes = settings.attributes_for(dimension);
    // A node needs n_min samples, and two leaves of min_leaf, to be split.
    let min_split = settings.min_samples_split.max(2 * min_leaf);
    let Scratch {
        columns,
        outputs,
        queries: order,
        spare,
        stack,
        ranges,
        candidates,
        draws,
        goes,
    } = scratch;
    columns.clear();
    for a in 0..dimension {
        columns.extend(states.chunks_exact(dimension).map(|x| x[a]));
    }
    outputs.clear();
    outputs.extend_from_slice(targets);
    let query_count = queries.as_ref().map_or(0, |q| q.out.len());
    order.clear();
    order.extend(0..query_count as u32);
    spare.clear();
    spare.resize(query_count, 0);
    let mut nodes: Vec<TreeNode> = Vec::new();
    stack.clear();
    stack.push(Pending {
        start: 0,
        end: n,
        query_start: 0,
        query_end: query_count,
        spare: false,
        parent: u32::MAX,
    });
    while let Some(node) = stack.pop() {
        let Pending {
            start,
            end,
            query_start,
            query_end,
            spare: flipped,
            parent,
        } = node;
        let here = nodes.len() as u32;
        if parent != u32::MAX {
            nodes[parent as usize].right = here;
        }
        let (low, high, sum) = node_stats(columns, n, start, end, outputs, ranges);
        let ys = &outputs[start..end];
        let count = ys.len();
        let mean = sum / count as f64;
        let value = if low == high {
            low
        } else {
            mean.clamp(low, high)
        };
        let leaf = TreeNode {
            attribute: LEAF,
            right: 0,
            value,
        };
        let mut split = None;
        if count >= min_split && low < high {
            candidates.clear();
            for (a, &(lo, hi)) in ranges.iter().enumerate() {
                if hi > lo {
                    candidates.push((a, lo, hi));
                }
            }
            // K of the non-constant inputs without replacement (partial Fisher–Yates), a
            // uniform cut-point in [min, max) for each, the best variance reduction among the
            // cuts leaving at least min_leaf samples on each side.
            draws.clear();
            for c in 0..attributes.min(candidates.len()) {
                let pick = rng.random_range(c..candidates.len());
                candidates.swap(c, pick);
                let (a, lo, hi) = candidates[c];
                let mut cut = lo + rng.random::<f64>() * (hi - lo);
                if cut >= hi {
                    cut = lo;
                }
                draws.push((a, cut));
            }
            split = best_split(columns, n, start, end, ys, mean, draws, min_leaf);
        }
        let Some((a, cut)) = split else {
            nodes.push(leaf);
            if let Some(q) = queries.as_mut() {
                let held = if flipped { &*spare } else { &*order };
                for &k in &held[query_start..query_end] {
                    q.out[k as usize] = value;
                }
            }
            continue;
        };
        let middle = start + partition(columns, outputs, goes, n, start, end, a, cut);
        let query_middle = match queries.as_ref() {
            Some(q) => {
                let (from, to) = if flipped {
                    (&spare[..], &mut order[..])
                } else {
                    (&order[..], &mut spare[..])
                };
                let range = query_start..query_end;
                let (from, to) = (&from[range.clone()], &mut to[range]);
                query_start + split_queries(from, to, q.states, dimension, a, cut)
            }
            None => query_start,
        };
        nodes.push(TreeNode {
            attribute: a as u32,
            right: 0,
            value: cut,
        });
        stack.push(Pending {
            start: middle,
            end,
            query_start: query_middle,
            query_end,
            spare: !flipped,
            parent: here,
        });
        stack.push(Pending {
            start,
            end: middle,
            query_start,
            query_end: query_middle,
            spare: !flipped,
            parent: u32::MAX,
        });
    }
    nodes
}

/// The best of the drawn tests `(a, c)` on the node's samples `start..end` (outputs `ys`,
/// mean `mean`): the largest variance reduction among those leaving at least `min_leaf`
/// samples on each side, the first on ties; `None` if none does.
///
/// With centred outputs `y − ȳ`, `s_r = −s_l` and the reduction of the sum of squares is
/// `s_l²/n_l + s_r²/n_r = s_l² (1/n_l + 1/n_r)`; `n_l, n_r ≥ 1` as `lo ≤ c < hi`.
#[allow(clippy::too_many_arguments)]
fn best_split(
    columns: &[f64],
    n: usize,
    start: usize,
    end: usize,
    ys: &[f64],
    mean: f64,
    draws: &[(usize, f64)],
    min_leaf: usize,
) -> Option<(usize, f64)> {
    let count = ys.len();
    let column = |a: usize| &columns[a * n + start..a * n + end];
    let mut best: Option<(f64, usize, f64)> = None;
    let mut consider = |(left, s_left): (usize, f64), (a, cut): (usize, f64)| {
        let right = count - left;
        if left < min_leaf || right < min_leaf {
            return;
        }
        let score = s_left * s_left * (1.0 / left as f64 + 1.0 / right as f64);
        if best.is_none_or(|(s, _, _)| score > s) {
            best = Some((score, a, cut));
        }
    };
    // The tests in groups of up to four, each group scored in one pass.
    for group in draws.chunks(4) {
        match *group {
            [d0] => {
                let [r0] = scores([column(d0.0)], [d0.1], ys, mean);
                consider(r0, d0);
            }
            [d0, d1] => {
                let [r0, r1] = scores([column(d0.0), column(d1.0)], [d0.1, d1.1], ys, mean);
                consider(r0, d0);
                consider(r1, d1);
            }
            [d0, d1, d2] => {
                let [r0, r1, r2] = scores(
                    [column(d0.0), column(d1.0), column(d2.0)],
                    [d0.1, d1.1, d2.1],
                    ys,
                    mean,
                );
                consider(r0, d0);
                consider(r1, d1);
                consider(r2, d2);
            }
            [d0, d1, d2, d3] => {
                let results = scores(
                    [column(d0.0), column(d1.0), column(d2.0), column(d3.0)],
                    [d0.1, d1.1, d2.1, d3.1],
                    ys,
                    mean,
                );
                for (r, d) in results.into_iter().zip([d0, d1, d2, d3]) {
                    consider(r, d);
                }
            }
            _ => unreachable!("groups of one to four tests"),
        }
    }
    best.map(|(_, a, cut)| (a, cut))
}

/// Partitions the samples `start..end` of every column and of the outputs into `x_a ≤ c`,
/// then `x_a > c` (Lomuto's pass: a sample going left swaps with the first one gone right),
/// with the moves as bit masks, not branches; returns how many went left.
#[allow(clippy::too_many_arguments)]
fn partition(
    columns: &mut [f64],
    outputs: &mut [f64],
    goes: &mut Vec<u64>,
    n: usize,
    start: usize,
    end: usize,
    a: usize,
    cut: f64,
) -> usize {
    let dimension = columns.len() / n;
    // Lomuto's pass never writes a position before it examines it, so the test of step k is
    // that of the sample first at k: the tests are taken first (all ones: left), then the
    // moves replayed on every column.
    goes.clear();
    goes.extend(
        columns[a * n + start..a * n + end]
            .iter()
            .map(|&x| left_mask(x, cut)),
    );
    let mut middle = 0;
    let apply = |run: &mut [f64]| {
        let mut middle = 0;
        for (k, &keep) in goes.iter().enumerate() {
            let (v, m) = (run[k].to_bits(), run[middle].to_bits());
            let moved = (v ^ m) & keep;
            run[middle] = f64::from_bits(m ^ moved);
            run[k] = f64::from_bits(v ^ moved);
            middle += (keep & 1) as usize;
        }
        middle
    };
    for b in 0..dimension {
        middle = apply(&mut columns[b * n + start..b * n + end]);
    }
    apply(&mut outputs[start..end]);
    middle
}

/// Splits a node's queries `from` into `x_a ≤ c`, then `x_a > c` (in any order: each only
/// needs to reach its leaf), written into `to` (as long as `from`); returns how many went
/// left.
fn split_queries(
    from: &[u32],
    to: &mut [u32],
    states: &[f64],
    dimension: usize,
    a: usize,
    cut: f64,
) -> usize {
    let count = from.len();
    let to = &mut to[..count];
    let (mut left, mut right) = (0usize, count);
    // Every query is written at both ends; only the write at the end it belongs to is kept
    // (the other is overwritten later, as the two ends meet exactly when all are placed):
    // `left < right` before each write.
    for &k in from {
        let goes_left = states[k as usize * dimension + a] <= cut;
        to[left] = k;
        to[right - 1] = k;
        left += goes_left as usize;
        right -= !goes_left as usize;
    }
    left
}
