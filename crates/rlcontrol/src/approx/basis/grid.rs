//! [`CentreGrid`]: the rectangular grid of centres shared by the triangular (pyramidal) and the
//! normalized Gaussian RBF bases, and the helpers that validate boxes and sizes.

use crate::error::{Error, Result};

/// Largest number of basis functions a basis may have (`2^26`): a bigger request is refused with
/// [`Error::TooLarge`] instead of exhausting memory.
pub const MAX_BASIS_FUNCTIONS: usize = 1 << 26;

/// A rectangular grid of centres: per dimension `d` strictly increasing finite centres
/// `c_{d,1} < … < c_{d,n_d}`, and every combination of them, `N = n_1 · … · n_D` points.
///
/// The grid point with per-dimension indices `(k_1, …, k_D)` (0-based) has the index
/// `i = ((k_1 · n_2 + k_2) · n_3 + …) · n_D + k_D`: row-major, **the first dimension varies
/// slowest** and the last fastest. Basis functions built on the grid
/// ([`TriangularGrid`](super::TriangularGrid), [`RbfGrid`](super::RbfGrid)) use the same
/// index.
///
/// ```
/// use rlcontrol::approx::basis::CentreGrid;
/// let grid = CentreGrid::new(vec![vec![0.0, 1.0], vec![-1.0, 0.0, 2.0]])?;
/// assert_eq!(grid.len(), 6);
/// assert_eq!(grid.num_centres_per_dimension(), &[2, 3]);
/// assert_eq!(grid.centre(4), vec![1.0, 0.0]); // (k_1, k_2) = (1, 1)
/// # Ok::<(), rlcontrol::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct CentreGrid {
    centres: Vec<Vec<f64>>,
    counts: Vec<usize>,
    len: usize,
}

impl CentreGrid {
    /// The grid of the given per-dimension centre lists.
    ///
    /// Errors (naming the setting `centres` or `centres[d]`): no dimension, a dimension without
    /// centres, a non-finite centre, centres that are not strictly increasing, or more than
    /// [`MAX_BASIS_FUNCTIONS`] grid points.
    pub fn new(centres: Vec<Vec<f64>>) -> Result<Self> {
        if centres.is_empty() {
            return Err(Error::setting(
                "centres",
                "[]",
                "at least one dimension of centres",
            ));
        }
        let mut counts = Vec::with_capacity(centres.len());
        for (d, c) in centres.iter().enumerate() {
            let name = format!("centres[{d}]");
            if c.is_empty() {
                return Err(Error::setting(&name, "[]", "at least one centre"));
            }
            if let Some(k) = c.iter().position(|v| !v.is_finite()) {
                return Err(Error::setting(
                    &name,
                    format!("{} at position {k}", c[k]),
                    "finite centres",
                ));
            }
            if let Some(k) = c.windows(2).position(|w| w[0] >= w[1]) {
                return Err(Error::setting(
                    &name,
                    format!("{} then {} at positions {k}, {}", c[k], c[k + 1], k + 1),
                    "strictly increasing centres",
                ));
            }
            counts.push(c.len());
        }
        let len = checked_product(&counts, "grid of centres")?;
        Ok(CentreGrid {
            centres,
            counts,
            len,
        })
    }

    /// `counts[d]` equidistant centres per dimension from `low[d]` to `high[d]` (both included):
    /// `c_{d,k} = low_d + k (high_d − low_d)/(n_d − 1)`; a dimension with one centre puts it at
    /// the midpoint `(low_d + high_d)/2`.
    ///
    /// Errors: lengths that differ or are 0, non-finite bounds, `low_d ≥ high_d` (allowed equal
    /// only with one centre), a count of 0, or a grid too large.
    pub fn uniform(low: &[f64], high: &[f64], counts: &[usize]) -> Result<Self> {
        check_lengths(low, high, Some(counts))?;
        let mut centres = Vec::with_capacity(low.len());
        for d in 0..low.len() {
            let (a, b, n) = (low[d], high[d], counts[d]);
            if !a.is_finite() {
                return Err(Error::setting(&format!("low[{d}]"), a, "a finite bound"));
            }
            if !b.is_finite() {
                return Err(Error::setting(&format!("high[{d}]"), b, "a finite bound"));
            }
            if n == 0 {
                return Err(Error::setting(
                    &format!("counts[{d}]"),
                    0,
                    "at least one centre per dimension",
                ));
            }
            if a > b || (a == b && n > 1) {
                return Err(Error::setting(
                    &format!("high[{d}]"),
                    b,
                    &format!("a bound above low[{d}] = {a}"),
                ));
            }
            let c = if n == 1 {
                vec![0.5 * (a + b)]
            } else {
                let step = (b - a) / (n - 1) as f64;
                let mut c: Vec<f64> = (0..n).map(|k| a + step * k as f64).collect();
                c[n - 1] = b;
                c
            };
            centres.push(c);
        }
        CentreGrid::new(centres)
    }

    /// Number of grid points `N = n_1 · … · n_D`.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Always `false`: a valid grid has at least one point.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// State dimension `D`.
    pub fn dimension(&self) -> usize {
        self.counts.len()
    }

    /// `n_1, …, n_D`: the number of centres of every dimension.
    pub fn num_centres_per_dimension(&self) -> &[usize] {
        &self.counts
    }

    /// The centres `c_{d,1} < … < c_{d,n_d}` of dimension `d` (panics if `d ≥ D`).
    pub fn centres(&self, d: usize) -> &[f64] {
        &self.centres[d]
    }

