//! What the literature uses with each continuous system, and the toolbox's defaults built on
//! it: the discrete actions of the Q-based methods, the sampling time, the length of the test
//! trajectory, the step limit of a learning trial, the evaluation set of initial states, the
//! actions of optimistic planning and the task criterion a learned controller is judged by
//! (the [`task`](super::task) module says where each criterion's thresholds come from).

use super::task::{Goal, StateBound, TaskCriterion, TaskRule};
use super::{
    Acrobot, CarOnHill, CartPole, DcMotor, DoubleIntegrator, MountainCar, Pendulum, RobotArm,
};
use crate::data::VectorState;
use crate::mdp::ActionList;

/// The defaults of experiments, fits and learning runs on a continuous system.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct ContinuousPreset {
    /// The discrete actions of the Q-based methods.
    pub actions: ActionList,
    /// The sampling time `Ts` (s), for time axes.
    pub sampling_time: f64,
    /// Steps of the test trajectory from the test state (the motor's 0.8 s, the pendulum's 3 s).
    pub test_steps: usize,
    /// Steps of a learning trial before it is truncated.
    pub trial_steps: usize,
    /// Steps of the greedy rollouts that measure the return of a learned policy online.
    pub evaluation_steps: usize,
    /// The standard evaluation set of initial states, each as its coordinates
    /// ([`ContinuousPreset::evaluation_set`] gives them as the system's state type).
    pub evaluation_states: Vec<Vec<f64>>,
    /// Centres per dimension of the grid of online learners' triangular basis.
    pub triangular_centres: Vec<usize>,
    /// Centres per dimension of the online learners' RBF basis.
    pub rbf_centres: Vec<usize>,
    /// Centres per dimension of the triangular basis of fuzzy Q-iteration (`fit`).
    pub fit_triangular_centres: Vec<usize>,
    /// Centres per dimension of the RBF basis of LSPI (`fit`).
    pub fit_rbf_centres: Vec<usize>,
    /// The discrete actions of optimistic planning (Alg. 3.6): `{−u_max, 0, u_max}`, or the
    /// system's own finite actions.
    pub planning_actions: ActionList,
    /// A label with its unit for each state coordinate, for plots and messages.
    pub state_labels: Vec<&'static str>,
    /// What a controller of the system is for, judged on the rollout of a learned policy from
    /// the test state (settled, upright, at the top, balancing, at the goal).
    pub task: TaskCriterion,
    /// The factor of the online learners' `ε` after every trial, from `ε = 1`:
    /// [`EPSILON_DECAY`], or [`GREEDY_EPSILON_DECAY`] where the benchmark matrix measured the
    /// learners better with it (the pendulum and the mountain car; docs/algorithms.md,
    /// "Exploration of the online learners").
    pub epsilon_decay: f64,
    /// Steps of every rollout of cross-entropy policy search when the settings give none:
    /// `None` for the horizon formula of the search (`K = ⌈log_γ(ε_MC (1−γ)/‖ρ‖∞)⌉`), or a
    /// number where that `K` costs more than it brings (the robot arm: 300, the horizon its
    /// fits are judged on; docs/algorithms.md, "Cross-entropy on the robot arm").
    pub search_steps: Option<usize>,
    /// The ridge term of LSPI's LSTD-Q solves (`fit`) when the settings give none: 0, as
    /// Alg. 8.4 solves them, or [`LSPI_RIDGE`] where LSPI on the preset's RBFs oscillated
    /// without it (the double integrator; docs/algorithms.md, "LSPI on the double
    /// integrator").
    pub fit_ridge: f64,
}

/// The online learners' `ε` factor per trial on most systems: `ε = 0.995^100 ≈ 0.61` after
/// the default 100 trials, still mostly exploring.
pub const EPSILON_DECAY: f64 = 0.995;

