//! [`AnyFeatures`]: every basis behind one type, for code (configuration files, the command
//! line) that picks the basis at run time.

use serde::{Deserialize, Serialize};

use super::basis::{FourierBasis, PolynomialBasis, RbfGrid, TileCoding, TriangularGrid};
use super::{Features, SparseFeatures};
use crate::error::Result;

/// A basis chosen by name, with its settings over a state box.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum BasisSpec {
    /// Pyramidal BFs on a uniform grid of `centres[d]` centres per dimension.
    Triangular {
        /// Centres per dimension.
        centres: Vec<usize>,
    },
    /// Normalized Gaussian RBFs on a uniform grid.
    Rbf {
        /// Centres per dimension.
        centres: Vec<usize>,
        /// Width as a multiple of the grid step.
        #[serde(default = "one")]
        width_factor: f64,
    },
    /// Tile coding.
    Tiles {
        /// Tiles per dimension.
        tiles: Vec<usize>,
        /// Number of tilings.
        tilings: usize,
    },
    /// Polynomial basis of total degree at most `degree`.
    Polynomial {
        /// The degree.
        degree: usize,
    },
    /// Fourier cosine basis of the given order.
    Fourier {
        /// The order.
        order: usize,
    },
}

fn one() -> f64 {
    1.0
}

impl BasisSpec {
    /// Builds the basis over the box `[low, high]`.
    pub fn build(&self, low: &[f64], high: &[f64]) -> Result<AnyFeatures> {
        Ok(match self {
            BasisSpec::Triangular { centres } => {
                AnyFeatures::Triangular(TriangularGrid::uniform(low, high, centres)?)
            }
            BasisSpec::Rbf {
                centres,
                width_factor,
            } => AnyFeatures::Rbf(RbfGrid::uniform(low, high, centres, *width_factor)?),
            BasisSpec::Tiles { tiles, tilings } => {
                AnyFeatures::Tiles(TileCoding::new(low, high, tiles, *tilings)?)
            }
            BasisSpec::Polynomial { degree } => {
                AnyFeatures::Polynomial(PolynomialBasis::new(low, high, *degree)?)
            }
            BasisSpec::Fourier { order } => {
                AnyFeatures::Fourier(FourierBasis::new(low, high, *order)?)
            }
        })
    }
}

/// One of the bases; implements [`Features`] by dispatching to it.
#[derive(Debug, Clone, PartialEq)]
pub enum AnyFeatures {
    /// Pyramidal BFs.
    Triangular(TriangularGrid),
    /// Normalized RBFs.
    Rbf(RbfGrid),
    /// Tile coding.
    Tiles(TileCoding),
    /// Polynomial basis.
    Polynomial(PolynomialBasis),
    /// Fourier basis.
    Fourier(FourierBasis),
}

impl Features for AnyFeatures {
    fn len(&self) -> usize {
        match self {
            AnyFeatures::Triangular(f) => f.len(),
            AnyFeatures::Rbf(f) => f.len(),
            AnyFeatures::Tiles(f) => f.len(),
            AnyFeatures::Polynomial(f) => f.len(),
            AnyFeatures::Fourier(f) => f.len(),
        }
    }

    fn dimension(&self) -> usize {
        match self {
            AnyFeatures::Triangular(f) => f.dimension(),
            AnyFeatures::Rbf(f) => f.dimension(),
            AnyFeatures::Tiles(f) => f.dimension(),
            AnyFeatures::Polynomial(f) => f.dimension(),
            AnyFeatures::Fourier(f) => f.dimension(),
        }
    }

    fn eval(&self, x: &[f64], out: &mut SparseFeatures) {
        match self {
            AnyFeatures::Triangular(f) => f.eval(x, out),
            AnyFeatures::Rbf(f) => f.eval(x, out),
            AnyFeatures::Tiles(f) => f.eval(x, out),
            AnyFeatures::Polynomial(f) => f.eval(x, out),
            AnyFeatures::Fourier(f) => f.eval(x, out),
        }
    }
}
