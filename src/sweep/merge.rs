//! `ridesweep merge`: the folders of shards 1/N … N/N of one run joined into the folder
//! the unsharded run would have written — the same `instances.csv` byte for byte (rows are
//! kept verbatim and put back in index order) and every statistic recomputed from it.

use std::path::{Path, PathBuf};

use super::fsio::{create_dir, write_atomic};
use super::identity::{read_identity, write_identity, RunIdentity, Timings};
use super::lock::FolderLock;
use super::output::{finish, FinishInfo};
use super::plan::Plan;
use super::shard::Shard;
use super::table::{header, read_table};
use crate::error::{Error, Result};

/// What a merge needs of a shard's manifest (its config is read from run.json, which
/// keeps ±∞ that the manifest's JSON cannot).
#[derive(serde::Deserialize)]
struct ShardManifest {
    backends: Vec<crate::sim::BackendInfo>,
    timings: Timings,
}

fn input_err(dir: &Path, msg: impl Into<String>) -> Error {
    Error::Input {
        file: dir.to_path_buf(),
        line: None,
        message: msg.into(),
    }
}

/// A shard folder as merge reads it.
type ShardFolder = (PathBuf, RunIdentity, ShardManifest);

/// Merges the complete shard folders `dirs` into `out` (which must be new or empty).
/// Returns the number of instances.
pub fn merge_runs(dirs: &[PathBuf], out: &Path) -> Result<u64> {
    if dirs.is_empty() {
        return Err(Error::Other("merge: no shard folders given".into()));
    }
    let shards = dirs
        .iter()
        .map(|d| read_shard(d))
        .collect::<Result<Vec<_>>>()?;
    check_shards(&shards)?;
    if out.exists()
        && std::fs::read_dir(out)
            .map_err(|e| Error::io(out, e))?
            .count()
            > 0
    {
        return Err(Error::Other(format!(
            "{}: is not empty; merge writes only into a new or empty folder (nothing was overwritten)",
            out.display()
        )));
    }
    let rows = gather_rows(&shards)?;
    let first = shards[0].1.clone();
    let cfg = first.config()?;
    let sw = cfg
        .sweep
        .clone()
        .ok_or_else(|| Error::Other("merge: the run's config has no [sweep] section".into()))?;
    let plan = Plan::new(&cfg, &sw)?;
    create_dir(out)?;
    // Held while the merged folder is written: another command there is refused.
    let _lock = FolderLock::acquire(out)?;
    let id = RunIdentity {
        shard: Shard::WHOLE,
        ..first.clone()
    };
    write_identity(out, &id)?;
    let mut text = header();
    text.push('\n');
    for (_, line) in &rows {
        text.push_str(line);
        text.push('\n');
    }
    let table = out.join("instances.csv");
    write_atomic(&table, text.as_bytes())?;
    let records = read_table(&table)?;
    let info = merged_info(&shards, plan.len());
    finish(out, &cfg, &sw, &plan, &records, &info)?;
    Ok(records.len() as u64)
}

/// A complete shard folder: its identity and manifest.
fn read_shard(dir: &Path) -> Result<ShardFolder> {
    let id = read_identity(dir)?
        .ok_or_else(|| input_err(dir, "not a ridesweep run folder (run.json missing)"))?;
    let mpath = dir.join("manifest.json");
    let text = std::fs::read_to_string(&mpath)
        .map_err(|_| input_err(dir, "the shard is not complete (no manifest.json); finish it with `ridesweep run … --resume`"))?;
    let m: ShardManifest = serde_json::from_str(&text)
        .map_err(|e| input_err(&mpath, format!("unreadable manifest: {e}")))?;
    Ok((dir.to_path_buf(), id, m))
}

/// Refuses shards of different runs or shard counts, a shard given twice or missing.
fn check_shards(shards: &[ShardFolder]) -> Result<()> {
    let first = &shards[0].1;
    for (dir, id, _) in shards {
        if id.config_hash != first.config_hash {
            return Err(input_err(
                dir,
                format!(
                    "is a shard of another run (config hash {}, not {} of {})",
                    id.config_hash,
                    first.config_hash,
                    shards[0].0.display()
                ),
            ));
        }
        if id.shard.n != first.shard.n {
            return Err(input_err(
                dir,
                format!(
                    "is shard {} but {} is shard {}",
                    id.shard,
                    shards[0].0.display(),
                    first.shard
                ),
            ));
        }
    }
    let n = first.shard.n;
    let mut have: Vec<u64> = shards.iter().map(|s| s.1.shard.k).collect();
    have.sort_unstable();
    if let Some(w) = have.windows(2).find(|w| w[0] == w[1]) {
        return Err(Error::Other(format!(
            "merge: shard {}/{n} given twice",
            w[0]
        )));
    }
    let missing: Vec<String> = (1..=n)
        .filter(|k| !have.contains(k))
        .map(|k| format!("{k}/{n}"))
        .collect();
    if !missing.is_empty() {
        return Err(Error::Other(format!(
            "merge: shard(s) {} missing",
            missing.join(", ")
        )));
    }
    Ok(())
}

/// Every shard's rows, in instance order; each instance exactly once, each in its shard.
fn gather_rows(shards: &[ShardFolder]) -> Result<Vec<(u64, String)>> {
    let mut rows: Vec<(u64, String)> = Vec::new();
    for (dir, id, _) in shards {
        // A shard's table may be its CSV or its Parquet export.
        let (table, records) = super::parquet_table::read_run_table(dir)?;
        for r in records {
            if !id.shard.holds(r.index) {
                return Err(input_err(
                    &table,
                    format!(
                        "row of instance {} does not belong to shard {}",
                        r.index, id.shard
                    ),
                ));
            }
            rows.push((r.index, r.line));
        }
    }
    rows.sort_by_key(|r| r.0);
    for (k, (i, _)) in rows.iter().enumerate() {
        if *i != k as u64 {
            return Err(Error::Other(format!(
                "merge: instance {k} is missing or duplicated (found {i})"
            )));
        }
    }
    let total = shards[0].1.total_instances;
    if rows.len() as u64 != total {
        return Err(Error::Other(format!(
            "merge: {} instances found, the run has {total}",
            rows.len()
        )));
    }
    Ok(rows)
}

/// The merged folder's facts: shards in order, their backends, summed timings.
fn merged_info(shards: &[ShardFolder], total_instances: u64) -> FinishInfo {
    let mut order: Vec<Shard> = shards.iter().map(|s| s.1.shard).collect();
    order.sort_by_key(|s| s.k);
    let sum = |f: fn(&ShardManifest) -> f64| shards.iter().map(|s| f(&s.2)).sum::<f64>();
    FinishInfo {
        shards: order,
        backends: shards.iter().flat_map(|s| s.2.backends.clone()).collect(),
        wall_s: sum(|m| m.timings.wall_s),
        compute_s: sum(|m| m.timings.compute_s),
        instances_computed: shards.iter().map(|s| s.2.timings.instances_computed).sum(),
        batches_computed: shards.iter().map(|s| s.2.timings.batches_computed).sum(),
        batches_resumed: shards.iter().map(|s| s.2.timings.batches_resumed).sum(),
        total_instances,
    }
}
