//! Transition samples `(x_i, u_i, r_i, x'_i, terminal_i)` of a continuous-state system with
//! discrete actions, for the batch algorithms: drawn uniformly over the state box × actions,
//! or along trajectories of an exploratory policy.

use rand::RngExt;

use crate::error::{Error, Result};
use crate::mdp::{Space, System};
use crate::random::seeded;

/// A state stored as `D` reals: what the approximate methods need from a system's state type.
pub trait VectorState: Clone + Send + Sync {
    /// The coordinates.
    fn as_slice(&self) -> &[f64];
    /// The state with these coordinates (`x.len()` equals the dimension).
    fn from_slice(x: &[f64]) -> Self;
}

impl<const D: usize> VectorState for [f64; D] {
    fn as_slice(&self) -> &[f64] {
        self
    }

    fn from_slice(x: &[f64]) -> Self {
        let mut state = [0.0; D];
        state.copy_from_slice(x);
        state
    }
}

/// A batch of transition samples; states are row-major with `dimension` values each, actions
/// are indices into a discrete action list.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Samples {
    /// State dimension `D`.
    pub dimension: usize,
    /// `x_i`, row-major.
    pub states: Vec<f64>,
    /// `u_i` as action indices.
    pub actions: Vec<usize>,
    /// `r_i`.
    pub rewards: Vec<f64>,
    /// `x'_i`, row-major.
    pub next_states: Vec<f64>,
    /// Whether `x'_i` is terminal (it then bootstraps 0).
    pub terminal: Vec<bool>,
}

impl Samples {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.actions.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.actions.is_empty()
    }

    /// `x_i`.
    pub fn state(&self, i: usize) -> &[f64] {
        &self.states[i * self.dimension..(i + 1) * self.dimension]
    }

    /// `x'_i`.
    pub fn next_state(&self, i: usize) -> &[f64] {
        &self.next_states[i * self.dimension..(i + 1) * self.dimension]
    }

    /// Appends a sample.
    pub fn push(&mut self, x: &[f64], u: usize, r: f64, next: &[f64], terminal: bool) {
        self.states.extend_from_slice(x);
        self.actions.push(u);
        self.rewards.push(r);
        self.next_states.extend_from_slice(next);
        self.terminal.push(terminal);
    }

    /// Checks the shapes and values against `actions` discrete actions.
    pub fn check(&self, actions: usize) -> Result<()> {
        let n = self.len();
        let d = self.dimension;
        if d == 0 {
            return Err(Error::Format("samples of dimension 0".into()));
        }
        if self.states.len() != n * d
            || self.next_states.len() != n * d
            || self.rewards.len() != n
            || self.terminal.len() != n
        {
            return Err(Error::Format(format!(
                "{n} actions, {} states, {} next states, {} rewards, {} terminal flags for dimension {d}",
                self.states.len(),
                self.next_states.len(),
                self.rewards.len(),
                self.terminal.len()
            )));
        }
        for i in 0..n {
            if self.actions[i] >= actions {
                return Err(Error::Format(format!(
                    "sample {i}: action {} out of range ({actions} actions)",
                    self.actions[i]
                )));
            }
            let finite = self.rewards[i].is_finite()
                && self.state(i).iter().all(|v| v.is_finite())
                && self.next_state(i).iter().all(|v| v.is_finite());
            if !finite {
                return Err(Error::Format(format!("sample {i}: a value is not finite")));
            }
        }
        Ok(())
    }

    /// `n` samples with `x` uniform over the state box of `system` and `u` uniform over its
    /// discrete actions (a system with `Action = usize` and a discrete action space).
    ///
    /// ```
    /// use rlcontrol::mdp::DiscreteActions;
    /// use rlcontrol::offline::Samples;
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

/// The bounds of a system's box-shaped state space.
pub fn state_box<S: System>(system: &S) -> Result<(Vec<f64>, Vec<f64>)> {
    match system.state_space() {
        Space::Box(b) => Ok((b.low, b.high)),
        Space::Discrete { .. } => Err(Error::Unsupported(
            "the approximate methods need a continuous (box) state space".into(),
        )),
    }
}

/// The number of discrete actions of a system.
pub fn action_count<S: System>(system: &S) -> Result<usize> {
    match system.action_space() {
        Space::Discrete { n } if n > 0 => Ok(n),
        _ => Err(Error::Unsupported(
            "the batch methods need a finite action set (wrap the system in DiscreteActions)"
                .into(),
        )),
    }
}
