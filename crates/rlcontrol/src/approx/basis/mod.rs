//! State basis functions: triangular (pyramidal) BFs on a grid, normalized Gaussian RBFs on a
//! grid, tile coding, polynomial and Fourier bases.
//!
//! Every type implements [`Features`](crate::approx::Features): `eval(x, out)` clears `out` and
//! writes the nonzero `φ_i(x)` without allocating once `out` has grown (the dense bases use the
//! spare capacity of `out` as scratch). Constructors validate their settings and return
//! [`Result`](crate::Result), naming the offending setting.
//!
//! | basis | `N` | nonzero per state | outside the box |
//! |---|---|---|---|
//! | [`TriangularGrid`] | `Π n_d` | `≤ 2^D`, sum 1 | clamped |
//! | [`RbfGrid`] | `Π n_d` | all `N`, sum 1 | exact (stable normalization) |
//! | [`TileCoding`] | `≈ T Π (n_d + 1)` | exactly `T` | clamped |
//! | [`PolynomialBasis`] | `C(D + p, p)` | all `N` | clamped |
//! | [`FourierBasis`] | `(order + 1)^D` | all `N` | clamped |
//!
//! Grid-based indices are row-major over the per-dimension indices, the first dimension varying
//! slowest ([`CentreGrid`]).

mod fourier;
mod grid;
mod one_hot;
mod polynomial;
mod rbf;
mod tiles;
mod triangular;

pub use fourier::FourierBasis;
pub use grid::{CentreGrid, MAX_BASIS_FUNCTIONS};
pub use one_hot::OneHot;
pub use polynomial::PolynomialBasis;
pub use rbf::RbfGrid;
pub use tiles::{TileCoding, TileOffsets};
pub use triangular::TriangularGrid;
