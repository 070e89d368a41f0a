//! Monte Carlo sweeps: thousands of instances with sampled roads, roughness, speeds and
//! controller gains, run through a [`crate::sim::Backend`] in resumable batches, with
//! ISO 2631 statistics, exceedance probabilities, sensitivities and a report.
//!
//! - [`config`]: the `[sweep]` section ([`SweepConfig`]); [`validate`]: its checks.
//! - [`plan`]: the instance list, a pure function of the config (common random roads).
//! - [`runner`]: batches, part files, `--resume`, `--shard`; [`merge`]: shards → one run.
//! - [`table`]: `instances.csv`; [`summary`], [`sensitivity`]: statistics;
//!   [`output`], [`report`], [`grid_report`], [`paper`], [`plots`]: what is written.

pub mod config;
pub mod fsio;
pub mod grid_report;
pub mod identity;
pub mod lock;
pub mod merge;
pub mod output;
pub mod paper;
pub mod plan;
pub mod plots;
pub mod report;
pub mod runner;
pub mod sensitivity;
pub mod shard;
pub mod stability;
pub mod summary;
pub mod table;
pub mod units;
pub mod validate;

pub use config::{ParamSpec, Sampling, ScenarioSpec, SweepConfig};
pub use merge::merge_runs;
pub use plan::Plan;
pub use runner::{run_sweep, RunOptions, RunReport};
pub use shard::Shard;

use std::path::Path;

use crate::config::{key_line, parse_config, Config};
use crate::error::{Error, Result};

/// Reads a config file with a `[sweep]` section, validates both, and returns them.
/// `instances` overrides `sweep.instances` (the `--instances` option). Errors name the
/// file, the dotted key and its line.
pub fn load(path: &Path, instances: Option<u64>) -> Result<(Config, SweepConfig)> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let mut cfg = parse_config(&text, path)?;
    let mut sw = cfg.sweep.clone().ok_or_else(|| Error::Config {
        file: path.to_path_buf(),
        key: "sweep".into(),
        line: None,
        message:
            "no [sweep] section: nothing to sweep (see docs/slurm.md and configs/study_*.toml)"
                .into(),
    })?;
    if let Some(n) = instances {
        sw.instances = Some(n);
    }
    validate::validate_sweep(&cfg, &sw).map_err(|e| match e {
        Error::InvalidParameter { key, message } => Error::Config {
            file: path.to_path_buf(),
            line: key_line(&text, &key),
            key,
            message,
        },
        other => other,
    })?;
    cfg.sweep = Some(sw.clone());
    Ok((cfg, sw))
}
