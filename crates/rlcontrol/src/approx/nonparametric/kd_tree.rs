//! A k-d tree over points of a run-time dimension, with exact k-nearest-neighbour queries that
//! allocate nothing once their buffers have grown.
//!
//! Build (Friedman, Bentley & Finkel 1977): split each node at the median of the coordinate with
//! the widest spread, until at most [`BUCKET`] points remain or all points of the node coincide.
//! Nodes are a flat array in preorder (the left child of node `i` is `i + 1`); the points are
//! stored in tree order, so each leaf is one contiguous range. A query walks the nearer child
//! first and visits the farther one only if its lower bound `(x_d − s)²` can still beat the
//! current K-th distance. Neighbours are ordered by `(squared distance, id)`, so ties between
//! equidistant points are broken by the caller's index, not by the tree's layout.

/// Largest number of points of a leaf.
pub(crate) const BUCKET: usize = 8;

/// Marks a leaf in [`Node::dimension`].
const LEAF: u32 = u32::MAX;

#[derive(Debug, Clone, Copy, PartialEq)]
struct Node {
    /// Split coordinate, or [`LEAF`].
    dimension: u32,
    /// First point (tree order) of the node.
    start: u32,
    /// One past the last point of the node.
    end: u32,
    /// Index of the right child (the left child is the next node).
    right: u32,
    /// Split value: points of the left child are `≤`, of the right child `≥` it.
    value: f64,
}

/// One neighbour found by [`KdTree::nearest`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Neighbour {
    /// Squared Euclidean distance to the query.
    pub distance2: f64,
    /// The point's index in the input of [`KdTree::new`].
    pub id: u32,
    /// The point's position in tree order.
    pub slot: u32,
}

impl Neighbour {
    fn precedes(&self, other: &Neighbour) -> bool {
        self.distance2
            .total_cmp(&other.distance2)
            .then(self.id.cmp(&other.id))
            .is_lt()
    }
}

/// Buffers of a query: the stack of nodes still to visit.
pub(crate) type QueryStack = Vec<(u32, f64)>;

/// A k-d tree over `n` points of dimension `D`.
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct KdTree {
    dimension: usize,
    /// Coordinates in tree order, row-major.
    points: Vec<f64>,
    /// For each position in tree order, the point's index in the input.
    ids: Vec<u32>,
    nodes: Vec<Node>,
    /// Number of levels (the query stack never holds more entries).
    depth: usize,
}

impl KdTree {
    /// Builds the tree of `points` (row-major, `dimension` values each, all finite; at most
    /// `u32::MAX` points — the caller checks both).
    pub(crate) fn new(dimension: usize, points: &[f64]) -> Self {
        let n = points.len().checked_div(dimension).unwrap_or(0);
        let mut order: Vec<u32> = (0..n as u32).collect();
        let mut nodes = Vec::with_capacity(2 * n.div_ceil(BUCKET) + 1);
        let mut depth = 0;
        let coordinate = |id: u32, d: usize| points[id as usize * dimension + d];
        if n > 0 {
            // (start, end, parent whose right child this is or u32::MAX, level)
            let mut stack: Vec<(usize, usize, u32, usize)> = vec![(0, n, u32::MAX, 1)];
            while let Some((start, end, parent, level)) = stack.pop() {
                depth = depth.max(level);
                let index = nodes.len() as u32;
                if parent != u32::MAX {
                    nodes[parent as usize] = Node {
                        right: index,
                        ..nodes[parent as usize]
                    };
                }
                let mut widest = (0, 0.0);
                if end - start > BUCKET {
                    for d in 0..dimension {
                        let (mut low, mut high) = (f64::INFINITY, f64::NEG_INFINITY);
                        for &id in &order[start..end] {
                            let c = coordinate(id, d);
                            low = low.min(c);
                            high = high.max(c);
                        }
                        if high - low > widest.1 {
                            widest = (d, high - low);
                        }
                    }
                }
                if widest.1 > 0.0 {
                    let d = widest.0;
                    let mid = start + (end - start) / 2;
                    order[start..end].select_nth_unstable_by(mid - start, |&a, &b| {
                        coordinate(a, d)
                            .total_cmp(&coordinate(b, d))
                            .then(a.cmp(&b))
                    });
                    nodes.push(Node {
                        dimension: d as u32,
                        start: start as u32,
                        end: end as u32,
                        right: 0,
                        value: coordinate(order[mid], d),
                    });
                    stack.push((mid, end, index, level + 1));
                    stack.push((start, mid, u32::MAX, level + 1));
                } else {
                    nodes.push(Node {
                        dimension: LEAF,
                        start: start as u32,
                        end: end as u32,
                        right: 0,
                        value: 0.0,
                    });
                }
            }
        }
        let mut sorted = Vec::with_capacity(n * dimension);
        for &id in &order {
            let i = id as usize;
            sorted.extend_from_slice(&points[i * dimension..(i + 1) * dimension]);
        }
        KdTree {
            dimension,
            points: sorted,
            ids: order,
            nodes,
            depth,
        }
    }

    /// Number of points.
    pub(crate) fn len(&self) -> usize {
        self.ids.len()
    }

    /// For each position in tree order, the point's index in the input.
    pub(crate) fn ids(&self) -> &[u32] {
        &self.ids
    }