/// The ridge term of LSPI's solves on the double integrator, and online LSPI's default (where
/// it keeps the early solves, with few samples, well posed). With ridge 0 offline
/// LSPI on the double integrator converged in 9 of 10 seeds on 9 × 9 RBFs and in none on
/// 15 × 9; with this ridge and 9 × 9 RBFs in 9 of 10 and 10 of 10 (seeds 0–9 and 100–109).
pub const LSPI_RIDGE: f64 = 1e-6;

/// The online learners' `ε` factor per trial on the pendulum and the mountain car:
/// `0.977^100 ≈ 0.097` after the default 100 trials, so the last trials act mostly greedily.
/// With [`EPSILON_DECAY`] no online learner swung the pendulum up; with this factor online
/// LSPI does in 9 of 10 seeds.
pub const GREEDY_EPSILON_DECAY: f64 = 0.977;

impl ContinuousPreset {
    /// The evaluation set as states of type `X` (each of the system's dimension).
    pub fn evaluation_set<X: VectorState>(&self) -> Vec<X> {
        self.evaluation_states
            .iter()
            .map(|x| X::from_slice(x))
            .collect()
    }
}

fn coordinates<X: VectorState>(states: Vec<X>) -> Vec<Vec<f64>> {
    states.iter().map(|x| x.as_slice().to_vec()).collect()
}

/// The criterion `name`: every bound holds at the end of a rollout of `steps` steps.
fn settled(name: &'static str, bounds: Vec<StateBound>, steps: usize) -> TaskCriterion {
    TaskCriterion::new(name, TaskRule::SettledAtEnd { bounds }, steps)
}

impl DcMotor {
    /// The DC motor's defaults: 5 actions in `[−10, 10]` V, the 0.8 s test trajectory,
    /// trials of 300 steps, the 45-state evaluation set, RBFs on the notes' 15 × 9 grid of
    /// Ex. 8.2 online and offline.
    pub fn preset(&self) -> ContinuousPreset {
        ContinuousPreset {
            actions: ActionList::scalars(vec![-10.0, -5.0, 0.0, 5.0, 10.0]),
            sampling_time: self.sampling_time,
            test_steps: DcMotor::TEST_STEPS,
            trial_steps: 300,
            evaluation_steps: 300,
            evaluation_states: coordinates(DcMotor::evaluation_states()),
            triangular_centres: vec![15, 15],
            // Online LSPI settles the motor in 10 of 10 seeds on it, 6 on 9 × 9 RBFs
            // (docs/algorithms.md, "Online LSPI on the DC motor").
            rbf_centres: vec![15, 9],
            fit_triangular_centres: vec![41, 21],
            fit_rbf_centres: vec![15, 9],
            planning_actions: ActionList::scalars(vec![-self.max_voltage, 0.0, self.max_voltage]),
            epsilon_decay: EPSILON_DECAY,
            search_steps: None,
            fit_ridge: 0.0,
            state_labels: vec!["α (rad)", "α̇ (rad/s)"],
            // Settled near 0 at the end of the 1.5 s rollout; the fuzzy-QI reference ends at
            // (0.10, 0.007).
            task: settled(
                "settled near 0",
                vec![
                    StateBound::new(0, "α", "rad", 0.15),
                    StateBound::new(1, "α̇", "rad/s", 0.5),
                ],
                300,
            ),
        }
    }
}

impl Pendulum {
    /// The pendulum's defaults: 3 actions in `[−3, 3]` V, 3 s test trajectories and trials of
    /// 600 steps (a swing-up takes about 2 s), the 28-state evaluation set.
    pub fn preset(&self) -> ContinuousPreset {
        ContinuousPreset {
            actions: ActionList::scalars(vec![-self.max_voltage, 0.0, self.max_voltage]),
            sampling_time: self.sampling_time,
            test_steps: 600,
            trial_steps: 600,
            evaluation_steps: 600,
            evaluation_states: coordinates(Pendulum::evaluation_states()),
            triangular_centres: vec![21, 21],
            rbf_centres: vec![11, 11],
            fit_triangular_centres: vec![41, 21],
            fit_rbf_centres: vec![15, 9],
            planning_actions: ActionList::scalars(vec![-self.max_voltage, 0.0, self.max_voltage]),
            epsilon_decay: GREEDY_EPSILON_DECAY,
            search_steps: None,
            fit_ridge: 0.0,
            state_labels: vec!["α (rad)", "α̇ (rad/s)"],
            // Upright (α = 0) and slow at every step of the last second of the 3 s rollout; the
            // fuzzy-QI reference ends at (−0.22, 0.05).
            task: TaskCriterion::new(
                "upright and slow over the last second",
                TaskRule::HeldOver {
                    window: ((1.0 / self.sampling_time).round() as usize).max(1),
                    seconds: 1.0,
                    bounds: vec![
                        StateBound::new(0, "α", "rad", 0.3).wrapped(),
                        StateBound::new(1, "α̇", "rad/s", 2.0),
                    ],
                },
                600,
            ),
        }
    }
}

