//! The policy and the sampling distribution of cross-entropy policy search (Busoniu, Babuska,
//! De Schutter & Ernst 2010, ch. 6): `N` Gaussian RBFs with a centre, a width per state
//! dimension and a discrete action each; `h(x)` is the action of the RBF with the largest
//! activation. The distribution draws centres and widths from independent Gaussians and each
//! RBF's action from a categorical distribution, and is refitted to the elite policies with
//! smoothing.

use rand_distr::{Distribution, StandardNormal};
use serde::Serialize;

use crate::approx::RbfPolicy;
use crate::random::Rng;

/// Smallest width of a sampled RBF, as a fraction of its dimension's side of the state box
/// (widths are drawn as `|b|` and then raised to this floor, so they are positive).
pub const MIN_WIDTH_FRACTION: f64 = 1e-3;

/// The sampling distribution of cross-entropy policy search over [`RbfPolicy`]s: independent
/// Gaussians `N(μ, σ²)` for every centre `c_{i,d}` and width `b_{i,d}`, and a categorical
/// distribution `η_{i,·}` over the discrete actions for every RBF. Arrays are row-major (`N × D`,
/// and `N × M` for the probabilities).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CrossEntropyDistribution {
    /// State dimension `D`.
    pub dimension: usize,
    /// Number of discrete actions `M`.
    pub num_actions: usize,
    /// Means of the centres.
    pub centre_mean: Vec<f64>,
    /// Standard deviations of the centres.
    pub centre_std: Vec<f64>,
    /// Means of the widths.
    pub width_mean: Vec<f64>,
    /// Standard deviations of the widths.
    pub width_std: Vec<f64>,
    /// `η_{i,j}`, the probability that RBF `i` carries action `j`.
    pub action_probabilities: Vec<f64>,
    /// Lower corner of the state box (centres are projected into the box).
    pub low: Vec<f64>,
    /// Upper corner of the state box.
    pub high: Vec<f64>,
}

impl CrossEntropyDistribution {
    /// The initial distribution for `n` RBFs on the finite box `[low, high]` with `m` actions:
    /// centres `N(mid_d, (side_d/2)²)`, widths `N(side_d/2, (side_d/2)²)`, uniform actions
    /// `η_{i,j} = 1/M` (`side_d = high_d − low_d`, `mid_d` its midpoint).
    pub fn initial(n: usize, m: usize, low: &[f64], high: &[f64]) -> Self {
        let per_rbf = |f: &dyn Fn(f64, f64) -> f64| -> Vec<f64> {
            (0..n)
                .flat_map(|_| low.iter().zip(high).map(|(&l, &h)| f(l, h)))
                .collect()
        };
        CrossEntropyDistribution {
            dimension: low.len(),
            num_actions: m,
            centre_mean: per_rbf(&|l, h| 0.5 * (l + h)),
            centre_std: per_rbf(&|l, h| 0.5 * (h - l)),
            width_mean: per_rbf(&|l, h| 0.5 * (h - l)),
            width_std: per_rbf(&|l, h| 0.5 * (h - l)),
            action_probabilities: vec![1.0 / m as f64; n * m],
            low: low.to_vec(),
            high: high.to_vec(),
        }
    }

    /// Number of RBFs `N`.
    pub fn len(&self) -> usize {
        self.centre_mean.len() / self.dimension.max(1)
    }

    /// Whether the distribution has no RBF.
    pub fn is_empty(&self) -> bool {
        self.centre_mean.is_empty()
    }