    /// The point at position `slot` of tree order.
    pub(crate) fn point(&self, slot: u32) -> &[f64] {
        let s = slot as usize * self.dimension;
        &self.points[s..s + self.dimension]
    }

    /// The `k` nearest points to `query` (or all of them if there are fewer), in `out`, sorted
    /// by `(squared distance, id)`. Allocates only when `out` or `stack` must grow.
    pub(crate) fn nearest(
        &self,
        query: &[f64],
        k: usize,
        stack: &mut QueryStack,
        out: &mut Vec<Neighbour>,
    ) {
        out.clear();
        stack.clear();
        if k == 0 || self.nodes.is_empty() {
            return;
        }
        // The stack holds at most one entry per level; reserving both up front means a query
        // allocates only the first time a buffer meets a bigger tree or K.
        out.reserve(k.min(self.len()));
        if k >= self.len() {
            // Every point is a neighbour: one sort instead of an insertion per point (which is
            // quadratic in the number of points).
            out.extend((0..self.len() as u32).map(|slot| {
                Neighbour {
                    distance2: self
                        .point(slot)
                        .iter()
                        .zip(query)
                        .map(|(p, q)| (p - q) * (p - q))
                        .sum::<f64>(),
                    id: self.ids[slot as usize],
                    slot,
                }
            }));
            out.sort_unstable_by(|a, b| a.distance2.total_cmp(&b.distance2).then(a.id.cmp(&b.id)));
            return;
        }
        stack.reserve(self.depth);
        stack.push((0, 0.0));
        while let Some((mut node, bound)) = stack.pop() {
            if out.len() == k && bound > out[k - 1].distance2 {
                continue;
            }
            loop {
                let n = self.nodes[node as usize];
                if n.dimension == LEAF {
                    for slot in n.start..n.end {
                        let distance2 = self
                            .point(slot)
                            .iter()
                            .zip(query)
                            .map(|(p, q)| (p - q) * (p - q))
                            .sum::<f64>();
                        let candidate = Neighbour {
                            distance2,
                            id: self.ids[slot as usize],
                            slot,
                        };
                        insert(out, k, candidate);
                    }
                    break;
                }
                let difference = query.get(n.dimension as usize).copied().unwrap_or(0.0) - n.value;
                let (near, far) = if difference < 0.0 {
                    (node + 1, n.right)
                } else {
                    (n.right, node + 1)
                };
                let far_bound = bound.max(difference * difference);
                if out.len() < k || far_bound <= out[k - 1].distance2 {
                    stack.push((far, far_bound));
                }
                node = near;
            }
        }
    }
}

/// Inserts `candidate` into the sorted list `out` of at most `k` best neighbours.
fn insert(out: &mut Vec<Neighbour>, k: usize, candidate: Neighbour) {
    if out.len() == k {
        if !candidate.precedes(&out[k - 1]) {
            return;
        }
        out.pop();
    }
    let mut i = out.len();
    while i > 0 && candidate.precedes(&out[i - 1]) {
        i -= 1;
    }
    out.insert(i, candidate);
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;

    fn brute_force(points: &[f64], dimension: usize, query: &[f64], k: usize) -> Vec<(f64, u32)> {
        let mut all: Vec<(f64, u32)> = points
            .chunks(dimension)
            .enumerate()
            .map(|(i, p)| {
                let d = p
                    .iter()
                    .zip(query)
                    .map(|(a, b)| (a - b) * (a - b))
                    .sum::<f64>();
                (d, i as u32)
            })
            .collect();
        all.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        all.truncate(k);
        all
    }

    #[test]
    fn nearest_agrees_with_brute_force() {
        let mut rng = crate::random::seeded(3);
        for dimension in 1..=4 {
            for n in [0, 1, 7, 8, 9, 100, 1000] {
                // Coarse values so that ties and duplicates occur.
                let points: Vec<f64> = (0..n * dimension)
                    .map(|_| (rng.random::<f64>() * 10.0).floor())
                    .collect();
                let tree = KdTree::new(dimension, &points);
                assert_eq!(tree.len(), n);
                let (mut stack, mut out) = (Vec::new(), Vec::new());
                for _ in 0..50 {
                    let query: Vec<f64> = (0..dimension)
                        .map(|_| rng.random::<f64>() * 12.0 - 1.0)
                        .collect();
                    for k in [1, 3, 5, 20, 2000] {
                        tree.nearest(&query, k, &mut stack, &mut out);
                        let found: Vec<(f64, u32)> =
                            out.iter().map(|nb| (nb.distance2, nb.id)).collect();
                        assert_eq!(found, brute_force(&points, dimension, &query, k));
                        for nb in &out {
                            let i = nb.id as usize;
                            assert_eq!(
                                tree.point(nb.slot),
                                &points[i * dimension..(i + 1) * dimension]
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn identical_points_make_one_leaf() {
        let points = vec![1.0; 2 * 50];
        let tree = KdTree::new(2, &points);
        assert_eq!(tree.nodes.len(), 1);
        let (mut stack, mut out) = (Vec::new(), Vec::new());
        tree.nearest(&[0.0, 0.0], 5, &mut stack, &mut out);
        assert_eq!(
            out.iter().map(|nb| nb.id).collect::<Vec<_>>(),
            [0, 1, 2, 3, 4]
        );
    }
}