impl CarOnHill {
    /// The car's defaults: the two forces `{−4, 4}` (Ernst et al. 2005), trajectories and trials
    /// of 100 steps (10 s; from the bottom the top takes 19), Ernst et al.'s 289 evaluation
    /// states, online bases of 17 × 17 triangles (the evaluation grid) and 9 × 9 RBFs, and the
    /// same two forces for optimistic planning.
    pub fn preset(&self) -> ContinuousPreset {
        ContinuousPreset {
            actions: ActionList::scalars(vec![-self.max_force, self.max_force]),
            sampling_time: self.sampling_time,
            test_steps: 100,
            trial_steps: 100,
            evaluation_steps: 100,
            evaluation_states: coordinates(CarOnHill::evaluation_states()),
            triangular_centres: vec![17, 17],
            rbf_centres: vec![9, 9],
            fit_triangular_centres: vec![41, 21],
            fit_rbf_centres: vec![15, 9],
            planning_actions: ActionList::scalars(vec![-self.max_force, self.max_force]),
            epsilon_decay: EPSILON_DECAY,
            search_steps: None,
            fit_ridge: 0.0,
            state_labels: vec!["p (m)", "s (m/s)"],
            task: TaskCriterion::new(
                "reaches the top",
                TaskRule::Reward {
                    reward: 1.0,
                    within: 100,
                },
                100,
            ),
        }
    }
}

/// The states of a grid: every combination of one value per coordinate.
fn grid(levels: &[&[f64]]) -> Vec<Vec<f64>> {
    levels.iter().fold(vec![Vec::new()], |states, values| {
        states
            .iter()
            .flat_map(|x| {
                values.iter().map(move |&v| {
                    let mut next = x.clone();
                    next.push(v);
                    next
                })
            })
            .collect()
    })
}

impl MountainCar {
    /// The mountain car's defaults: Gymnasium's three pushes, episodes of its 200-step time
    /// limit, an evaluation set of 5 starts at rest spanning Gymnasium's initial positions
    /// `[−0.6, −0.4]`; the sampling time is one step (Gymnasium gives the car no time unit).
    /// Online RBFs on a 15 × 15 grid (a documented search, docs/algorithms.md: online LSPI
    /// reaches the reference with it, not with 9 × 9 or 11 × 11).
    pub fn preset(&self) -> ContinuousPreset {
        ContinuousPreset {
            actions: ActionList::scalars(MountainCar::ACTIONS.to_vec()),
            sampling_time: 1.0,
            test_steps: MountainCar::TIME_LIMIT,
            trial_steps: MountainCar::TIME_LIMIT,
            evaluation_steps: MountainCar::TIME_LIMIT,
            evaluation_states: grid(&[&[-0.6, -0.55, -0.5, -0.45, -0.4], &[0.0]]),
            triangular_centres: vec![15, 15],
            rbf_centres: vec![15, 15],
            fit_triangular_centres: vec![41, 21],
            fit_rbf_centres: vec![15, 9],
            planning_actions: ActionList::scalars(MountainCar::ACTIONS.to_vec()),
            epsilon_decay: GREEDY_EPSILON_DECAY,
            search_steps: None,
            fit_ridge: 0.0,
            state_labels: vec!["p", "v"],
            task: TaskCriterion::new(
                "reaches the goal",
                TaskRule::ReachesGoal {
                    goal: Goal::AtLeast(vec![
                        (0, "p", self.goal_position),
                        (1, "v", self.goal_velocity),
                    ]),
                    within: MountainCar::TIME_LIMIT,
                },
                MountainCar::TIME_LIMIT,
            ),
        }
    }
}

