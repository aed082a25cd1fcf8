//! Where a number of the literature falls in the toolbox's distribution of seeded
//! replications of the same experiment ([`Distribution`]), and the replications themselves
//! ([`replicate`]: in parallel on rayon, each from its own seed, so the result is the same bit
//! for bit for any number of threads).
//!
//! The verdict rule: the literature's value `v` is *typical* when neither tail beyond it is a
//! 2.5% tail, `P(X ≤ v) ≥ 2.5%` and `P(X ≥ v) ≥ 2.5%` over the replications — for a
//! continuous figure, `v` inside the central 95% band of the distribution. Ties count on both
//! sides, so a discrete figure (a trial count) equal to a common value is typical. The
//! percentile printed is the mid-rank one, `100 (P(X < v) + P(X = v) / 2)`.

use rayon::prelude::*;
use serde::Serialize;

use crate::error::Result;
use crate::numeric::compact as number;
use crate::random::derive_seed;

/// The smallest tail a typical value leaves on either side.
pub const TAIL: f64 = 0.025;

/// The toolbox's distribution of a figure over seeded replications, and the literature's
/// value located in it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Distribution {
    /// How many replications.
    pub replications: usize,
    /// The master seed (replication `i` runs from `derive_seed(seed, i)`).
    pub seed: u64,
    /// The literature's value.
    pub literature: f64,
    /// Its mid-rank percentile, `100 (P(X < v) + P(X = v) / 2)`.
    pub percentile: f64,
    /// `P(X ≤ v)`.
    pub at_most: f64,
    /// `P(X ≥ v)`.
    pub at_least: f64,
    /// The 2.5% quantile.
    pub low: f64,
    /// The median.
    pub median: f64,
    /// The 97.5% quantile.
    pub high: f64,
}

impl Distribution {
    /// The distribution of `values` (one per replication, from master seed `seed`) with
    /// `literature` located in it. NaN values are not expected (map a missing outcome to a
    /// number first, and say so).
    pub fn of(values: &[f64], seed: u64, literature: f64) -> Self {
        let mut sorted = values.to_vec();
        sorted.sort_by(f64::total_cmp);
        let n = sorted.len().max(1) as f64;
        let below = sorted.iter().filter(|&&x| x < literature).count() as f64;
        let equal = sorted.iter().filter(|&&x| x == literature).count() as f64;
        let quantile = |p: f64| -> f64 {
            if sorted.is_empty() {
                return f64::NAN;
            }
            let k = ((p * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
            sorted[k - 1]
        };
        Distribution {
            replications: values.len(),
            seed,
            literature,
            percentile: 100.0 * (below + equal / 2.0) / n,
            at_most: (below + equal) / n,
            at_least: (n - below) / n,
            low: quantile(TAIL),
            median: quantile(0.5),
            high: quantile(1.0 - TAIL),
        }
    }

    /// Whether the literature's value is typical: neither `P(X ≤ v)` nor `P(X ≥ v)` below
    /// [`TAIL`].
    pub fn typical(&self) -> bool {
        self.replications > 0 && self.at_most >= TAIL && self.at_least >= TAIL
    }

    /// `the literature's 42 at percentile 99.8 of 1000 replications (median 15, 95% 10 to
    /// 27)`.
    pub fn located(&self) -> String {
        format!(
            "the literature's {} at percentile {:.1} of {} replications (median {}, 95% {} to {})",
            short(self.literature),
            self.percentile,
            self.replications,
            short(self.median),
            short(self.low),
            short(self.high)
        )
    }

    /// `median 15, 95% 11-22 (1000 replications); the literature's 42 at percentile 99.9`.
    pub fn describe(&self) -> String {
        let tail = if self.percentile >= 50.0 {
            format!("P(>= it) = {}", percent(self.at_least))
        } else {
            format!("P(<= it) = {}", percent(self.at_most))
        };
        format!(
            "median {}, 95% {} to {} ({} replications); the literature's {} at percentile \
             {:.1}, {tail}",
            short(self.median),
            short(self.low),
            short(self.high),
            self.replications,
            short(self.literature),
            self.percentile,
        )
    }
}

/// A fraction as a percentage: `0.2%`, `37%`, `<0.1%`.
fn percent(fraction: f64) -> String {
    match fraction {
        0.0 => "0%".into(),
        f if f < 0.001 => "<0.1%".into(),
        f if f < 0.1 => format!("{:.1}%", 100.0 * f),
        f => format!("{:.0}%", 100.0 * f),
    }
}

/// A figure with at most 4 significant digits.
fn short(value: f64) -> String {
    if value.abs() >= 100.0 || value == value.round() {
        number(value.round())
    } else {
        number(format!("{value:.3}").parse().unwrap_or(value))
    }
}

/// The replications to run of a distribution of `n`: `n` in an optimized build, a tenth (at
/// least 10) in a debug build, where the tests run the sections (every check states its
/// number of replications).
pub const fn replications(n: usize) -> usize {
    if cfg!(debug_assertions) {
        if n / 10 > 10 { n / 10 } else { 10 }
    } else {
        n
    }
}

/// `replication(i, seed_i)` for `i = 0 … n − 1`, in parallel on rayon, with
/// `seed_i = derive_seed(seed, i)`; the results in order (the same for any thread count).
pub fn replicate<T: Send>(
    n: usize,
    seed: u64,
    replication: impl Fn(usize, u64) -> Result<T> + Sync + Send,
) -> Result<Vec<T>> {
    (0..n)
        .into_par_iter()
        .map(|i| replication(i, derive_seed(seed, i as u64)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_tails_and_quantiles() {
        let values: Vec<f64> = (1..=100).map(f64::from).collect();
        let d = Distribution::of(&values, 0, 50.0);
        assert_eq!(d.percentile, 49.5);
        assert_eq!((d.at_most, d.at_least), (0.5, 0.51));
        assert_eq!((d.low, d.median, d.high), (3.0, 50.0, 98.0));
        assert!(d.typical());
        // A value beyond every replication is atypical; one in the 2.5% tail too.
        assert!(!Distribution::of(&values, 0, 101.0).typical());
        assert!(!Distribution::of(&values, 0, 2.0).typical());
        assert!(Distribution::of(&values, 0, 3.0).typical());
        // Ties count on both sides: a common discrete value is typical.
        let d = Distribution::of(&[5.0; 10], 0, 5.0);
        assert!(d.typical() && d.percentile == 50.0);
        assert!(!Distribution::of(&[], 0, 5.0).typical());
    }

    #[test]
    fn replications_are_the_same_for_any_thread_count() {
        let run = || replicate(64, 7, |i, seed| Ok((i, seed))).unwrap();
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap()
            .install(run);
        assert_eq!(one, run());
        assert_eq!(one[3], (3, derive_seed(7, 3)));
    }

    #[test]
    fn descriptions_name_the_percentile() {
        let d = Distribution::of(&[1.0, 2.0, 3.0, 4.0], 0, 4.0);
        let text = d.describe();
        assert!(text.contains("percentile 87.5"), "{text}");
        assert!(text.contains("P(>= it) = 25%"), "{text}");
    }
}
