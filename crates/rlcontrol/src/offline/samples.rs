//! Transition samples `(x_i, u_i, r_i, x'_i, terminal_i)` of a continuous-state system with
//! discrete actions, for the batch algorithms: drawn uniformly over the state box × actions,
//! or along trajectories of an exploratory policy.

use rand::RngExt;

use crate::data::{Samples, VectorState};
use crate::error::Result;
use crate::mdp::{System, action_count, state_box};
use crate::random::seeded;

impl Samples {
    /// `n` samples with `x` uniform over the state box of `system` and `u` uniform over its
    /// discrete actions (a system with `Action = usize` and a discrete action space).
    ///
    /// ```
    /// use rlcontrol::mdp::DiscreteActions;
    /// use rlcontrol::data::Samples;
    /// use rlcontrol::systems::DcMotor;
    /// let motor = DiscreteActions::new(DcMotor::default(), vec![-10.0, 0.0, 10.0]).unwrap();
    /// let samples = Samples::uniform(&motor, 100, 1).unwrap();
    /// assert_eq!(samples.len(), 100);
    /// ```
    pub fn uniform<S>(system: &S, n: usize, seed: u64) -> Result<Samples>
    where
        S: System<Action = usize>,
        S::State: VectorState,
    {
        let (low, high) = state_box(system)?;
        let actions = action_count(system)?;
        Samples::ensure_fits("samples", n, low.len())?;
        let mut rng = seeded(seed);
        let mut samples = Samples {
            dimension: low.len(),
            ..Samples::default()
        };
        let mut x = vec![0.0; low.len()];
        for _ in 0..n {
            for (d, v) in x.iter_mut().enumerate() {
                *v = if low[d] < high[d] {
                    rng.random_range(low[d]..high[d])
                } else {
                    low[d]
                };
            }
            let u = rng.random_range(0..actions);
            let state = S::State::from_slice(&x);
            let step = system.step(&state, &u, &mut rng);
            samples.push(
                &x,
                u,
                step.reward,
                step.next_state.as_slice(),
                step.terminated,
            );
        }
        Ok(samples)
    }

    /// Samples along trajectories of the uniformly random policy: `trajectories` trajectories
    /// of at most `length` steps from the system's initial-state distribution (a trajectory
    /// stops at a terminal state).
    pub fn trajectories<S>(
        system: &S,
        trajectories: usize,
        length: usize,
        seed: u64,
    ) -> Result<Samples>
    where
        S: System<Action = usize>,
        S::State: VectorState,
    {
        let actions = action_count(system)?;
        let dimension = system.initial_state(&mut seeded(seed)).as_slice().len();
        Samples::ensure_fits(
            "trajectories × length",
            trajectories.saturating_mul(length),
            dimension,
        )?;
        let mut rng = seeded(seed);
        let mut samples = Samples::default();
        for _ in 0..trajectories {
            let mut state = system.initial_state(&mut rng);
            samples.dimension = state.as_slice().len();
            for _ in 0..length {
                let u = rng.random_range(0..actions);
                let step = system.step(&state, &u, &mut rng);
                samples.push(
                    state.as_slice(),
                    u,
                    step.reward,
                    step.next_state.as_slice(),
                    step.terminated,
                );
                if step.terminated {
                    break;
                }
                state = step.next_state;
            }
        }
        Ok(samples)
    }
}