impl CartPole {
    /// The cart-pole's defaults: Gymnasium's two forces `±10 N`, episodes of its 500-step time
    /// limit, an evaluation set of the 81 states with every coordinate in `{−0.05, 0, 0.05}`
    /// (the corners and centre of Gymnasium's initial box), grids of 7 triangles per coordinate,
    /// and of 4 RBFs online and 5 for LSPI.
    pub fn preset(&self) -> ContinuousPreset {
        let levels: &[f64] = &[-0.05, 0.0, 0.05];
        ContinuousPreset {
            actions: ActionList::scalars(self.gymnasium_actions()),
            sampling_time: self.tau,
            test_steps: CartPole::TIME_LIMIT,
            trial_steps: CartPole::TIME_LIMIT,
            evaluation_steps: CartPole::TIME_LIMIT,
            evaluation_states: grid(&[levels, levels, levels, levels]),
            triangular_centres: vec![7; 4],
            // Online LSPI balances in 18 of 20 seeds on 4⁴ RBFs, 10 on 5⁴, and 7 times faster
            // (docs/algorithms.md, "Bases of the 4-D systems").
            rbf_centres: vec![4; 4],
            fit_triangular_centres: vec![7; 4],
            fit_rbf_centres: vec![5; 4],
            planning_actions: ActionList::scalars(self.gymnasium_actions()),
            epsilon_decay: EPSILON_DECAY,
            search_steps: None,
            fit_ridge: 0.0,
            state_labels: vec!["x (m)", "ẋ (m/s)", "θ (rad)", "θ̇ (rad/s)"],
            task: TaskCriterion::new(
                "balances 500 steps",
                TaskRule::Survives {
                    steps: CartPole::TIME_LIMIT,
                    failure: vec![
                        StateBound::new(0, "x", "m", self.x_threshold),
                        StateBound::new(2, "θ", "rad", self.theta_threshold),
                    ],
                },
                CartPole::TIME_LIMIT,
            ),
        }
    }
}

impl Acrobot {
    /// The acrobot's defaults: Gymnasium's torques `{−1, 0, 1}`, episodes of its 500-step
    /// time limit, an evaluation set of the 81 states with every coordinate in
    /// `{−0.1, 0, 0.1}` (the corners and centre of Gymnasium's initial box), grids of 7
    /// triangles per coordinate, 4 RBFs for the online learners and 3 for LSPI (5 took about
    /// 12 and 150 times longer, for 2 more of 10 seeds at the goal online and none offline;
    /// docs/algorithms.md, "Bases of the 4-D systems").
    pub fn preset(&self) -> ContinuousPreset {
        let levels: &[f64] = &[-0.1, 0.0, 0.1];
        ContinuousPreset {
            actions: ActionList::scalars(Acrobot::ACTIONS.to_vec()),
            sampling_time: self.dt,
            test_steps: Acrobot::TIME_LIMIT,
            trial_steps: Acrobot::TIME_LIMIT,
            evaluation_steps: Acrobot::TIME_LIMIT,
            evaluation_states: grid(&[levels, levels, levels, levels]),
            triangular_centres: vec![7; 4],
            rbf_centres: vec![4; 4],
            fit_triangular_centres: vec![7; 4],
            fit_rbf_centres: vec![3; 4],
            planning_actions: ActionList::scalars(Acrobot::ACTIONS.to_vec()),
            epsilon_decay: EPSILON_DECAY,
            search_steps: None,
            fit_ridge: 0.0,
            state_labels: vec!["θ₁ (rad)", "θ₂ (rad)", "θ̇₁ (rad/s)", "θ̇₂ (rad/s)"],
            task: TaskCriterion::new(
                "swings the tip above the bar",
                TaskRule::ReachesGoal {
                    goal: Goal::TipAbove { height: 1.0 },
                    within: Acrobot::TIME_LIMIT,
                },
                Acrobot::TIME_LIMIT,
            ),
        }
    }
}

