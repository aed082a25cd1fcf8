//! The command line's integration tests, in one test binary: each file of this folder is a
//! module (`cargo test -p rlcontrol-cli --test cli robustness_cli::` runs one). One binary
//! links the CLI's dependencies once instead of once per file.

mod support;

mod cli;
mod interrupt_cli;
mod learning_cli;
mod module_cycles;
mod neural_cli;
mod report_page;
mod robot_arm_cli;
mod robustness_cli;
mod sweep_cli;
