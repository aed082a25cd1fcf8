//! Tabular value functions: [`QTable`], greedy policies, `V` from `Q`.

mod q_table;

pub use q_table::QTable;
