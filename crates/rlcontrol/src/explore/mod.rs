//! Exploration and schedules shared by every learner: [`Schedule`] for `α`, `ε`, `τ` and `σ`;
//! [`Exploration`] for choosing among discrete actions (greedy, ε-greedy, Boltzmann).

mod exploration;
mod schedule;
mod shorthand;

pub use exploration::{Choice, Exploration, boltzmann_probabilities, greedy, is_greedy};
pub use schedule::{Counter, Counts, Schedule};
