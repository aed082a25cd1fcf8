//! [`FourierBasis`]: the cosine Fourier basis of Konidaris, Osentoski & Thomas (2011).

use super::grid::{check_box, checked_product};
use crate::approx::{Features, SparseFeatures};
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// What rebuilds a [`FourierBasis`].
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct FourierParts {
    low: Vec<f64>,
    high: Vec<f64>,
    order: usize,
}

impl From<FourierBasis> for FourierParts {
    fn from(b: FourierBasis) -> Self {
        FourierParts {
            low: b.low,
            high: b.high,
            order: b.order,
        }
    }
}

impl TryFrom<FourierParts> for FourierBasis {
    type Error = Error;

    fn try_from(p: FourierParts) -> Result<Self> {
        FourierBasis::new(&p.low, &p.high, p.order)
    }
}

/// `φ_c(x) = cos(π cᵀ x̃)` for every integer coefficient vector `c ∈ {0, …, order}^D`, with the
/// input rescaled by the box `[low, high]` to `x̃_d = (x_d − low_d)/(high_d − low_d) ∈ [0, 1]`
/// (states outside the box are clamped to it) — Konidaris et al. 2011, "Value function
/// approximation in reinforcement learning using the Fourier basis".
///
/// - `N = (order + 1)^D` BFs; **dense**: all `N` entries are written (indices `0..N`).
/// - Index of `c`: row-major over the coefficients, the first dimension varying slowest,
///   `i = ((c_1 (order+1) + c_2) (order+1) + …) + c_D`; BF 0 is `c = 0`, the constant 1.
///   [`FourierBasis::coefficients`] gives `c` of each BF.
/// - A NaN state component gives NaN features (except the constant).
///
/// ```
/// use rlcontrol::approx::{Features, SparseFeatures, basis::FourierBasis};
/// let fourier = FourierBasis::new(&[0.0], &[2.0], 2)?;
/// let mut phi = SparseFeatures::default();
/// fourier.eval(&[1.0], &mut phi); // x̃ = 0.5: cos 0, cos(π/2), cos π
/// assert!((phi.values[0] - 1.0).abs() < 1e-15);
/// assert!(phi.values[1].abs() < 1e-15);
/// assert!((phi.values[2] + 1.0).abs() < 1e-15);
/// # Ok::<(), rlcontrol::Error>(())
/// ```
///
/// In files (serde) the basis is `{"low": [...], "high": [...], "order": n}`, rebuilt by
/// [`FourierBasis::new`] when read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(into = "FourierParts", try_from = "FourierParts")]
pub struct FourierBasis {
    low: Vec<f64>,
    high: Vec<f64>,
    order: usize,
    len: usize,
}

impl FourierBasis {
    /// The Fourier basis of the given order over the box `[low, high]`.
    ///
    /// Errors (naming the setting): lengths that differ or are 0, non-finite bounds or
    /// `low_d ≥ high_d`, or more than
    /// [`MAX_BASIS_FUNCTIONS`](super::MAX_BASIS_FUNCTIONS) BFs.
    pub fn new(low: &[f64], high: &[f64], order: usize) -> Result<Self> {
        check_box(low, high)?;
        let per_dimension = order
            .checked_add(1)
            .ok_or_else(|| Error::setting("order", order, "a smaller order"))?;
        let len = checked_product(&vec![per_dimension; low.len()], "Fourier basis")?;
        Ok(FourierBasis {
            low: low.to_vec(),
            high: high.to_vec(),
            order,
            len,
        })
    }

    /// The largest coefficient `order`.
    pub fn order(&self) -> usize {
        self.order
    }

    /// The coefficient vector `c` of BF `i`; panics if `i ≥ N`.
    pub fn coefficients(&self, i: usize) -> Vec<usize> {
        assert!(i < self.len, "basis function {i} of {}", self.len);
        let n = self.order + 1;
        let mut c = vec![0; self.low.len()];
        let mut rest = i;
        for cd in c.iter_mut().rev() {
            *cd = rest % n;
            rest /= n;
        }
        c
    }
}

impl Features for FourierBasis {
    fn len(&self) -> usize {
        self.len
    }

    fn dimension(&self) -> usize {
        self.low.len()
    }

    /// Writes all `N` values, indices `0..N`.
    fn eval(&self, x: &[f64], out: &mut SparseFeatures) {
        let dims = self.dimension();
        debug_assert_eq!(x.len(), dims);
        let n = self.order + 1;
        out.clear();
        out.values.resize(self.len, 0.0);
        // Tensor "sum" expansion, row-major, in place: after dimension d the first n^{d+1}
        // values hold Σ_{e≤d} c_e x̃_e for every prefix of coefficients.
        out.values[0] = 0.0;
        let mut filled = 1;
        for (d, &xd) in x.iter().enumerate().take(dims) {
            let scaled =
                (xd.clamp(self.low[d], self.high[d]) - self.low[d]) / (self.high[d] - self.low[d]);
            for p in (0..filled).rev() {
                let s = out.values[p];
                for c in (0..n).rev() {
                    out.values[p * n + c] = s + c as f64 * scaled;
                }
            }
            filled *= n;
        }
        out.values[0] = 1.0;
        for v in &mut out.values[1..] {
            *v = (std::f64::consts::PI * *v).cos();
        }
        out.indices.extend(0..self.len);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_dimensional_values() {
        let fourier = FourierBasis::new(&[0.0, 0.0], &[1.0, 1.0], 1).unwrap();
        let mut phi = SparseFeatures::default();
        fourier.eval(&[0.25, 0.5], &mut phi);
        // c = (0,0), (0,1), (1,0), (1,1)
        let expected = [
            1.0,
            (std::f64::consts::PI * 0.5).cos(),
            (std::f64::consts::PI * 0.25).cos(),
            (std::f64::consts::PI * 0.75).cos(),
        ];
        for (v, e) in phi.values.iter().zip(expected) {
            assert!((v - e).abs() < 1e-15);
        }
        assert_eq!(fourier.coefficients(2), vec![1, 0]);
    }
}
