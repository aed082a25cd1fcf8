//! The notes' figures and tables that the checks do not draw, regenerated from the library's
//! own computations and shown beside the notes' values where the notes give them:
//!
//! - `introduction.rs`: the navigation example (Fig. 1.2) solved by Q-iteration and the
//!   discounted return along its trajectory (Fig. 1.3); Ex. 2.2's trajectory (Fig. 2.2) and
//!   discounting (Fig. 2.3, with its γ = 0.96 claim); the stochastic robot's dynamics
//!   (Table 2.1) read from the library's model;
//! - `policy_evaluation.rs`: every iterate of the four policy evaluations of Table 3.2, swept
//!   with the library's Bellman kernel for the policies its policy iteration produces;
//! - `maze.rs` and `maze_updates.rs`: Figs. 6.1, 6.3 and 6.4 (eligibility traces and
//!   experience replay) on a maze built from the notes' description, by the library's
//!   Q-learning, Q(λ) and experience-replay agents;
//! - `basis_shapes.rs`: the triangular and pyramidal BFs of Fig. 7.2 and the normalized RBFs
//!   of Fig. 7.4, evaluated by the library's bases;
//! - `offline_costs.rs`: chapter 8's execution times beside the ones measured in this run, and
//!   the error bound of fuzzy Q-iteration (§8.3) evaluated with the DC motor's constants.
//!
//! Each is computed only when figures are wanted ([`Report::wants_figures`]).

mod basis_shapes;
mod introduction;
mod maze;
mod maze_updates;
mod offline_costs;
mod policy_evaluation;

pub(super) use basis_shapes::figures as basis_shape_figures;
pub(super) use introduction::figures as introduction_figures;
pub(super) use maze::figures as maze_figures;
pub(super) use offline_costs::{FitTimes, figures as offline_cost_figures};
pub(super) use policy_evaluation::figures as policy_evaluation_figures;

#[cfg(test)]
mod caption_numbers;

use super::{Figure, Report};
use crate::error::Result;

/// The basis-function figures of chapter 7 (Figs. 7.2(a), 7.2(b), 7.4) alone: what the
/// section of chapters 7–8 draws after its DC-motor fits, without them (the report page's
/// browser test draws these).
pub fn basis_shapes() -> Result<Vec<Figure>> {
    let mut ignore = |_: &super::Check| {};
    let mut report = Report::with_figures(&mut ignore);
    basis_shape_figures(&mut report)?;
    Ok(report.outcome().figures)
}

/// `yes` or `NO`: whether a regenerated value is the notes'.
fn agrees(same: bool) -> String {
    if same { "yes" } else { "NO" }.to_string()
}
