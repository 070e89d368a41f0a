//! Monte Carlo sweeps: thousands of instances with sampled roads, roughness, speeds and
//! controller gains, run through a [`crate::sim::Backend`] in resumable batches, with
//! ISO 2631 statistics, exceedance probabilities, sensitivities and a report.
//!
//! In four stages, each a folder that imports only the stages before it (ARCHITECTURE.md's
//! layer table): [`planning`] (the config checked, the instance list), [`tables`] (the
//! instance table, CSV or Parquet), [`results`] (statistics and the files derived from a
//! table), [`run`] (batches, resume, shards, merge). Each stage's doc comment lists its
//! files; their paths of before the stages (`sweep::plan`, `sweep::table_source`, …) are
//! re-exported here. The files here are the ones the stages share:
//!
//! - [`config`]: the `[sweep]` section ([`SweepConfig`]), whose schema is the config
//!   layer's (`crate::config::sweep_schema`).
//! - [`fsio`]: atomic file writes.
//! - [`identity`]: what identifies a run's folder (`run.json`), and its manifest.
//! - [`shard`]: `--shard K/N`, which instances one machine runs.
//! - [`number`]: numbers for people; [`units`]: a metric's unit and categories.
//!
//! The report itself is `crate::report`.

pub mod fsio;
pub mod identity;
pub mod number;
pub mod planning;
pub mod results;
pub mod run;
pub mod shard;
pub mod tables;
pub mod units;

// The stages' files by the paths they had before the stages, which the other folders use.
pub use planning::{columns, config_file, param_text, plan, validate};
pub use results::{aggregate, budget, finished, output, paired_stream, sensitivity, summary};
pub use run::{lock, merge, runner};
pub use tables::{index_order, parquet_table, table, table_check, table_source};

/// The `[sweep]` table's schema, owned by the config layer (which reads the whole file);
/// named `sweep::config` here, so the sweep's files read `crate::sweep::config::SweepConfig`.
pub use crate::config::sweep_schema as config;
pub use config::{ParamSpec, Sampling, ScenarioSpec, SweepConfig};
pub use planning::config_file::load;
pub use planning::plan::Plan;
pub use run::merge::merge_runs;
pub use run::runner::{run_sweep, RunOptions, RunReport};
pub use shard::Shard;
