//! Data shared by every layer: states as vectors of reals ([`VectorState`]), batches of
//! transition samples ([`Samples`] and its borrowed view [`SamplesRef`]), transitions logged
//! on a finite plant ([`LoggedTransition`]) and closed-loop trajectories as flat numbers
//! ([`TrajectoryRecord`]: what experiments store and the systems' task criteria judge).

use crate::error::{Error, Result};

/// A state stored as `D` reals: what the approximate methods need from a system's state type.
pub trait VectorState: Clone + Send + Sync + std::borrow::Borrow<[f64]> {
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
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize)]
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
    /// Checks that `count` samples of states of dimension `dimension` fit in memory, with as
    /// much again for what a batch method derives from them (targets, features, a tree); the
    /// error names `name = count` (`samples = 1000000000000 is too large: ...`).
    pub fn ensure_fits(name: &str, count: usize, dimension: usize) -> Result<()> {
        let per_sample =
            crate::memory::Size::of(2 * dimension, 8).plus(crate::memory::Size::bytes(8 + 8 + 1));
        crate::memory::ensure(name, count, per_sample.times(count).times(2))
    }

    /// An empty batch of states of dimension `dimension`.
    pub fn with_dimension(dimension: usize) -> Self {
        Samples {
            dimension,
            ..Samples::default()
        }
    }

    /// The borrowed view the algorithms read.
    pub fn view(&self) -> SamplesRef<'_> {
        SamplesRef {
            dimension: self.dimension,
            states: &self.states,
            actions: &self.actions,
            rewards: &self.rewards,
            next_states: &self.next_states,
            terminal: &self.terminal,
        }
    }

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
        self.view().state(i)
    }

    /// `x'_i`.
    pub fn next_state(&self, i: usize) -> &[f64] {
        self.view().next_state(i)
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
        self.view().check(actions)
    }
}

impl<'a> From<&'a Samples> for SamplesRef<'a> {
    fn from(samples: &'a Samples) -> Self {
        samples.view()
    }
}

/// A borrowed batch of transition samples (arrays owned elsewhere, e.g. by numpy): the form the
/// batch algorithms read. Same layout as [`Samples`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SamplesRef<'a> {
    /// State dimension `D`.
    pub dimension: usize,
    /// `x_i`, row-major.
    pub states: &'a [f64],
    /// `u_i` as action indices.
    pub actions: &'a [usize],
    /// `r_i`.
    pub rewards: &'a [f64],
    /// `x'_i`, row-major.
    pub next_states: &'a [f64],
    /// Whether `x'_i` is terminal (it then bootstraps 0).
    pub terminal: &'a [bool],
}

impl<'a> SamplesRef<'a> {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.actions.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.actions.is_empty()
    }

    /// `x_i`.
    pub fn state(&self, i: usize) -> &'a [f64] {
        &self.states[i * self.dimension..(i + 1) * self.dimension]
    }

    /// `x'_i`.
    pub fn next_state(&self, i: usize) -> &'a [f64] {
        &self.next_states[i * self.dimension..(i + 1) * self.dimension]
    }

    /// An owned copy.
    pub fn to_owned(&self) -> Samples {
        Samples {
            dimension: self.dimension,
            states: self.states.to_vec(),
            actions: self.actions.to_vec(),
            rewards: self.rewards.to_vec(),
            next_states: self.next_states.to_vec(),
            terminal: self.terminal.to_vec(),
        }
    }

    /// Checks the shapes and values against `actions` discrete actions: matching lengths, a
    /// dimension of at least 1, action indices below `actions`, finite numbers.
    pub fn check(&self, actions: usize) -> Result<()> {
        let n = self.len();
        let d = self.dimension;
        if d == 0 {
            return Err(Error::Shape("samples of dimension 0".into()));
        }
        if self.states.len() != n * d
            || self.next_states.len() != n * d
            || self.rewards.len() != n
            || self.terminal.len() != n
        {
            return Err(Error::Shape(format!(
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
                    "sample {i}: action {} out of range ({})",
                    self.actions[i],
                    crate::error::plural(actions, "action")
                )));
            }
            let finite = |values: &[f64]| values.iter().all(|v| v.is_finite());
            let bad = if !self.rewards[i].is_finite() {
                Some("its reward (rewards)")
            } else if !finite(self.state(i)) {
                Some("its state (states)")
            } else if !finite(self.next_state(i)) {
                Some("its next state (next_states)")
            } else {
                None
            };
            if let Some(what) = bad {
                return Err(Error::Format(format!("sample {i}: {what} is not finite")));
            }
        }
        Ok(())
    }
}

/// One recorded transition of a finite MDP (a row of a plant log).
///
/// States and actions are `u32` (a log's model has at most 2³² − 1 of each; the readers refuse
/// more), so that a row takes 32 bytes and a log in memory stays below twice its CSV text.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoggedTransition {
    /// The state `x_k`.
    pub state: u32,
    /// The action `u_k` applied in `state`.
    pub action: u32,
    /// The reward `r_{k+1}`.
    pub reward: f64,
    /// The state `x_{k+1}` reached.
    pub next_state: u32,
    /// `next_state` is terminal: nothing is learned beyond it and its value is 0.
    pub terminated: bool,
    /// The episode ends with this transition (always true when `terminated`; also true when the
    /// episode was cut without reaching a terminal state).
    pub episode_end: bool,
    /// The action applied in `next_state`, when it was recorded.
    pub next_action: Option<u32>,
}

impl LoggedTransition {
    /// The state `x_k` as an index.
    pub fn state_index(&self) -> usize {
        self.state as usize
    }

    /// The action `u_k` as an index.
    pub fn action_index(&self) -> usize {
        self.action as usize
    }

    /// The state `x_{k+1}` as an index.
    pub fn next_state_index(&self) -> usize {
        self.next_state as usize
    }

    /// The recorded action in `x_{k+1}` as an index.
    pub fn next_action_index(&self) -> Option<usize> {
        self.next_action.map(|u| u as usize)
    }
}

/// A trajectory as flat numbers: the closed-loop rollout of a learned policy that experiments
/// store and that the task criteria of the continuous systems judge.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct TrajectoryRecord {
    /// State dimension.
    pub dimension: usize,
    /// `x_0 … x_K`, row-major.
    pub states: Vec<f64>,
    /// `u_0 … u_{K−1}` as action values, row-major with `action_dimension` values each.
    pub actions: Vec<f64>,
    /// Coordinates per action (1 for a scalar input, 2 for the arm's torques).
    #[serde(default = "one")]
    pub action_dimension: usize,
    /// `r_1 … r_K`.
    pub rewards: Vec<f64>,
}

fn one() -> usize {
    1
}

impl TrajectoryRecord {
    /// The values of coordinate `i` of the actions, in step order (`u` itself for a scalar
    /// input).
    pub fn action_coordinate(&self, i: usize) -> Vec<f64> {
        let d = self.action_dimension.max(1);
        self.actions.iter().skip(i).step_by(d).copied().collect()
    }

    /// Number of steps (actions applied).
    pub fn steps(&self) -> usize {
        self.rewards.len()
    }

    /// The states `x_0 … x_K`, one slice each (none when the record is empty).
    pub fn state_rows(&self) -> impl Iterator<Item = &[f64]> {
        self.states.chunks_exact(self.dimension.max(1))
    }

    /// The last state (empty for an empty record).
    pub fn final_state(&self) -> &[f64] {
        &self.states[self.states.len().saturating_sub(self.dimension)..]
    }
}
