//! [`PolynomialBasis`]: all monomials of total degree at most `p` of the state rescaled to
//! `[−1, 1]^D`.

use super::grid::{MAX_BASIS_FUNCTIONS, check_box};
use crate::approx::{Features, SparseFeatures};
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// What rebuilds a [`PolynomialBasis`].
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct PolynomialParts {
    low: Vec<f64>,
    high: Vec<f64>,
    degree: usize,
}

impl From<PolynomialBasis> for PolynomialParts {
    fn from(b: PolynomialBasis) -> Self {
        PolynomialParts {
            low: b.low,
            high: b.high,
            degree: b.degree,
        }
    }
}

impl TryFrom<PolynomialParts> for PolynomialBasis {
    type Error = Error;

    fn try_from(p: PolynomialParts) -> Result<Self> {
        PolynomialBasis::new(&p.low, &p.high, p.degree)
    }
}

/// Monomials `φ_i(x) = Π_d x̃_d^{e_{i,d}}` for every exponent vector with
/// `Σ_d e_{i,d} ≤ p`, of the input rescaled by the box `[low, high]` to
/// `x̃_d = 2 (x_d − low_d)/(high_d − low_d) − 1 ∈ [−1, 1]` (states outside the box are clamped to
/// it, so every `|φ_i| ≤ 1`).
///
/// - `N = C(D + p, p)` BFs; **dense**: all `N` entries are written (indices `0..N`).
/// - Order: by total degree (the constant 1 is BF 0, then the `D` linear terms `x̃_1, …, x̃_D`),
///   within a degree lexicographically by decreasing exponent of the first dimension, then of the
///   second, … — for `D = 2, p = 2`: `1, x̃_1, x̃_2, x̃_1², x̃_1 x̃_2, x̃_2²`.
///   [`PolynomialBasis::exponents`] gives the exponents of each BF.
/// - A NaN state component gives NaN features (except for the monomials without it).
///
/// ```
/// use rlcontrol::approx::{Features, SparseFeatures, basis::PolynomialBasis};
/// let poly = PolynomialBasis::new(&[0.0, 0.0], &[2.0, 4.0], 2)?;
/// assert_eq!(poly.len(), 6);
/// let mut phi = SparseFeatures::default();
/// poly.eval(&[2.0, 1.0], &mut phi); // x̃ = (1, −0.5)
/// assert_eq!(phi.values, vec![1.0, 1.0, -0.5, 1.0, -0.5, 0.25]);
/// assert_eq!(poly.exponents(4), &[1, 1]);
/// # Ok::<(), rlcontrol::Error>(())
/// ```
///
/// In files (serde) the basis is `{"low": [...], "high": [...], "degree": n}`, rebuilt by
/// [`PolynomialBasis::new`] when read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(into = "PolynomialParts", try_from = "PolynomialParts")]
pub struct PolynomialBasis {
    low: Vec<f64>,
    high: Vec<f64>,
    degree: usize,
    /// `e_{i,d}` at `i · D + d`.
    exponents: Vec<u32>,
    len: usize,
}

impl PolynomialBasis {
    /// All monomials of total degree `≤ degree` over the box `[low, high]`.
    ///
    /// Errors (naming the setting): lengths that differ or are 0, non-finite bounds or
    /// `low_d ≥ high_d`, or more than [`MAX_BASIS_FUNCTIONS`] monomials (or a degree above
    /// `u32::MAX`).
    pub fn new(low: &[f64], high: &[f64], degree: usize) -> Result<Self> {
        check_box(low, high)?;
        let dims = low.len();
        if u32::try_from(degree).is_err() {
            return Err(Error::setting("degree", degree, "a degree below 2^32"));
        }
        // N = C(D + p, p), computed as Π_{k=1..p} (D + k)/k with overflow checks.
        let mut len: u128 = 1;
        for k in 1..=degree as u128 {
            len = len * (dims as u128 + k) / k;
            if len > MAX_BASIS_FUNCTIONS as u128 {
                return Err(Error::TooLarge {
                    what: "polynomial basis".to_string(),
                    detail: format!(
                        "degree {degree} in {dims} dimensions exceeds the limit of \
                         {MAX_BASIS_FUNCTIONS} basis functions"
                    ),
                });
            }
        }
        let len = len as usize;
        let mut exponents = Vec::with_capacity(len * dims);
        let mut current = vec![0u32; dims];
        for total in 0..=degree as u32 {
            push_exponents(&mut exponents, &mut current, 0, total);
        }
        debug_assert_eq!(exponents.len(), len * dims);
        Ok(PolynomialBasis {
            low: low.to_vec(),
            high: high.to_vec(),
            degree,
            exponents,
            len,
        })
    }

    /// The maximal total degree `p`.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// The exponents `(e_{i,1}, …, e_{i,D})` of BF `i`; panics if `i ≥ N`.
    pub fn exponents(&self, i: usize) -> &[u32] {
        let dims = self.low.len();
        &self.exponents[i * dims..(i + 1) * dims]
    }
}

/// Appends every exponent vector of exactly `remaining` total degree over dimensions `d..`,
/// exponents of earlier dimensions fixed in `current`, by decreasing exponent of dimension `d`.
fn push_exponents(out: &mut Vec<u32>, current: &mut [u32], d: usize, remaining: u32) {
    if d + 1 == current.len() {
        current[d] = remaining;
        out.extend_from_slice(current);
        return;
    }
    for e in (0..=remaining).rev() {
        current[d] = e;
        push_exponents(out, current, d + 1, remaining - e);
    }
}

impl Features for PolynomialBasis {
    fn len(&self) -> usize {
        self.len
    }

    fn dimension(&self) -> usize {
        self.low.len()
    }

    /// Writes all `N` monomials, indices `0..N`.
    fn eval(&self, x: &[f64], out: &mut SparseFeatures) {
        let dims = self.dimension();
        debug_assert_eq!(x.len(), dims);
        let len = self.len;
        let powers = self.degree + 1;
        out.clear();
        // values[len..] holds the powers x̃_d^e, at len + d · (p + 1) + e.
        out.values.resize(len + dims * powers, 0.0);
        for (d, &xd) in x.iter().enumerate().take(dims) {
            let scaled = 2.0 * (xd.clamp(self.low[d], self.high[d]) - self.low[d])
                / (self.high[d] - self.low[d])
                - 1.0;
            let base = len + d * powers;
            out.values[base] = 1.0;
            for e in 1..powers {
                out.values[base + e] = out.values[base + e - 1] * scaled;
            }
        }
        for i in 0..len {
            let mut v = 1.0;
            for d in 0..dims {
                v *= out.values[len + d * powers + self.exponents[i * dims + d] as usize];
            }
            out.values[i] = v;
        }
        out.values.truncate(len);
        out.indices.extend(0..len);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_are_binomial() {
        for (dims, degree, n) in [(1, 0, 1), (1, 3, 4), (2, 2, 6), (3, 2, 10), (3, 3, 20)] {
            let poly = PolynomialBasis::new(&vec![0.0; dims], &vec![1.0; dims], degree).unwrap();
            assert_eq!(poly.len(), n);
            for i in 0..n {
                assert!(poly.exponents(i).iter().sum::<u32>() as usize <= degree);
            }
        }
    }
}
