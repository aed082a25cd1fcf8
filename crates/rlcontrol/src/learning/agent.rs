//! The [`Agent`] trait.

use crate::mdp::Transition;
use crate::tabular::QTable;

/// An online learner: chooses actions, learns from each transition, and is told when a trial
/// ends. Agents own their seeded generator, so a run is reproducible from its seeds.
pub trait Agent<X, U> {
    /// The action to apply in `state` (exploring as the agent's policy says).
    fn act(&mut self, state: &X) -> U;

    /// Learns from the transition just observed (the one that followed the last `act`).
    fn observe(&mut self, transition: &Transition<X, U>);

    /// The current trial ended (after the `observe` of its last transition).
    fn end_trial(&mut self) {}
}

/// An agent over finite states and actions whose estimate is a Q-table.
pub trait TabularAgent: Agent<usize, usize> {
    /// The current Q-function estimate.
    fn q(&self) -> &QTable;
}

impl<X, U, A: Agent<X, U> + ?Sized> Agent<X, U> for Box<A> {
    fn act(&mut self, state: &X) -> U {
        (**self).act(state)
    }

    fn observe(&mut self, transition: &Transition<X, U>) {
        (**self).observe(transition)
    }

    fn end_trial(&mut self) {
        (**self).end_trial()
    }
}

impl<A: TabularAgent + ?Sized> TabularAgent for Box<A> {
    fn q(&self) -> &QTable {
        (**self).q()
    }
}
