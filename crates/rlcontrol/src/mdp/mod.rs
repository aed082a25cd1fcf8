//! The problem side: spaces, transitions, the [`System`] trait, tabulated finite MDPs and the
//! online [`Environment`] (and [`VectorEnvironment`], `N` copies stepped together).
//!
//! Terminal states are never left and earn 0; a transition that reaches one is *terminated*.
//! A transition cut by a step limit is *truncated* and still bootstraps.

/// The [`System`] methods of a wrapper that only changes the actions (a field `system` holding
/// the wrapped `S`): being deterministic, terminal states, `γ`, initial and test states, the
/// reward range are the wrapped system's.
macro_rules! forward_to_inner {
    () => {
        fn is_deterministic(&self) -> bool {
            self.system.is_deterministic()
        }

        fn is_terminal(&self, state: &S::State) -> bool {
            self.system.is_terminal(state)
        }

        fn gamma(&self) -> f64 {
            self.system.gamma()
        }

        fn initial_state(&self, rng: &mut crate::random::Rng) -> S::State {
            self.system.initial_state(rng)
        }

        fn test_state(&self) -> S::State {
            self.system.test_state()
        }

        fn reward_range(&self) -> (f64, f64) {
            self.system.reward_range()
        }
    };
}

mod actions;
mod builder;
mod discrete_actions;
mod embedded;
mod environment;
mod finite;
mod initial;
mod scalar_input;
mod space;
mod system;
mod table;
mod transition;
mod vector;

pub use actions::{ActionList, ActionValue};
pub use builder::FiniteMdpBuilder;
pub use discrete_actions::DiscreteActions;
pub use embedded::Embedded;
pub use environment::Environment;
pub use finite::{ActionLabel, FiniteMdp, PROBABILITY_TOLERANCE, Row};
pub use initial::InitialStates;
pub use scalar_input::ScalarInput;
pub use space::{BoxSpace, Space};
pub use system::{Step, System, action_count, state_box};
pub use table::{DenseRewards, SINGLE_PRECISION_TOLERANCE, TransitionTable};
pub use transition::Transition;
pub use vector::VectorEnvironment;
