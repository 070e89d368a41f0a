//! What is derived from an instance table: its statistics, the result files, and a
//! finished folder read back. Imports the planning and table stages, never the run.
//!
//! - [`aggregate`]: the mergeable statistics each part carries.
//! - [`budget`]: the memory the statistics may hold.
//! - [`summary`], [`sensitivity`]: statistics.
//! - [`paired_stream`]: paired differences beyond the budget.
//! - [`output`]: what is written ([`output::derive`]: summaries, exceedances,
//!   sensitivities).
//! - [`finished`]: a finished folder read back (for the report).

pub mod aggregate;
pub mod budget;
pub mod finished;
pub mod output;
pub mod paired_stream;
pub mod sensitivity;
pub mod summary;
