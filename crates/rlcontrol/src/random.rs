//! Seeded random numbers.
//!
//! Every stochastic routine of the library takes an explicit [`Rng`], a *named* generator
//! (PCG-64, `rand_pcg::Pcg64`) so that a seed gives the same numbers on every machine and with
//! every version of the library that keeps this type. Independent runs get their seeds from one
//! master seed with [`derive_seed`], so results do not depend on how runs are spread over threads.

use rand::SeedableRng;

/// The generator used throughout the library: PCG-64 (`Lcg128Xsl64`).
pub type Rng = rand_pcg::Pcg64;

/// A generator seeded with `seed`.
///
/// ```
/// use rand::RngExt;
/// let mut a = rlcontrol::random::seeded(7);
/// let mut b = rlcontrol::random::seeded(7);
/// assert_eq!(a.random::<u64>(), b.random::<u64>());
/// ```
pub fn seeded(seed: u64) -> Rng {
    Rng::seed_from_u64(seed)
}

/// The seed of stream `index` derived from `master` (SplitMix64 finalizer of both).
///
/// Distinct indices give well-separated seeds; the mapping is fixed, so run `i` of an experiment
/// always gets the same seed whatever the thread count.
///
/// ```
/// use rlcontrol::random::derive_seed;
/// assert_ne!(derive_seed(1, 0), derive_seed(1, 1));
/// assert_eq!(derive_seed(1, 5), derive_seed(1, 5));
/// ```
pub fn derive_seed(master: u64, index: u64) -> u64 {
    let mut z = master ^ index.wrapping_add(1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}
