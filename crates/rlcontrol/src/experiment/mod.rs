//! Experiments (SPEC §10): an experiment file names a system, a learner with its settings,
//! the number of runs and trials and a master seed; [`run_experiment`] runs the seeded runs in
//! parallel and returns per-trial curves of `‖Q − Q*‖∞`, the number of states with a
//! non-optimal greedy action, the return and the steps, with the mean and 95% confidence
//! interval across runs.

mod algorithm;
mod config;
mod control;
mod runner;

pub use algorithm::{TABULAR_ALGORITHMS, TabularAlgorithm};
pub use config::{ExperimentConfig, OutputConfig, PlotFormat, parse_toml};
pub use control::{
    ControlExperimentConfig, ControlResult, ControlRun, OnlineAlgorithm, ReferenceSpec,
    TrajectoryRecord, run_control_experiment,
};
pub use runner::{
    ExperimentResult, METRICS, OPTIMAL_ACTION_TOLERANCE, Optimality, RunCurves, run_experiment,
};
