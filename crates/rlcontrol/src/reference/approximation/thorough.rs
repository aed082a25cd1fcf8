//! The distributions of chapter 8 over fresh sample sets (`rlcontrol reproduce --thorough`):
//! the notes' Ex. 8.1 (63 iterations of fitted Q-iteration with LLR to its oscillation) and
//! Ex. 8.2 (12 iterations of LSPI) are one draw of the 15000 samples each; here each fit is
//! replicated over [`REPLICATIONS`] sample sets (seed `derive_seed(1, i)`, the file's sample
//! seed as master) and the notes' iteration count located in the toolbox's distribution. A fit
//! takes about a second in an optimized build, so these take minutes and are not run by
//! default; fewer replications than the 100 of the other distributions, stated in each check.

use super::gaussian::{lspi_with_gaussian_rbfs, with_seed};
use super::k_sweep::LlrFits;
use super::{FITTED, LLR_NEIGHBOURS, LSPI, LSPI_FILE};
use crate::error::Result;
use crate::experiment::Experiment;
use crate::observe::NoObserver;
use crate::reference::distribution::replicate;
use crate::reference::{Check, Distribution, Report, Source, experiment, wrong_kind};
use crate::solver::Termination;

/// Sample sets per distribution.
const REPLICATIONS: usize = 20;
/// The master seed: the experiment files' sample seed.
const SEED: u64 = 1;

/// `k of n oscillate with period 2, m converge, j diverge`.
fn endings(terminations: &[Termination]) -> String {
    let count =
        |pick: &dyn Fn(&Termination) -> bool| terminations.iter().filter(|t| pick(t)).count();
    format!(
        "endings: {} period 2, {} other cycles, {} converged, {} diverged, {} at the limit",
        count(&|t| t.period() == Some(2)),
        count(&|t| t.period().is_some_and(|p| p != 2)),
        count(&|t| *t == Termination::Converged),
        count(&|t| *t == Termination::Diverged),
        count(&|t| *t == Termination::IterationLimit),
    )
}

/// Pushes the distributions of the iterations of Ex. 8.1 (clipped and plain LLR) and Ex. 8.2
/// (normalized and Gaussian RBFs).
pub(super) fn checks(report: &mut Report<'_>) -> Result<()> {
    for (reading, clip) in [("clipped LLR", true), ("plain LLR", false)] {
        let runs = replicate(REPLICATIONS, SEED, |_, seed| {
            let (result, _) = LlrFits::new(Some(seed))?.fit(LLR_NEIGHBOURS, clip)?;
            Ok((result.iterations as f64, result.termination))
        })?;
        let iterations: Vec<f64> = runs.iter().map(|r| r.0).collect();
        let terminations: Vec<Termination> = runs.iter().map(|r| r.1).collect();
        report.push(Check::distribution(
            FITTED,
            Source::notes("Ex. 8.1"),
            format!("{reading}, K = {LLR_NEIGHBOURS}: iterations over fresh sample sets"),
            endings(&terminations),
            "63 iterations to the oscillation (one draw of the samples)",
            Distribution::of(&iterations, SEED, 63.0),
        ));
    }
    let Experiment::Fit(config) = experiment(LSPI_FILE)? else {
        return Err(wrong_kind(LSPI_FILE.0, "a fit experiment"));
    };
    let normalized = replicate(REPLICATIONS, SEED, |_, seed| {
        let fit = crate::experiment::FitExperiment {
            samples: with_seed(&config.samples, seed),
            ..config.clone()
        };
        let result = fit.run(&mut NoObserver)?;
        Ok((result.iterations as f64, result.termination))
    })?;
    let gaussian = replicate(REPLICATIONS, SEED, |_, seed| {
        let (result, _) = lspi_with_gaussian_rbfs(Some(seed))?;
        Ok((result.iterations as f64, result.termination))
    })?;
    for (reading, runs) in [("normalized RBFs", normalized), ("Gaussian RBFs", gaussian)] {
        let iterations: Vec<f64> = runs.iter().map(|r| r.0).collect();
        let terminations: Vec<Termination> = runs.iter().map(|r| r.1).collect();
        report.push(Check::distribution(
            LSPI,
            Source::notes("Ex. 8.2"),
            format!("{reading}, 15x9: iterations over fresh sample sets"),
            endings(&terminations),
            "12 iterations to full convergence (one draw of the samples)",
            Distribution::of(&iterations, SEED, 12.0),
        ));
    }
    Ok(())
}
