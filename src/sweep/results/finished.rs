//! A finished run folder read back: its config (from `run.json`), where its instance
//! table is (`instances.csv`, `instances/` or `instances.parquet`), its aggregates
//! (`aggregates.json`) and manifest (`manifest.json`), for whatever is derived from a run
//! after it was computed (the report, `ridesweep report DIR`). Reading integrates nothing
//! and holds no row: the rows are read by `output::derive`, within the memory budget.

use std::path::{Path, PathBuf};

use super::aggregate::{Aggregates, Aggregator, AGG_FILE};
use super::output::FinishInfo;
use crate::config::Config;
use crate::error::{Error, Result};
use crate::sim::BackendInfo;
use crate::sweep::config::SweepConfig;
use crate::sweep::identity::{read_identity, Counts, Timings};
use crate::sweep::planning::plan::Plan;
use crate::sweep::shard::Shard;
use crate::sweep::tables::table::Record;
use crate::sweep::tables::table_source::TableSource;

/// What is read of `manifest.json`: everything but its config, which JSON cannot hold
/// exactly (±∞ are written as null; the config is read from `run.json`).
#[derive(Clone, Debug, serde::Deserialize)]
pub struct ManifestFacts {
    /// Git commit of the build that computed the run, or `unknown`.
    pub git_commit: String,
    /// Shards in the folder.
    pub shards: Vec<Shard>,
    /// Backends that computed the instances.
    pub backends: Vec<BackendInfo>,
    /// Counts.
    pub counts: Counts,
    /// Timings.
    pub timings: Timings,
}

/// A finished run: everything its outputs are derived from.
pub struct FinishedRun {
    /// The folder.
    pub dir: PathBuf,
    /// The configuration the run was made from (`run.json`, exact TOML form).
    pub cfg: Config,
    /// Its sweep section.
    pub sw: SweepConfig,
    /// The instance list (a pure function of the config).
    pub plan: Plan,
    /// The instance table.
    pub table: TableSource,
    /// Its aggregates.
    pub aggs: Aggregates,
    /// The manifest written when the computation completed.
    pub manifest: ManifestFacts,
}

fn input_err(file: &Path, msg: impl Into<String>) -> Error {
    Error::Input {
        file: file.to_path_buf(),
        line: None,
        message: msg.into(),
    }
}

/// Refuses a table whose rows are not the instances of the run.json's plan: an index past
/// the plan's end, or a row whose scenario is not the one the plan puts at its index (a
/// run.json edited to another scenario would otherwise report n = 0 and drop the rows).
pub fn check_rows_match(table: &Path, plan: &Plan, records: &[Record]) -> Result<()> {
    for r in records {
        if r.index >= plan.len() {
            return Err(input_err(
                table,
                format!(
                    "instance {} is past the end of run.json's plan ({} instances): the table \
                     and run.json are of different runs",
                    r.index,
                    plan.len()
                ),
            ));
        }
        let expected = &plan.scenarios[plan.split(r.index).1].name;
        if &r.scenario != expected {
            return Err(input_err(
                table,
                format!(
                    "instance {} is of scenario `{}`, run.json's plan puts `{expected}` there: \
                     the table and run.json are of different runs",
                    r.index, r.scenario
                ),
            ));
        }
    }
    Ok(())
}

/// The aggregates of `table` counted again from its rows (a folder of an earlier version,
/// or whose aggregates are not this run's), checking that its rows are the plan's.
fn recount(agg: &Aggregator, plan: &Plan, table: &TableSource) -> Result<Aggregates> {
    let mut a = agg.empty();
    let all = table.layout()?;
    let mut first_err = None;
    table.for_each(&all, &mut |r| {
        if first_err.is_none() {
            if let Err(e) = check_rows_match(&table.path(), plan, std::slice::from_ref(&r)) {
                first_err = Some(e);
            }
        }
        if r.index < plan.len() {
            let s = plan.split(r.index).1;
            agg.add(
                &mut a,
                s,
                r.metrics.as_ref().map(|m| m as &super::summary::MetricRow),
            );
        }
        Ok(())
    })?;
    match first_err {
        Some(e) => Err(e),
        None => Ok(a),
    }
}

impl FinishedRun {
    /// Reads the finished run in `dir`; refuses a folder that is not a ridesweep run, is
    /// not finished (no `manifest.json`) or lacks its `instances.csv` (the committed
    /// studies leave it out: regenerate them with the command in results/README).
    pub fn load(dir: &Path) -> Result<Self> {
        let id = read_identity(dir)?
            .ok_or_else(|| input_err(dir, "not a ridesweep run folder (run.json missing)"))?;
        let mpath = dir.join("manifest.json");
        if !mpath.exists() {
            return Err(input_err(
                dir,
                "the run is not finished (no manifest.json); finish it with `ridesweep run CONFIG --out DIR --resume`",
            ));
        }
        let text = std::fs::read_to_string(&mpath).map_err(|e| Error::io(&mpath, e))?;
        let manifest: ManifestFacts = serde_json::from_str(&text).map_err(|e| Error::Input {
            file: mpath.clone(),
            line: Some(e.line()),
            message: format!("not a ridesweep manifest: {e}"),
        })?;
        let Some(table) = TableSource::of_run(dir)? else {
            return Err(input_err(
                &dir.join("instances.csv"),
                "missing: the report is derived from the instance table (committed studies \
                 leave it out; regenerate the study with its command in README.md)",
            ));
        };
        let cfg = id.config()?;
        let sw = cfg
            .sweep
            .clone()
            .ok_or_else(|| input_err(&dir.join("run.json"), "its config has no [sweep] section"))?;
        let plan = Plan::new(&cfg, &sw)?;
        // Another run's part, a part twice, a row over another: refused, not summarised.
        crate::sweep::tables::table_check::check_table(
            &table,
            &crate::sweep::tables::table_check::Expected {
                id: &id,
                shards: &manifest.shards,
                precision: sw.output.metric_precision,
            },
        )?;
        let layout = table.layout()?;
        let agg = Aggregator::new(&cfg, &sw, &plan, layout);
        let aggs = match Aggregates::read(&dir.join(AGG_FILE), &agg.empty()) {
            Ok(a) => a,
            // A folder of an earlier version (or whose aggregates are not this run's):
            // counted again from the table, checking that its rows are the plan's.
            Err(_) => recount(&agg, &plan, &table)?,
        };
        let rows = table.rows_known()?.unwrap_or(aggs.rows());
        for n in [rows, aggs.rows()] {
            if n != manifest.counts.here {
                return Err(input_err(
                    &table.path(),
                    format!("holds {n} instances, its manifest {}", manifest.counts.here),
                ));
            }
        }
        Ok(FinishedRun {
            dir: dir.to_path_buf(),
            cfg,
            sw,
            plan,
            table,
            aggs,
            manifest,
        })
    }

    /// What the run's commands knew about how the table came to be, from its manifest.
    pub fn info(&self) -> FinishInfo {
        let m = &self.manifest;
        FinishInfo {
            shards: m.shards.clone(),
            backends: m.backends.clone(),
            wall_s: m.timings.wall_s,
            compute_s: m.timings.compute_s,
            instances_computed: m.timings.instances_computed,
            batches_computed: m.timings.batches_computed,
            batches_resumed: m.timings.batches_resumed,
            total_instances: m.counts.total,
        }
    }
}
