//! One module per subcommand.

pub mod export;
pub mod list;
pub mod plan;
pub mod reproduce;
pub mod solve;
