//! What the literature uses with each continuous system, and the toolbox's defaults built on
//! it: the discrete actions of the Q-based methods, the sampling time, the length of the test
//! trajectory, the step limit of a learning trial, the evaluation set of initial states and
//! the actions of optimistic planning.

use super::{DcMotor, Pendulum};

/// The defaults of experiments, fits and learning runs on a continuous system with a 2-D state.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct ContinuousPreset {
    /// The discrete actions of the Q-based methods.
    pub actions: Vec<f64>,
    /// The sampling time `Ts` (s), for time axes.
    pub sampling_time: f64,
    /// Steps of the test trajectory from the test state (the motor's 0.8 s, the pendulum's 3 s).
    pub test_steps: usize,
    /// Steps of a learning trial before it is truncated.
    pub trial_steps: usize,
    /// Steps of the greedy rollouts that measure the return of a learned policy online.
    pub evaluation_steps: usize,
    /// The standard evaluation set of initial states.
    pub evaluation_states: Vec<[f64; 2]>,
    /// Centres per dimension of the grid of online learners' triangular basis.
    pub triangular_centres: Vec<usize>,
    /// Centres per dimension of the online learners' RBF basis.
    pub rbf_centres: Vec<usize>,
    /// The discrete actions of optimistic planning (Alg. 3.6): `{−u_max, 0, u_max}`.
    pub planning_actions: Vec<f64>,
}

impl DcMotor {
    /// The DC motor's defaults: 5 actions in `[−10, 10]` V, the 0.8 s test trajectory,
    /// trials of 300 steps, the 45-state evaluation set.
    pub fn preset(&self) -> ContinuousPreset {
        ContinuousPreset {
            actions: vec![-10.0, -5.0, 0.0, 5.0, 10.0],
            sampling_time: self.sampling_time,
            test_steps: DcMotor::TEST_STEPS,
            trial_steps: 300,
            evaluation_steps: 300,
            evaluation_states: DcMotor::evaluation_states(),
            triangular_centres: vec![15, 15],
            rbf_centres: vec![9, 9],
            planning_actions: vec![-self.max_voltage, 0.0, self.max_voltage],
        }
    }
}

impl Pendulum {
    /// The pendulum's defaults: 3 actions in `[−3, 3]` V, 3 s test trajectories and trials of
    /// 600 steps (a swing-up takes about 2 s), the 28-state evaluation set.
    pub fn preset(&self) -> ContinuousPreset {
        ContinuousPreset {
            actions: vec![-self.max_voltage, 0.0, self.max_voltage],
            sampling_time: self.sampling_time,
            test_steps: 600,
            trial_steps: 600,
            evaluation_steps: 600,
            evaluation_states: Pendulum::evaluation_states(),
            triangular_centres: vec![21, 21],
            rbf_centres: vec![11, 11],
            planning_actions: vec![-self.max_voltage, 0.0, self.max_voltage],
        }
    }
}
