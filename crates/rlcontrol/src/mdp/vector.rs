//! [`VectorEnvironment`]: `N` copies of one [`System`] stepped together, each with its own
//! seeded generator, resetting itself on the step after its episode ends.
//!
//! This is the batch form of [`Environment`](super::Environment) that vectorized rollouts
//! need (Gymnasium's `VectorEnv` with its default *next-step* autoreset): one call steps every
//! copy, writing states, rewards and flags into buffers allocated once, so a step allocates
//! nothing.

use super::{InitialStates, System};
use crate::error::{Error, Result};
use crate::memory::{self, Size};
use crate::random::{Rng, seeded};

/// `N` copies of `system`, stepped together.
///
/// Copy `i` owns a generator seeded by `seed + i` (wrapping; Gymnasium's rule for the seeds of
/// a vector of environments), used for its first states and its stochastic steps, so copy `i`
/// behaves exactly like a single environment seeded by `seed + i`.
///
/// [`VectorEnvironment::step`] applies `actions[i]` to copy `i` — except for a copy whose
/// previous step ended its episode (terminated, or truncated by the step limit): that copy is
/// *reset* instead, its action ignored, its state a new first state drawn from the initial
/// distribution, its reward 0 and both flags false (next-step autoreset). `truncated[i]` is
/// set when a step brings the copy's episode to `max_steps` steps, also on a step that
/// terminates (as Gymnasium's time limit reports it); learners test `terminated` first.
///
/// ```
/// use rlcontrol::mdp::{InitialStates, VectorEnvironment};
/// use rlcontrol::systems::cleaning_robot;
/// // Two robots starting in state 4, episodes of at most 10 steps.
/// let start = InitialStates::uniform(vec![4]).unwrap();
/// let mut robots = VectorEnvironment::new(cleaning_robot(), 2, 10, start, 0).unwrap();
/// robots.step(&[1, 0]).unwrap(); // right from 4 reaches the terminal 5 (reward 5); left to 3
/// assert_eq!(robots.states(), &[5, 3]);
/// assert_eq!(robots.rewards(), &[5.0, 0.0]);
/// assert_eq!(robots.terminated(), &[true, false]);
/// robots.step(&[0, 0]).unwrap(); // the first robot is reset, the second moves on to 2
/// assert_eq!(robots.states(), &[4, 2]);
/// assert_eq!(robots.rewards(), &[0.0, 0.0]);
/// ```
#[derive(Debug, Clone)]
pub struct VectorEnvironment<S: System> {
    system: S,
    initial: InitialStates<S::State>,
    max_steps: usize,
    rngs: Vec<Rng>,
    states: Vec<S::State>,
    steps: Vec<usize>,
    rewards: Vec<f64>,
    terminated: Vec<bool>,
    truncated: Vec<bool>,
    pending_reset: Vec<bool>,
}

impl<S: System> VectorEnvironment<S> {
    /// `copies` copies of `system` with episodes of at most `max_steps` steps (`usize::MAX`:
    /// no limit), first states drawn from `initial`, copy `i` seeded by `seed + i`; every copy
    /// is reset. More copies than the memory holds are an error naming `copies`
    /// ([`VectorEnvironment::ensure_fits`]), before anything is allocated.
    pub fn new(
        system: S,
        copies: usize,
        max_steps: usize,
        initial: InitialStates<S::State>,
        seed: u64,
    ) -> Result<Self> {
        crate::validate::at_least("copies", copies, 1)?;
        crate::validate::at_least("max_steps", max_steps, 1)?;
        Self::ensure_fits("copies", copies)?;
        let mut rngs: Vec<Rng> = (0..copies as u64)
            .map(|i| seeded(seed.wrapping_add(i)))
            .collect();
        let states = rngs
            .iter_mut()
            .map(|rng| initial.draw(&system, rng))
            .collect();
        Ok(VectorEnvironment {
            system,
            initial,
            max_steps,
            rngs,
            states,
            steps: vec![0; copies],
            rewards: vec![0.0; copies],
            terminated: vec![false; copies],
            truncated: vec![false; copies],
            pending_reset: vec![false; copies],
        })
    }

    /// The bytes of `copies` copies: each copy's generator, state, step count, reward and
    /// flags (checked arithmetic: a count too large for the product does not wrap).
    pub fn size_of(copies: usize) -> Size {
        let per_copy = std::mem::size_of::<Rng>()
            + std::mem::size_of::<S::State>()
            + std::mem::size_of::<usize>()
            + std::mem::size_of::<f64>()
            + 3 * std::mem::size_of::<bool>();
        Size::of(copies, per_copy)
    }

    /// Checks that `copies` copies fit in the memory available
    /// ([`memory::ensure`]); the error names `name = copies`.
    ///
    /// ```
    /// use rlcontrol::mdp::{FiniteMdp, VectorEnvironment};
    /// assert!(VectorEnvironment::<FiniteMdp>::ensure_fits("num_envs", 8).is_ok());
    /// let error = VectorEnvironment::<FiniteMdp>::ensure_fits("num_envs", usize::MAX).unwrap_err();
    /// assert!(error.to_string().starts_with("num_envs = 18446744073709551615 is too large"));
    /// ```
    pub fn ensure_fits(name: &str, copies: usize) -> Result<()> {
        memory::ensure(name, copies, Self::size_of(copies))
    }