impl DoubleIntegrator {
    /// The double integrator's defaults: the inputs `{−u_max, 0, u_max}`, 10 s trajectories
    /// and trials (100 steps), its 25-state evaluation grid, 15 × 15 triangles and 9 × 9 RBFs,
    /// and for LSPI 9 × 9 RBFs with the ridge [`LSPI_RIDGE`] (a documented search: with 15 × 9
    /// and no ridge it never converged).
    pub fn preset(&self) -> ContinuousPreset {
        let bang = vec![-self.max_input, 0.0, self.max_input];
        ContinuousPreset {
            actions: ActionList::scalars(bang.clone()),
            sampling_time: self.sampling_time,
            test_steps: 100,
            trial_steps: 100,
            evaluation_steps: 100,
            evaluation_states: coordinates(self.evaluation_states()),
            triangular_centres: vec![15, 15],
            rbf_centres: vec![9, 9],
            fit_triangular_centres: vec![41, 21],
            fit_rbf_centres: vec![9, 9],
            planning_actions: ActionList::scalars(bang),
            epsilon_decay: EPSILON_DECAY,
            search_steps: None,
            fit_ridge: LSPI_RIDGE,
            state_labels: vec!["p", "v"],
            // 10% of the position range; half the velocity change of one full input step.
            task: settled(
                "settled near 0",
                vec![
                    StateBound::new(0, "p", "", 0.1 * self.max_position),
                    StateBound::new(1, "v", "", 0.5 * self.sampling_time * self.max_input),
                ],
                100,
            ),
        }
    }
}

impl RobotArm {
    /// The arm's defaults: the 9 torque pairs `{−τ₁,max, 0, τ₁,max} × {−τ₂,max, 0, τ₂,max}`
    /// (the companion toolbox's discretization), 5 s test trajectories and trials (100 steps),
    /// the toolbox's 49 initial states at rest, grids of 7 triangles and 3 RBFs per
    /// coordinate (729 LSPI parameters over the 9 actions, a fit of seconds), the same 9
    /// pairs for optimistic planning.
    pub fn preset(&self) -> ContinuousPreset {
        let [t1, t2] = self.max_torque;
        let pairs: Vec<[f64; 2]> = [-t1, 0.0, t1]
            .iter()
            .flat_map(|&a| [-t2, 0.0, t2].map(|b| [a, b]))
            .collect();
        ContinuousPreset {
            actions: ActionList::of(&pairs),
            sampling_time: self.sampling_time,
            test_steps: 100,
            trial_steps: 100,
            evaluation_steps: 100,
            evaluation_states: coordinates(RobotArm::evaluation_states()),
            triangular_centres: vec![7; 4],
            rbf_centres: vec![3; 4],
            fit_triangular_centres: vec![7; 4],
            fit_rbf_centres: vec![3; 4],
            planning_actions: ActionList::of(&pairs),
            epsilon_decay: EPSILON_DECAY,
            search_steps: Some(300),
            fit_ridge: 0.0,
            state_labels: vec!["α₁ (rad)", "α̇₁ (rad/s)", "α₂ (rad)", "α̇₂ (rad/s)"],
            // The motor's bounds per joint, at the end of the 5 s rollout.
            task: settled(
                "settled at rest at 0",
                vec![
                    StateBound::new(0, "α₁", "rad", 0.15).wrapped(),
                    StateBound::new(1, "α̇₁", "rad/s", 0.5),
                    StateBound::new(2, "α₂", "rad", 0.15).wrapped(),
                    StateBound::new(3, "α̇₂", "rad/s", 0.5),
                ],
                100,
            ),
        }
    }
}