    /// A policy drawn from the distribution: `c = clamp(μ_c + σ_c z, low, high)`,
    /// `b = max(|μ_b + σ_b z|, MIN_WIDTH_FRACTION · side)` with `z ~ N(0, 1)`, and `u_i ~ η_{i,·}`
    /// (by inversion of one uniform number). The draws come from `rng` in a fixed order.
    pub fn sample(&self, rng: &mut Rng) -> RbfPolicy {
        let d = self.dimension;
        let mut z = || -> f64 { StandardNormal.sample(&mut *rng) };
        let mut centres = Vec::with_capacity(self.centre_mean.len());
        let mut widths = Vec::with_capacity(self.width_mean.len());
        for k in 0..self.centre_mean.len() {
            let (l, h) = (self.low[k % d], self.high[k % d]);
            let c = self.centre_mean[k] + self.centre_std[k] * z();
            centres.push(c.clamp(l, h));
            let b = (self.width_mean[k] + self.width_std[k] * z()).abs();
            widths.push(b.max(MIN_WIDTH_FRACTION * (h - l)));
        }
        let m = self.num_actions;
        let actions = self
            .action_probabilities
            .chunks_exact(m)
            .map(|eta| {
                let v: f64 = rand::RngExt::random(&mut *rng);
                let mut total = 0.0;
                eta.iter()
                    .position(|&p| {
                        total += p;
                        v < total
                    })
                    // Rounding may leave Σ η slightly below 1: the last action with η > 0.
                    .unwrap_or_else(|| eta.iter().rposition(|&p| p > 0.0).unwrap_or(m - 1))
            })
            .collect();
        RbfPolicy::from_parts(d, m, centres, widths, actions)
    }

    /// The CE update on the elite policies: the maximum-likelihood fit (per coordinate, the
    /// elites' mean and standard deviation `√(Σ (ξ − μ)² / N_e)`; per RBF, the fraction of the
    /// elites that carry each action), smoothed with `α`:
    /// `v_new = α v_fitted + (1 − α) v_old` for every mean, standard deviation and probability.
    ///
    /// ```
    /// use rlcontrol::offline::{CrossEntropyDistribution, RbfPolicy};
    /// let mut p = CrossEntropyDistribution::initial(1, 2, &[-1.0], &[1.0]);
    /// let elites = [
    ///     RbfPolicy::new(1, 2, vec![0.2], vec![0.5], vec![1])?,
    ///     RbfPolicy::new(1, 2, vec![0.4], vec![0.5], vec![1])?,
    /// ];
    /// p.refit(&elites.iter().collect::<Vec<_>>(), 1.0);
    /// assert!((p.centre_mean[0] - 0.3).abs() < 1e-15 && (p.centre_std[0] - 0.1).abs() < 1e-15);
    /// assert_eq!((p.width_std[0], p.action_probabilities.clone()), (0.0, vec![0.0, 1.0]));
    /// # Ok::<(), rlcontrol::Error>(())
    /// ```
    pub fn refit(&mut self, elites: &[&RbfPolicy], alpha: f64) {
        let ne = elites.len().max(1) as f64;
        let smooth = |old: &mut f64, fitted: f64| *old = alpha * fitted + (1.0 - alpha) * *old;
        for k in 0..self.centre_mean.len() {
            for (values, mean, std) in [
                (
                    elites.iter().map(|p| p.centres()[k]).collect::<Vec<_>>(),
                    &mut self.centre_mean[k],
                    &mut self.centre_std[k],
                ),
                (
                    elites.iter().map(|p| p.widths()[k]).collect(),
                    &mut self.width_mean[k],
                    &mut self.width_std[k],
                ),
            ] {
                let mu = values.iter().sum::<f64>() / ne;
                let sigma = (values.iter().map(|v| (v - mu).powi(2)).sum::<f64>() / ne).sqrt();
                smooth(mean, mu);
                smooth(std, sigma);
            }
        }
        let m = self.num_actions;
        for (i, eta) in self.action_probabilities.chunks_exact_mut(m).enumerate() {
            for (j, p) in eta.iter_mut().enumerate() {
                let count = elites.iter().filter(|e| e.actions()[i] == j).count();
                smooth(p, count as f64 / ne);
            }
        }
    }

    /// How far the distribution is from a point: the largest standard deviation of a centre or
    /// width relative to its dimension's side of the box, and the largest `1 − max_j η_{i,j}`.
    pub fn spread(&self) -> f64 {
        let d = self.dimension.max(1);
        let continuous = self
            .centre_std
            .iter()
            .chain(&self.width_std)
            .enumerate()
            .map(|(k, s)| s / (self.high[k % d] - self.low[k % d]))
            .fold(0.0, f64::max);
        let discrete = self
            .action_probabilities
            .chunks_exact(self.num_actions.max(1))
            .map(|eta| 1.0 - eta.iter().copied().fold(0.0, f64::max))
            .fold(0.0, f64::max);
        continuous.max(discrete)
    }
}