    /// Writes the per-dimension indices `(k_1, …, k_D)` of grid point `i` into `out`
    /// (row-major, the first dimension slowest; panics if `i ≥ N` or `out.len() != D`).
    pub fn unravel_into(&self, i: usize, out: &mut [usize]) {
        assert!(i < self.len, "grid point {i} of a grid of {}", self.len);
        assert_eq!(out.len(), self.dimension());
        let mut rest = i;
        for d in (0..self.counts.len()).rev() {
            out[d] = rest % self.counts[d];
            rest /= self.counts[d];
        }
    }

    /// The index `i = ((k_1 · n_2 + k_2) · …) · n_D + k_D` of the grid point with per-dimension
    /// indices `k` (panics if `k.len() != D` or some `k_d ≥ n_d`).
    pub fn index(&self, k: &[usize]) -> usize {
        assert_eq!(k.len(), self.dimension());
        k.iter().zip(&self.counts).fold(0, |i, (&k, &n)| {
            assert!(k < n, "index {k} of a dimension with {n} centres");
            i * n + k
        })
    }

    /// Writes the centre `c_i` of grid point `i` into `out` (no allocation; panics if `i ≥ N`
    /// or `out.len() != D`).
    pub fn centre_into(&self, i: usize, out: &mut [f64]) {
        assert!(i < self.len, "grid point {i} of a grid of {}", self.len);
        assert_eq!(out.len(), self.dimension());
        let mut rest = i;
        for d in (0..self.counts.len()).rev() {
            out[d] = self.centres[d][rest % self.counts[d]];
            rest /= self.counts[d];
        }
    }

    /// The centre `c_i` of grid point `i` (panics if `i ≥ N`).
    pub fn centre(&self, i: usize) -> Vec<f64> {
        let mut c = vec![0.0; self.dimension()];
        self.centre_into(i, &mut c);
        c
    }
}

/// `Π counts`, or [`Error::TooLarge`] beyond [`MAX_BASIS_FUNCTIONS`].
pub(crate) fn checked_product(counts: &[usize], what: &str) -> Result<usize> {
    let mut len = 1usize;
    for &n in counts {
        len = len
            .checked_mul(n)
            .filter(|&l| l <= MAX_BASIS_FUNCTIONS)
            .ok_or_else(|| too_large(what, counts))?;
    }
    Ok(len)
}

/// [`Error::TooLarge`] for a basis of the given per-dimension sizes.
pub(crate) fn too_large(what: &str, counts: &[usize]) -> Error {
    Error::TooLarge {
        what: what.to_string(),
        detail: format!(
            "{counts:?} per dimension exceed the limit of {MAX_BASIS_FUNCTIONS} basis functions"
        ),
    }
}

/// Checks that `low`, `high` (and `counts`) have one equal, nonzero length.
pub(crate) fn check_lengths(low: &[f64], high: &[f64], counts: Option<&[usize]>) -> Result<()> {
    if low.is_empty() {
        return Err(Error::setting("low", "[]", "at least one dimension"));
    }
    if high.len() != low.len() {
        return Err(Error::setting(
            "high",
            format!("{} values", high.len()),
            &format!("one bound per dimension, as many as low ({})", low.len()),
        ));
    }
    if let Some(counts) = counts {
        if counts.len() != low.len() {
            return Err(Error::setting(
                "counts",
                format!("{} values", counts.len()),
                &format!("one count per dimension, as many as low ({})", low.len()),
            ));
        }
    }
    Ok(())
}

/// Validates a box `[low, high]` with `low_d < high_d` finite in every dimension (for bases that
/// rescale the state by it).
pub(crate) fn check_box(low: &[f64], high: &[f64]) -> Result<()> {
    check_lengths(low, high, None)?;
    for d in 0..low.len() {
        if !low[d].is_finite() {
            return Err(Error::setting(
                &format!("low[{d}]"),
                low[d],
                "a finite bound",
            ));
        }
        if !(high[d].is_finite() && high[d] > low[d]) {
            return Err(Error::setting(
                &format!("high[{d}]"),
                high[d],
                &format!("a finite bound above low[{d}] = {}", low[d]),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn index_and_unravel_are_inverse_row_major() {
        let grid = CentreGrid::new(vec![vec![0.0, 1.0, 2.0], vec![0.0, 1.0]]).unwrap();
        let mut k = [0; 2];
        for i in 0..grid.len() {
            grid.unravel_into(i, &mut k);
            assert_eq!(grid.index(&k), i);
            assert_eq!(i, k[0] * 2 + k[1]);
            assert_eq!(grid.centre(i), vec![k[0] as f64, k[1] as f64]);
        }
    }

    #[test]
    fn uniform_hits_both_bounds_and_the_midpoint_for_one_centre() {
        let grid = CentreGrid::uniform(&[-2.0, 0.0], &[2.0, 4.0], &[6, 1]).unwrap();
        assert_eq!(grid.centres(0)[0], -2.0);
        assert_eq!(grid.centres(0)[5], 2.0);
        assert_eq!(grid.centres(1), &[2.0]);
    }

    #[test]
    fn huge_grids_are_refused() {
        let err = CentreGrid::uniform(&[0.0; 4], &[1.0; 4], &[1000; 4]).unwrap_err();
        assert!(matches!(err, Error::TooLarge { .. }), "{err}");
    }
}
