//! (being written)

pub mod merge_cmd;
pub mod run_cmd;
