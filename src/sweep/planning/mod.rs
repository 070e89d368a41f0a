//! What a sweep is before anything runs: its config read and checked, and the list of
//! instances it runs. The first stage of the sweep: it imports no other stage.
//!
//! - [`config_file`]: a sweep config file read and checked ([`crate::sweep::load`]).
//! - [`validate`]: the `[sweep]` section's checks against the rest of the file.
//! - [`param_text`]: a parameter's spec as people read it.
//! - [`columns`]: which metric columns a table keeps (`[sweep.output]`), and which the rest
//!   of the run reads, checked before anything runs.
//! - [`plan`]: the instance list, a pure function of the config (common random roads).

pub mod columns;
pub mod config_file;
pub mod param_text;
pub mod plan;
pub mod validate;