    /// Number of copies `N`.
    pub fn len(&self) -> usize {
        self.states.len()
    }

    /// Always `false`: there is at least one copy.
    pub fn is_empty(&self) -> bool {
        self.states.is_empty()
    }

    /// The simulated system.
    pub fn system(&self) -> &S {
        &self.system
    }

    /// The step limit of an episode.
    pub fn max_steps(&self) -> usize {
        self.max_steps
    }

    /// The distribution first states are drawn from.
    pub fn initial(&self) -> &InitialStates<S::State> {
        &self.initial
    }

    /// Replaces the distribution of the first states (used from the next reset on).
    pub fn set_initial(&mut self, initial: InitialStates<S::State>) {
        self.initial = initial;
    }

    /// Reseeds copy `i`'s generator with `seed` (without resetting it).
    pub fn seed_copy(&mut self, i: usize, seed: u64) -> Result<()> {
        self.check_copy(i)?;
        self.rngs[i] = seeded(seed);
        Ok(())
    }

    /// Resets copy `i`: a first state drawn from the initial distribution with its generator.
    pub fn reset_copy(&mut self, i: usize) -> Result<()> {
        self.check_copy(i)?;
        let state = self.initial.draw(&self.system, &mut self.rngs[i]);
        self.start(i, state);
        Ok(())
    }

    /// Resets copy `i` with a first state drawn from `initial` (instead of the environment's
    /// own distribution) with copy `i`'s generator.
    pub fn reset_copy_from(&mut self, i: usize, initial: &InitialStates<S::State>) -> Result<()> {
        self.check_copy(i)?;
        let state = initial.draw(&self.system, &mut self.rngs[i]);
        self.start(i, state);
        Ok(())
    }

    /// The generator of every copy (to save an environment and continue it later).
    pub fn generators(&self) -> &[Rng] {
        &self.rngs
    }

    /// Puts copy `i` back where a saved environment left it: in `state` after `steps` steps of
    /// its episode, with generator `rng`, reset by the next step if `pending_reset`.
    pub fn restore_copy(
        &mut self,
        i: usize,
        state: S::State,
        steps: usize,
        rng: Rng,
        pending_reset: bool,
    ) -> Result<()> {
        self.check_copy(i)?;
        self.start(i, state);
        self.steps[i] = steps;
        self.rngs[i] = rng;
        self.pending_reset[i] = pending_reset;
        Ok(())
    }

    /// Resets copy `i` to `state` (its generator untouched).
    pub fn reset_copy_to(&mut self, i: usize, state: S::State) -> Result<()> {
        self.check_copy(i)?;
        self.start(i, state);
        Ok(())
    }

    /// Resets every copy ([`VectorEnvironment::reset_copy`] in order).
    pub fn reset(&mut self) {
        for i in 0..self.len() {
            let state = self.initial.draw(&self.system, &mut self.rngs[i]);
            self.start(i, state);
        }
    }

    fn start(&mut self, i: usize, state: S::State) {
        self.states[i] = state;
        self.steps[i] = 0;
        self.rewards[i] = 0.0;
        self.terminated[i] = false;
        self.truncated[i] = false;
        self.pending_reset[i] = false;
    }

    fn check_copy(&self, i: usize) -> Result<()> {
        crate::validate::index("copy", i, self.len(), "environment").map(|_| ())
    }

    /// Steps every copy: `actions[i]` applied to copy `i`, or copy `i` reset if its last step
    /// ended its episode (see the type's documentation). An error, before any copy moves, when
    /// `actions` does not hold one action per copy.
    ///
    /// The caller checks that the actions lie in the system's action space (a finite system
    /// indexes its table with them).
    pub fn step(&mut self, actions: &[S::Action]) -> Result<()> {
        if actions.len() != self.len() {
            return Err(Error::Shape(format!(
                "{} actions for {} environments",
                actions.len(),
                self.len()
            )));
        }
        for (i, action) in actions.iter().enumerate() {
            if self.pending_reset[i] {
                let state = self.initial.draw(&self.system, &mut self.rngs[i]);
                self.start(i, state);
                continue;
            }
            let outcome = self.system.step(&self.states[i], action, &mut self.rngs[i]);
            self.steps[i] += 1;
            self.states[i] = outcome.next_state;
            self.rewards[i] = outcome.reward;
            self.terminated[i] = outcome.terminated;
            self.truncated[i] = self.steps[i] >= self.max_steps;
            self.pending_reset[i] = self.terminated[i] || self.truncated[i];
        }
        Ok(())
    }

    /// The current state of every copy.
    pub fn states(&self) -> &[S::State] {
        &self.states
    }

    /// The reward of every copy's last step (0 after a reset).
    pub fn rewards(&self) -> &[f64] {
        &self.rewards
    }

