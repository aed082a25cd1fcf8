//! [`TriangularGrid`]: triangular (1-D) and pyramidal (D-dimensional) basis functions on a grid
//! of centres (chapter 7 of the notes), i.e. multilinear interpolation between the centres.

use super::grid::CentreGrid;
use crate::approx::{Features, Interpolating, SparseFeatures};
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// What rebuilds a grid of centres: the centres of each dimension.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct GridParts {
    centres: Vec<Vec<f64>>,
}

impl GridParts {
    /// The centres of every dimension of `grid`.
    fn of(grid: &CentreGrid) -> Self {
        GridParts {
            centres: (0..grid.dimension())
                .map(|d| grid.centres(d).to_vec())
                .collect(),
        }
    }

    /// The grid, validated by [`CentreGrid::new`].
    fn grid(self) -> Result<CentreGrid> {
        CentreGrid::new(self.centres)
    }
}

impl From<TriangularGrid> for GridParts {
    fn from(grid: TriangularGrid) -> Self {
        GridParts::of(&grid.grid)
    }
}

impl TryFrom<GridParts> for TriangularGrid {
    type Error = Error;

    fn try_from(parts: GridParts) -> Result<Self> {
        Ok(TriangularGrid::from_grid(parts.grid()?))
    }
}

/// Pyramidal basis functions on a [`CentreGrid`]: `φ_i(x) = Π_d τ_{d,k_d}(x_d)` for the grid
/// point `i = (k_1, …, k_D)`, where the 1-D triangular function `τ_{d,k}` is 1 at `c_{d,k}`,
/// falls linearly to 0 at the neighbouring centres `c_{d,k−1}`, `c_{d,k+1}` (two neighbours
/// intersect at 0.5, half way) and is 0 beyond them.
///
/// Between centres `c_{d,k} ≤ x_d ≤ c_{d,k+1}`: `τ_{d,k+1}(x_d) = (x_d − c_{d,k}) /
/// (c_{d,k+1} − c_{d,k})` and `τ_{d,k} = 1 − τ_{d,k+1}`. So `φ(x)ᵀθ` is the multilinear
/// interpolation of the values `θ_i` given at the centres: at most `2^D` BFs are nonzero at any
/// point (only the nonzero ones are written), they sum to 1, `φ_i(c_k) = δ_ik`, and every
/// multilinear (in particular every affine) function is reproduced exactly inside the grid.
///
/// - States outside the grid's box `[c_{d,1}, c_{d,n_d}]` are clamped to it (the BFs are
///   constant outward).
/// - A dimension with a single centre has the constant 1-D function 1.
/// - BF index = the grid point's row-major index, the first dimension varying slowest
///   ([`CentreGrid`]).
/// - A NaN state component gives NaN features (never a panic).
///
/// ```
/// use rlcontrol::approx::{Features, SparseFeatures, basis::TriangularGrid};
/// let bfs = TriangularGrid::uniform(&[0.0, 0.0], &[1.0, 2.0], &[2, 3])?;
/// let mut phi = SparseFeatures::default();
/// bfs.eval(&[0.25, 1.5], &mut phi);
/// // BFs (0,1), (0,2), (1,1), (1,2) with weights 0.75·0.5, 0.75·0.5, 0.25·0.5, 0.25·0.5
/// assert_eq!(phi.indices, vec![1, 2, 4, 5]);
/// assert_eq!(phi.values, vec![0.375, 0.375, 0.125, 0.125]);
/// # Ok::<(), rlcontrol::Error>(())
/// ```
/// In files (serde) a grid is its centres, `{"centres": [[...], ...]}`, rebuilt and validated
/// by [`TriangularGrid::new`] when read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(into = "GridParts", try_from = "GridParts")]
pub struct TriangularGrid {
    grid: CentreGrid,
}

impl TriangularGrid {
    /// Pyramidal BFs centred on the grid of the per-dimension centre lists (validated by
    /// [`CentreGrid::new`]: non-empty, finite, strictly increasing).
    pub fn new(centres: Vec<Vec<f64>>) -> Result<Self> {
        Ok(TriangularGrid {
            grid: CentreGrid::new(centres)?,
        })
    }

    /// `counts[d]` equidistant centres per dimension from `low[d]` to `high[d]`
    /// ([`CentreGrid::uniform`]).
    pub fn uniform(low: &[f64], high: &[f64], counts: &[usize]) -> Result<Self> {
        Ok(TriangularGrid {
            grid: CentreGrid::uniform(low, high, counts)?,
        })
    }

