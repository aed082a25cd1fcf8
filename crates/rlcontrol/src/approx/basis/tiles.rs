//! [`TileCoding`]: several offset tilings of a box, one active binary feature per tiling
//! (Sutton & Barto 2018, §9.5.4).

use super::grid::{MAX_BASIS_FUNCTIONS, check_box, checked_product, too_large};
use crate::approx::{Features, SparseFeatures};
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// What rebuilds a [`TileCoding`].
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct TileParts {
    low: Vec<f64>,
    high: Vec<f64>,
    tiles: Vec<usize>,
    tilings: usize,
    offsets: TileOffsets,
    normalize: bool,
}

impl From<TileCoding> for TileParts {
    fn from(t: TileCoding) -> Self {
        TileParts {
            low: t.low,
            high: t.high,
            tiles: t.tiles,
            tilings: t.tilings,
            offsets: t.offsets,
            normalize: t.normalize,
        }
    }
}

impl TryFrom<TileParts> for TileCoding {
    type Error = Error;

    fn try_from(p: TileParts) -> Result<Self> {
        Ok(TileCoding::new(&p.low, &p.high, &p.tiles, p.tilings)?
            .with_offsets(p.offsets)
            .with_normalize(p.normalize))
    }
}

/// How the tilings are displaced from each other, in units of `w_d / T` (`w_d` the tile width of
/// dimension `d`, `T` the number of tilings): tiling `t` is shifted by `(t · a_d mod T) · w_d / T`
/// in dimension `d`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TileOffsets {
    /// `a_d = 1` in every dimension: tiling `t` is shifted by `t/T` of a tile along the diagonal.
    Uniform,
    /// `a_d = 2d − 1`, i.e. the displacement vector `(1, 3, 5, …)`, as Sutton & Barto recommend:
    /// uniform displacements make all tilings line up along the diagonal and produce diagonal
    /// artefacts in the generalization. With `T` a power of 2 (≥ 4D is their advice) every
    /// `a_d` is coprime to `T`, so in every dimension the `T` tilings have distinct offsets.
    #[default]
    Asymmetric,
}

/// `T` tilings of the box `[low, high]`; tiling `t` is a grid of tiles of width
/// `w_d = (high_d − low_d) / n_d`, shifted against the box by `o_{t,d} = (t · a_d mod T) · w_d / T`
/// ([`TileOffsets`], default asymmetric `(1, 3, 5, …)`).
///
/// - `φ(x)` has **exactly `T` nonzero entries**, one per tiling: the tile containing `x`, value
///   1 (or `1/T` with [`TileCoding::with_normalize`], so that `Σ φ = 1`).
/// - Tile coordinate in tiling `t`: `k_{t,d} = ⌊(x_d − low_d)/w_d + o_{t,d}/w_d⌋`. A shifted
///   tiling needs `n_d + 1` tiles to cover the box, an unshifted one (`o_{t,d} = 0`: tiling 0,
///   or `t · a_d` a multiple of `T`) `n_d`, the upper bound `high_d` belonging to the last tile.
///   With `T = 1` tile coding is thus a plain grid of `Π n_d` cells (state aggregation).
/// - Index: tilings one after another (tiling 0 first), within a tiling row-major over the tile
///   coordinates, the first dimension varying slowest.
/// - States outside the box are clamped to it. A NaN state component gives the value NaN.
///
/// ```
/// use rlcontrol::approx::{Features, SparseFeatures, basis::TileCoding};
/// let tiles = TileCoding::new(&[0.0, 0.0], &[1.0, 1.0], &[4, 4], 8)?;
/// let mut phi = SparseFeatures::default();
/// tiles.eval(&[0.3, 0.9], &mut phi);
/// assert_eq!(phi.len(), 8);
/// assert!(phi.indices.iter().all(|&i| i < tiles.len()));
/// # Ok::<(), rlcontrol::Error>(())
/// ```
///
/// In files (serde) a tile coding is what builds it: `low`, `high`, `tiles`, `tilings`,
/// `offsets` and `normalize`, rebuilt by [`TileCoding::new`] when read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(into = "TileParts", try_from = "TileParts")]
pub struct TileCoding {
    low: Vec<f64>,
    high: Vec<f64>,
    tiles: Vec<usize>,
    tilings: usize,
    offsets: TileOffsets,
    normalize: bool,
    /// `w_d`.
    widths: Vec<f64>,
    /// `o_{t,d} / w_d`, `t · D + d`.
    shifts: Vec<f64>,
    /// Tiles of tiling `t` along dimension `d`, `t · D + d`.
    counts: Vec<usize>,
    /// First feature index of each tiling.
    starts: Vec<usize>,
    len: usize,
}