    /// Whether every copy's last step reached a terminal state.
    pub fn terminated(&self) -> &[bool] {
        &self.terminated
    }

    /// Whether every copy's last step reached the step limit.
    pub fn truncated(&self) -> &[bool] {
        &self.truncated
    }

    /// Steps taken in every copy's current episode.
    pub fn steps(&self) -> &[usize] {
        &self.steps
    }

    /// Whether every copy will be reset by the next [`VectorEnvironment::step`].
    pub fn pending_reset(&self) -> &[bool] {
        &self.pending_reset
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mdp::{DiscreteActions, Environment};
    use crate::systems::{DcMotor, stochastic_cleaning_robot};

    #[test]
    fn each_copy_is_a_single_environment_with_next_step_autoreset() {
        // The stochastic robot: random first states, random moves, terminal states, and a
        // step limit of 3 that truncates some episodes.
        let robot = stochastic_cleaning_robot();
        let copies = 5;
        let mut vector =
            VectorEnvironment::new(robot.clone(), copies, 3, InitialStates::SystemDefault, 40)
                .unwrap();
        let action = |k: usize, i: usize| (k * 7 + i * 3) % 2;
        let mut singles: Vec<Environment<_>> = (0..copies)
            .map(|i| Environment::new(robot.clone(), 3, 40 + i as u64))
            .collect();
        let mut states: Vec<usize> = singles.iter_mut().map(Environment::reset).collect();
        assert_eq!(vector.states(), &states[..]);
        let mut ended = vec![false; copies];
        for k in 0..200 {
            let actions: Vec<usize> = (0..copies).map(|i| action(k, i)).collect();
            vector.step(&actions).unwrap();
            for i in 0..copies {
                if ended[i] {
                    // The single environment starts its next episode on reset.
                    states[i] = singles[i].reset();
                    assert_eq!(vector.states()[i], states[i]);
                    assert_eq!(vector.rewards()[i], 0.0);
                    assert!(!vector.terminated()[i] && !vector.truncated()[i]);
                    ended[i] = false;
                    continue;
                }
                let t = singles[i].step(actions[i]);
                assert_eq!(t.state, states[i]);
                assert_eq!(vector.states()[i], t.next_state, "copy {i}, step {k}");
                assert_eq!(vector.rewards()[i], t.reward);
                assert_eq!(vector.terminated()[i], t.terminated);
                // The library's transitions never carry both flags; the time limit does.
                assert_eq!(
                    vector.truncated()[i],
                    t.truncated || (t.terminated && singles[i].steps() == 3)
                );
                states[i] = t.next_state;
                ended[i] = t.episode_ends();
            }
        }
    }

    #[test]
    fn continuous_copies_match_the_system() {
        let motor = DiscreteActions::new(DcMotor::default(), vec![-10.0, 0.0, 10.0]).unwrap();
        let start = InitialStates::uniform(DcMotor::evaluation_states()).unwrap();
        let mut vector = VectorEnvironment::new(motor.clone(), 3, 4, start, 9).unwrap();
        let before = vector.states().to_vec();
        vector.step(&[0, 1, 2]).unwrap();
        let mut rng = seeded(0);
        for (i, x) in before.iter().enumerate() {
            let expected = motor.step(x, &i, &mut rng);
            assert_eq!(vector.states()[i], expected.next_state);
            assert_eq!(vector.rewards()[i], expected.reward);
        }
        for _ in 0..3 {
            vector.step(&[1, 1, 1]).unwrap();
        }
        assert_eq!(vector.truncated(), &[true; 3]);
        assert_eq!(vector.pending_reset(), &[true; 3]);
        vector.step(&[1, 1, 1]).unwrap();
        assert_eq!(vector.steps(), &[0; 3]);
        assert!(
            vector
                .states()
                .iter()
                .all(|x| DcMotor::evaluation_states().contains(x))
        );
    }

    #[test]
    fn wrong_sizes_are_errors() {
        let robot = stochastic_cleaning_robot();
        let mut vector =
            VectorEnvironment::new(robot.clone(), 2, 10, InitialStates::SystemDefault, 0).unwrap();
        let err = vector.step(&[0]).unwrap_err().to_string();
        assert!(err.contains("1 actions for 2 environments"), "{err}");
        assert!(vector.reset_copy(2).is_err());
        assert!(
            VectorEnvironment::new(robot.clone(), 0, 10, InitialStates::SystemDefault, 0).is_err()
        );
        assert!(
            VectorEnvironment::new(robot.clone(), 1, 0, InitialStates::SystemDefault, 0).is_err()
        );
        // More copies than any memory holds are refused before anything is allocated.
        let huge =
            VectorEnvironment::new(robot, usize::MAX / 2, 1, InitialStates::SystemDefault, 0)
                .unwrap_err()
                .to_string();
        assert!(
            huge.starts_with("copies = ") && huge.contains("too large"),
            "{huge}"
        );
        assert!(InitialStates::<usize>::uniform(vec![]).is_err());
    }
}