    /// Pyramidal BFs on an already validated grid.
    pub fn from_grid(grid: CentreGrid) -> Self {
        TriangularGrid { grid }
    }

    /// The grid of centres.
    pub fn grid(&self) -> &CentreGrid {
        &self.grid
    }

    /// `n_1, …, n_D`.
    pub fn num_centres_per_dimension(&self) -> &[usize] {
        self.grid.num_centres_per_dimension()
    }

    /// The centre of BF `i` (where `φ_i = 1`); panics if `i ≥ N`.
    pub fn centre(&self, i: usize) -> Vec<f64> {
        self.grid.centre(i)
    }

    /// Writes the centre of BF `i` into `out` without allocating; panics if `i ≥ N`.
    pub fn centre_into(&self, i: usize, out: &mut [f64]) {
        self.grid.centre_into(i, out);
    }
}

impl Interpolating for TriangularGrid {
    fn centre_into(&self, i: usize, out: &mut [f64]) {
        self.grid.centre_into(i, out);
    }
}

impl Features for TriangularGrid {
    fn len(&self) -> usize {
        self.grid.len()
    }

    fn dimension(&self) -> usize {
        self.grid.dimension()
    }

    /// Writes the at most `2^D` nonzero `φ_i(x)`, in increasing index order.
    fn eval(&self, x: &[f64], out: &mut SparseFeatures) {
        debug_assert_eq!(x.len(), self.dimension());
        out.clear();
        out.push(0, 1.0);
        for (d, &xd) in x.iter().enumerate().take(self.dimension()) {
            let c = self.grid.centres(d);
            let n = c.len();
            if n == 1 {
                // Constant BF: indices stay `i · 1 + 0`, values `v · 1`.
                continue;
            }
            let xd = xd.clamp(c[0], c[n - 1]);
            let k = c[1..n - 1].partition_point(|&ck| ck <= xd);
            let t = (xd - c[k]) / (c[k + 1] - c[k]);
            let mut entries = [(k, 1.0 - t), (k + 1, t)];
            let m = match (entries[0].1 != 0.0, entries[1].1 != 0.0) {
                (true, true) => 2,
                (true, false) => 1,
                (false, _) => {
                    entries[0] = entries[1];
                    1
                }
            };
            expand(out, n, &entries[..m]);
        }
    }
}

/// Replaces the entries of `out` (row-major over the dimensions so far) by their products with
/// the entries of one more dimension of `n` positions, in place: `(i, v) ↦ (i·n + k, v·w)`.
fn expand(out: &mut SparseFeatures, n: usize, entries: &[(usize, f64)]) {
    let old = out.len();
    let m = entries.len();
    if m == 1 {
        let (k, w) = entries[0];
        for (i, v) in out.indices.iter_mut().zip(out.values.iter_mut()) {
            *i = *i * n + k;
            *v *= w;
        }
        return;
    }
    out.indices.resize(old * m, 0);
    out.values.resize(old * m, 0.0);
    // Backwards, so that entry p is read before positions p·m.. are written.
    for p in (0..old).rev() {
        let (i, v) = (out.indices[p], out.values[p]);
        for (q, &(k, w)) in entries.iter().enumerate().rev() {
            out.indices[p * m + q] = i * n + k;
            out.values[p * m + q] = v * w;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_dimension_is_a_hat_function() {
        let bfs = TriangularGrid::new(vec![vec![0.0, 1.0, 3.0]]).unwrap();
        let mut phi = SparseFeatures::default();
        bfs.eval(&[2.0], &mut phi);
        assert_eq!(phi.indices, vec![1, 2]);
        assert_eq!(phi.values, vec![0.5, 0.5]);
        bfs.eval(&[1.0], &mut phi);
        assert_eq!(
            (phi.indices.clone(), phi.values.clone()),
            (vec![1], vec![1.0])
        );
        bfs.eval(&[-5.0], &mut phi);
        assert_eq!(
            (phi.indices.clone(), phi.values.clone()),
            (vec![0], vec![1.0])
        );
        bfs.eval(&[f64::NAN], &mut phi);
        assert!(phi.values.iter().all(|v| v.is_nan()));
    }

    #[test]
    fn single_centre_dimension_is_constant() {
        let bfs = TriangularGrid::new(vec![vec![0.0, 1.0], vec![5.0]]).unwrap();
        let mut phi = SparseFeatures::default();
        bfs.eval(&[0.25, -100.0], &mut phi);
        assert_eq!(phi.indices, vec![0, 1]);
        assert_eq!(phi.values, vec![0.75, 0.25]);
    }
}
