//! The [`Features`] trait and the sparse feature vector it fills.

/// A sparse vector: nonzero `(index, value)` pairs. Reused across evaluations (cleared, not
/// reallocated), so evaluating features in a loop allocates nothing once it has grown.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SparseFeatures {
    /// Indices of the nonzero entries.
    pub indices: Vec<usize>,
    /// Their values.
    pub values: Vec<f64>,
}

impl SparseFeatures {
    /// Removes every entry, keeping the capacity.
    pub fn clear(&mut self) {
        self.indices.clear();
        self.values.clear();
    }

    /// Appends the entry `(index, value)`.
    pub fn push(&mut self, index: usize, value: f64) {
        self.indices.push(index);
        self.values.push(value);
    }

    /// Number of stored entries.
    pub fn len(&self) -> usize {
        self.indices.len()
    }

    /// Whether no entry is stored.
    pub fn is_empty(&self) -> bool {
        self.indices.is_empty()
    }

    /// `φᵀ θ[offset..]`: the dot product with a block of a parameter vector starting at `offset`.
    pub fn dot(&self, theta: &[f64], offset: usize) -> f64 {
        self.indices
            .iter()
            .zip(&self.values)
            .map(|(&i, &v)| v * theta[offset + i])
            .sum()
    }

    /// The entries as `(index, value)` pairs.
    pub fn iter(&self) -> impl Iterator<Item = (usize, f64)> + '_ {
        self.indices
            .iter()
            .copied()
            .zip(self.values.iter().copied())
    }

    /// The dense vector of length `len`.
    pub fn to_dense(&self, len: usize) -> Vec<f64> {
        let mut dense = vec![0.0; len];
        for (i, v) in self.iter() {
            dense[i] += v;
        }
        dense
    }
}

/// State basis functions `φ(x) ∈ R^N` of a `D`-dimensional state.
pub trait Features: Send + Sync {
    /// Number of basis functions `N`.
    fn len(&self) -> usize;

    /// Whether there are no basis functions.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// State dimension `D`.
    fn dimension(&self) -> usize;

    /// Clears `out` and writes the nonzero entries of `φ(x)` (`x.len() == D`).
    fn eval(&self, x: &[f64], out: &mut SparseFeatures);
}

/// Interpolating basis functions: `φ_k(c_i) = 1` if `k = i` and 0 otherwise at the centres
/// `c_i`, `φ_k ≥ 0` and `Σ_k φ_k(x) = 1` everywhere (pyramidal BFs, one-hot features). Their
/// parameters are values at the centres, which fuzzy Q-iteration relies on.
pub trait Interpolating: Features {
    /// Writes the centre `c_i` of basis function `i` into `out` (`out.len() == D`).
    fn centre_into(&self, i: usize, out: &mut [f64]);
}