impl TileCoding {
    /// `tilings` tilings of `[low, high]` with `tiles[d]` tiles per dimension, asymmetric
    /// offsets, binary features (value 1).
    ///
    /// Errors (naming the setting): lengths that differ or are 0, non-finite bounds or
    /// `low_d ≥ high_d`, a tile count of 0, no tilings, or more than
    /// [`MAX_BASIS_FUNCTIONS`] features.
    pub fn new(low: &[f64], high: &[f64], tiles: &[usize], tilings: usize) -> Result<Self> {
        check_box(low, high)?;
        if tiles.len() != low.len() {
            return Err(Error::setting(
                "tiles",
                format!("{} values", tiles.len()),
                &format!("one count per dimension, as many as low ({})", low.len()),
            ));
        }
        if let Some(d) = tiles.iter().position(|&n| n == 0) {
            return Err(Error::setting(
                &format!("tiles[{d}]"),
                0,
                "at least one tile per dimension",
            ));
        }
        if tilings == 0 {
            return Err(Error::setting("tilings", 0, "at least one tiling"));
        }
        // The largest possible size, Π (n_d + 1) per tiling, bounds every layout.
        let wide: Vec<usize> = tiles.iter().map(|&n| n.saturating_add(1)).collect();
        checked_product(&wide, "tile coding")?
            .checked_mul(tilings)
            .filter(|&n| n <= MAX_BASIS_FUNCTIONS)
            .ok_or_else(|| too_large("tile coding", &wide))?;
        let widths = (0..low.len())
            .map(|d| (high[d] - low[d]) / tiles[d] as f64)
            .collect();
        let mut coding = TileCoding {
            low: low.to_vec(),
            high: high.to_vec(),
            tiles: tiles.to_vec(),
            tilings,
            offsets: TileOffsets::Asymmetric,
            normalize: false,
            widths,
            shifts: Vec::new(),
            counts: Vec::new(),
            starts: Vec::new(),
            len: 0,
        };
        coding.layout();
        Ok(coding)
    }

    /// The same tilings with other offsets.
    pub fn with_offsets(mut self, offsets: TileOffsets) -> Self {
        self.offsets = offsets;
        self.layout();
        self
    }

    /// Feature value `1/T` instead of 1 when `normalize` (then `Σ_i φ_i(x) = 1`).
    pub fn with_normalize(mut self, normalize: bool) -> Self {
        self.normalize = normalize;
        self
    }

    /// Number of tilings `T`.
    pub fn tilings(&self) -> usize {
        self.tilings
    }

    /// Tiles per dimension `n_d` (of the unshifted tiling).
    pub fn tiles(&self) -> &[usize] {
        &self.tiles
    }

    /// The offsets in use.
    pub fn offsets(&self) -> TileOffsets {
        self.offsets
    }

    /// Whether the feature value is `1/T`.
    pub fn normalize(&self) -> bool {
        self.normalize
    }

    /// Computes shifts, tile counts and tiling starts from the settings.
    fn layout(&mut self) {
        let dims = self.low.len();
        let t_count = self.tilings;
        self.shifts.clear();
        self.counts.clear();
        self.starts.clear();
        let mut start = 0;
        for t in 0..t_count {
            self.starts.push(start);
            let mut size = 1;
            for d in 0..dims {
                let a = match self.offsets {
                    TileOffsets::Uniform => 1,
                    TileOffsets::Asymmetric => 2 * d + 1,
                };
                let units = (t as u128 * a as u128 % t_count as u128) as usize;
                let n = self.tiles[d] + usize::from(units != 0);
                self.shifts.push(units as f64 / t_count as f64);
                self.counts.push(n);
                size *= n;
            }
            start += size;
        }
        self.len = start;
    }
}

impl Features for TileCoding {
    fn len(&self) -> usize {
        self.len
    }

    fn dimension(&self) -> usize {
        self.low.len()
    }

    /// Writes the `T` active tiles, tiling 0 first (increasing indices).
    fn eval(&self, x: &[f64], out: &mut SparseFeatures) {
        let dims = self.dimension();
        debug_assert_eq!(x.len(), dims);
        out.clear();
        let mut value = if self.normalize {
            1.0 / self.tilings as f64
        } else {
            1.0
        };
        if x.iter().any(|v| v.is_nan()) {
            value = f64::NAN;
        }
        for t in 0..self.tilings {
            let mut index = 0;
            for (d, &xd) in x.iter().enumerate().take(dims) {
                let n = self.counts[t * dims + d];
                let u = (xd.clamp(self.low[d], self.high[d]) - self.low[d]) / self.widths[d];
                // `as` saturates (NaN ↦ 0); the cap keeps `high_d` in the last tile.
                let k = ((u + self.shifts[t * dims + d]).floor() as usize).min(n - 1);
                index = index * n + k;
            }
            out.push(self.starts[t] + index, value);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_tiling_is_a_grid() {
        let tiles = TileCoding::new(&[0.0], &[1.0], &[4], 1).unwrap();
        assert_eq!(tiles.len(), 4);
        let mut phi = SparseFeatures::default();
        for (x, k) in [
            (0.0, 0),
            (0.24, 0),
            (0.25, 1),
            (0.99, 3),
            (1.0, 3),
            (7.0, 3),
        ] {
            tiles.eval(&[x], &mut phi);
            assert_eq!(phi.indices, vec![k], "x = {x}");
        }
    }

    #[test]
    fn shifted_tilings_move_the_boundaries() {
        let tiles = TileCoding::new(&[0.0], &[1.0], &[2], 2)
            .unwrap()
            .with_normalize(true);
        // tiling 0: [0, .5), [.5, 1];
        // tiling 1, shifted by half a tile: [0, .25), [.25, .75), [.75, 1]
        assert_eq!(tiles.len(), 5);
        let mut phi = SparseFeatures::default();
        tiles.eval(&[0.3], &mut phi);
        assert_eq!(phi.indices, vec![0, 3]);
        assert_eq!(phi.values, vec![0.5, 0.5]);
        tiles.eval(&[0.8], &mut phi);
        assert_eq!(phi.indices, vec![1, 4]);
    }
}
