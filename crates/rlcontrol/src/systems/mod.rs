//! The built-in problems: finite MDPs (cleaning robot, gridworld, forest, random)
//! and continuous-state systems (DC motor, pendulum swing-up, car on the hill, Gymnasium's
//! mountain car, cart-pole and acrobot, the two-link robot arm, double integrators), plus the
//! catalog that builds them from `name:key=value,...` specifications,
//! [`ContinuousSystem`], the one type of the continuous ones in the catalog,
//! [`AnyVectorEnvironment`], copies of any of them stepped together, built with
//! [`VectorOptions`] (first states chosen by [`InitialChoice`]), and each continuous system's
//! [`TaskCriterion`] (settled, upright, at the top, balancing, at the goal), judged on a
//! closed-loop rollout.

mod acrobot;
mod car_on_hill;
mod cart_pole;
mod catalog;
mod cleaning_robot;
mod continuous;
mod dc_motor;
mod discrete_double_integrator;
mod double_integrator;
mod forest;
mod gridworld;
mod initial_choice;
mod mountain_car;
mod pendulum;
mod presets;
mod random_mdp;
mod robot_arm;
mod task;
mod vector_environments;
#[cfg(test)]
mod vector_environments_tests;

pub use acrobot::{Acrobot, AcrobotState};
pub use car_on_hill::{CarOnHill, CarState, OptimalReturn};
pub use cart_pole::{CartPole, CartPoleIntegrator, CartPoleState};
pub use catalog::{
    BuiltSystem, Parameter, SYSTEMS, SystemInfo, SystemKind, build_system, continuous_names,
    gridworld_map, system_info,
};
pub use cleaning_robot::{
    CLEANING_ROBOT_GAMMA, cleaning_robot, stochastic_cleaning_robot, stochastic_cleaning_robot_with,
};
pub use continuous::ContinuousSystem;
pub use dc_motor::{DcMotor, Lqr, MotorState};
pub use discrete_double_integrator::DiscreteDoubleIntegrator;
pub use double_integrator::{DoubleIntegrator, IntegratorState};
pub use forest::{FOREST_DEFAULTS, forest};
pub use gridworld::{DYNA_MAZE, GRIDWORLD_GAMMA, Gridworld};
pub use initial_choice::{InitialChoice, UnknownInitialChoice};
pub use mountain_car::{MountainCar, MountainCarState};
pub use pendulum::{Pendulum, PendulumState, wrap_angle};
pub use presets::{ContinuousPreset, EPSILON_DECAY, GREEDY_EPSILON_DECAY, LSPI_RIDGE};
pub use random_mdp::{BLOCK, random_mdp};
pub use robot_arm::{ArmState, RobotArm};
pub use task::{Goal, StateBound, TaskCriterion, TaskOutcome, TaskRule};
pub use vector_environments::{AnyVectorEnvironment, VectorOptions};
