//! Monte Carlo sweeps: thousands of instances with sampled roads, roughness, speeds and
//! controller gains, run through a [`crate::sim::Backend`] in resumable batches, with
//! ISO 2631 statistics, exceedance probabilities, sensitivities and a report.
//!
//! - [`config`]: the `[sweep]` section ([`SweepConfig`]), whose schema is the config
//!   layer's (`crate::config::sweep_schema`); [`param_text`]: a parameter's spec as people
//!   read it; [`validate`]: its checks; [`config_file`]: a sweep config file read and
//!   checked ([`load`]).
//! - [`plan`]: the instance list, a pure function of the config (common random roads).
//! - [`runner`]: batches, part files, `--resume`, `--shard`; [`merge`]: shards → one run;
//!   [`fsio`]: atomic file writes.
//! - [`table`]: `instances.csv`; [`summary`], [`sensitivity`]: statistics;
//!   [`output`]: what is written ([`output::derive`]: summaries, exceedances,
//!   sensitivities); [`finished`]: a finished folder read back;
//!   [`number`]: numbers for people; [`parquet_table`]: the table as Apache Parquet (typed
//!   columns, the run's identity in its metadata);
//!   [`columns`]: which metric columns a table keeps (`[sweep.output]`); [`table_source`]: a
//!   table read column group by column group, whatever its format; [`table_check`]: whether
//!   a finished table is its run's; [`aggregate`]: the mergeable
//!   statistics each part carries; [`budget`]: the memory the statistics may hold;
//!   [`index_order`]: several shards' rows as one stream in index order (a k-way merge for
//!   merge's CSV join, the CSV export and the paired pass);
//!   [`paired_stream`]: paired differences beyond the budget. The report itself is
//!   `crate::report`.

pub mod aggregate;
pub mod budget;
pub mod columns;
pub mod config_file;
pub mod finished;
pub mod fsio;
pub mod identity;
pub mod index_order;
pub mod lock;
pub mod merge;
pub mod number;
pub mod output;
pub mod paired_stream;
pub mod param_text;
pub mod parquet_table;
pub mod plan;
pub mod runner;
pub mod sensitivity;
pub mod shard;
pub mod summary;
pub mod table;
pub mod table_check;
pub mod table_source;
pub mod units;
pub mod validate;

/// The `[sweep]` table's schema, owned by the config layer (which reads the whole file);
/// named `sweep::config` here, so the sweep's files read `super::config::SweepConfig`.
pub use crate::config::sweep_schema as config;
pub use config::{ParamSpec, Sampling, ScenarioSpec, SweepConfig};
pub use config_file::load;
pub use merge::merge_runs;
pub use plan::Plan;
pub use runner::{run_sweep, RunOptions, RunReport};
pub use shard::Shard;
