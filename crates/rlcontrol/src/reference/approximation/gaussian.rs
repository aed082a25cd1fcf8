//! Ex. 8.2 in the notes' own words: LSPI with *Gaussian* RBFs on a 15 × 9 grid, "identical in
//! shape, and their width along each dimension proportional to … the grid step" — unnormalized,
//! `φ_i(x) = exp(−½ Σ_d ((x_d − c_{i,d}) / b_d)²)` — beside the normalized RBFs of the
//! experiment file. The notes do not give the proportionality factor; the toolbox's width
//! factor 1 (`b_d` = the grid step, as for the normalized RBFs) is used for both.

use super::LSPI_FILE;
use crate::approx::basis::RbfGrid;
use crate::approx::{Features, LinearQ, SparseFeatures};
use crate::error::{Error, Result};
use crate::eval::greedy_return;
use crate::experiment::{Experiment, FitAlgorithm, SampleSpec};
use crate::mdp::{DiscreteActions, System, state_box};
use crate::offline::{Batch, LspiResult};
use crate::reference::{experiment, wrong_kind};
use crate::solver::Solver;
use crate::systems::DcMotor;

/// Unnormalized axis-aligned Gaussian RBFs on the grid of an [`RbfGrid`], with its widths.
#[derive(Debug, Clone)]
pub(super) struct GaussianRbfs {
    grid: RbfGrid,
}

impl Features for GaussianRbfs {
    fn len(&self) -> usize {
        self.grid.len()
    }

    fn dimension(&self) -> usize {
        self.grid.dimension()
    }

    fn eval(&self, x: &[f64], out: &mut SparseFeatures) {
        out.clear();
        let widths = self.grid.widths();
        let mut centre = vec![0.0; self.dimension()];
        for i in 0..self.len() {
            self.grid.centre_into(i, &mut centre);
            let exponent: f64 = x
                .iter()
                .zip(&centre)
                .zip(widths)
                .map(|((xd, cd), bd)| ((xd - cd) / bd).powi(2))
                .sum();
            out.push(i, (-0.5 * exponent).exp());
        }
    }
}

/// LSPI of the experiment file with Gaussian RBFs instead of the normalized ones, on the
/// file's samples or on fresh ones from `seed`: the result and its greedy return from
/// `[−π, 0]` over the file's evaluation steps.
pub(super) fn lspi_with_gaussian_rbfs(
    seed: Option<u64>,
) -> Result<(LspiResult<GaussianRbfs>, f64)> {
    let Experiment::Fit(mut config) = experiment(LSPI_FILE)? else {
        return Err(wrong_kind(LSPI_FILE.0, "a fit experiment"));
    };
    let FitAlgorithm::Lspi(settings) = &config.algorithm else {
        return Err(wrong_kind(LSPI_FILE.0, "LSPI"));
    };
    let crate::approx::ApproximatorSpec::Rbf {
        centres,
        width_factor,
    } = &config.approximator
    else {
        return Err(Error::Unsupported(format!(
            "experiments/{} does not use RBFs",
            LSPI_FILE.0
        )));
    };
    if let Some(seed) = seed {
        config.samples = with_seed(&config.samples, seed);
    }
    let system = DiscreteActions::from_list(DcMotor::default(), &config.actions)?;
    let (low, high) = state_box(&system)?;
    let features = GaussianRbfs {
        grid: RbfGrid::uniform(&low, &high, centres, *width_factor)?,
    };
    let samples = config.samples.collect(&system, &config.actions)?;
    let q = LinearQ::zeros(features, config.actions.len());
    let result = settings.solve(&Batch::new(&samples, system.gamma(), q))?;
    let value = greedy_return(
        &system,
        &result.q,
        system.test_state(),
        config.evaluation_steps,
    );
    Ok((result, value))
}

/// Uniform samples as `samples` but from `seed` (other kinds unchanged).
pub(super) fn with_seed(samples: &SampleSpec, seed: u64) -> SampleSpec {
    match samples {
        SampleSpec::Uniform { count, .. } => SampleSpec::Uniform {
            count: *count,
            seed,
        },
        other => other.clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaussian_rbfs_are_one_at_their_centre_and_not_normalized() {
        let rbfs = GaussianRbfs {
            grid: RbfGrid::uniform(&[-1.0], &[1.0], &[3], 1.0).unwrap(),
        };
        let mut phi = SparseFeatures::default();
        rbfs.eval(&[0.0], &mut phi);
        let e = (-0.5f64).exp();
        assert_eq!(phi.values, vec![e, 1.0, e]);
        assert!(phi.values.iter().sum::<f64>() > 1.0);
    }
}
