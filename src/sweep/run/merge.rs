//! `ridesweep merge`: the folders of shards 1/N … N/N of one run joined into the folder
//! the unsharded run would have written, with the same statistics.
//!
//! The statistics come from the shards' aggregates (`aggregates.json`, merged without
//! reading a row); rows are read again only for what needs them — exact quantiles, paired
//! differences, sensitivities and the report — and only while they fit the memory budget
//! (`--memory`; beyond it the sketches answer). The table: shards with CSV tables are
//! joined into the same `instances.csv` as the unsharded run's, byte for byte (rows kept
//! verbatim, streamed in index order by a k-way merge of the shards, one chunk of rows per
//! shard in memory: `sweep::index_order`); shards with Parquet tables
//! are not copied: their part files are hard-linked into `instances/` as
//! `shard-KKKKK-part-NNNNNN.parquet` (no bytes are written; a copy only where the shards
//! lie on another filesystem), one dataset for pandas, polars and DuckDB.

use std::path::{Path, PathBuf};

use super::lock::FolderLock;
use crate::error::{Error, Result};
use crate::sweep::fsio::{create_dir, write_atomic};
use crate::sweep::identity::{read_identity, write_identity, RunIdentity, Timings};
use crate::sweep::planning::plan::Plan;
use crate::sweep::results::aggregate::{Aggregates, Aggregator, AGG_FILE};
use crate::sweep::results::output::{finish, FinishInfo};
use crate::sweep::shard::Shard;
use crate::sweep::tables::index_order::{merge_by_index, Source};
use crate::sweep::tables::table::header_of;
use crate::sweep::tables::table_source::{TableSource, PARQUET_DIR};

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

/// Merges the complete shard folders `dirs` into `out` (which must be new or empty), with
/// the default memory budget. Returns the number of instances.
pub fn merge_runs(dirs: &[PathBuf], out: &Path) -> Result<u64> {
    merge_runs_with(dirs, out, None)
}

/// [`merge_runs`] with a memory budget of `memory` bytes (None: the default).
pub fn merge_runs_with(dirs: &[PathBuf], out: &Path, memory: Option<u64>) -> Result<u64> {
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
    let first = shards[0].1.clone();
    let cfg = first.config()?;
    let sw = cfg
        .sweep
        .clone()
        .ok_or_else(|| Error::Other("merge: the run's config has no [sweep] section".into()))?;
    let plan = Plan::new(&cfg, &sw)?;
    let tables = shards
        .iter()
        .map(|(d, _, _)| {
            TableSource::of_run(d)?.ok_or_else(|| input_err(d, "has no instance table"))
        })
        .collect::<Result<Vec<_>>>()?;
    let layout = check_tables(&shards, &tables, sw.output.metric_precision)?;
    let agg = Aggregator::new(&cfg, &sw, &plan, layout.clone());
    let mut aggs = agg.empty();
    for (t, (d, id, _)) in tables.iter().zip(&shards) {
        let a = match Aggregates::read(&d.join(AGG_FILE), &agg.empty()) {
            Ok(a) => a,
            Err(_) => super::runner::aggregate_table(&agg, &plan, t)?,
        };
        if a.rows() != id.shard.count(plan.len()) {
            return Err(input_err(
                d,
                format!(
                    "holds {} instances, shard {} of the run has {}",
                    a.rows(),
                    id.shard,
                    id.shard.count(plan.len())
                ),
            ));
        }
        aggs.merge(&a)?;
    }
    create_dir(out)?;
    // Held while the merged folder is written: another command there is refused.
    let _lock = FolderLock::acquire(out)?;
    let id = RunIdentity {
        shard: Shard::WHOLE,
        ..first.clone()
    };
    write_identity(out, &id)?;
    let table = if tables.iter().all(|t| matches!(t, TableSource::Parquet(_))) {
        link_tables(&shards, &tables, out)?
    } else {
        let path = out.join("instances.csv");
        join_rows(&shards, &tables, &header_of(&layout), &path)?;
        TableSource::Csv(path)
    };
    write_atomic(&out.join(AGG_FILE), aggs.to_json().as_bytes())?;
    let info = merged_info(&shards, plan.len());
    let budget = crate::sweep::results::budget::resolve(memory);
    finish(out, &cfg, &sw, &plan, &table, &aggs, &info, budget)?;
    Ok(aggs.rows())
}

/// The metric columns the shards' tables keep, refusing tables that keep others than the
/// first, or whose rows are not their shard's own (a part of another shard copied over
/// one of its own would give instances twice and others never), or of another precision.
fn check_tables(
    shards: &[ShardFolder],
    tables: &[TableSource],
    precision: crate::sweep::config::MetricPrecision,
) -> Result<std::sync::Arc<crate::sweep::planning::columns::Layout>> {
    let layout = tables[0].layout()?;
    for (t, (d, id, _)) in tables.iter().zip(shards) {
        if t.layout()? != layout {
            return Err(input_err(
                d,
                "keeps other metric columns than the first shard",
            ));
        }
        let exp = crate::sweep::tables::table_check::Expected {
            id,
            shards: &[id.shard],
            precision,
        };
        crate::sweep::tables::table_check::check_table(t, &exp)?;
    }
    Ok(layout)
}

/// The shards' Parquet files hard-linked (copied across filesystems) into
/// `out/instances/`, named by shard and file so that they sort shard by shard.
fn link_tables(shards: &[ShardFolder], tables: &[TableSource], out: &Path) -> Result<TableSource> {
    let folder = out.join(PARQUET_DIR);
    create_dir(&folder)?;
    let mut files = Vec::new();
    let mut order: Vec<usize> = (0..shards.len()).collect();
    order.sort_by_key(|&i| shards[i].1.shard.k);
    for i in order {
        let k = shards[i].1.shard.k;
        for f in tables[i].files() {
            let name = f
                .file_name()
                .and_then(|n| n.to_str())
                .unwrap_or("table.parquet");
            let to = folder.join(format!("shard-{k:05}-{name}"));
            if std::fs::hard_link(&f, &to).is_err() {
                std::fs::copy(&f, &to).map_err(|e| Error::io(&to, e))?;
            }
            files.push(to);
        }
    }
    Ok(TableSource::Parquet(files))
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
            let keys = super::runner::differences(first, id);
            let which = if keys.is_empty() {
                String::new()
            } else {
                format!("; different settings: {}", keys.join(", "))
            };
            return Err(input_err(
                dir,
                format!(
                    "is a shard of another run (config hash {}, not {} of {}{which})",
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

/// Every shard's rows as CSV lines, in instance order, written to `path` (atomically)
/// under `header`: a k-way merge by index of the shards' tables (each in index order), one
/// chunk of rows per shard in memory (`sweep::index_order`); each instance exactly once,
/// each in its shard.
fn join_rows(
    shards: &[ShardFolder],
    tables: &[TableSource],
    header: &str,
    path: &Path,
) -> Result<()> {
    use std::io::Write as _;
    let sources = tables
        .iter()
        .zip(shards)
        .map(|(t, (_, id, _))| {
            let rows = t.line_source(crate::sweep::tables::table_source::MERGE_BATCH_ROWS);
            let (shard, file) = (id.shard, t.path());
            let s: Source<'static, (u64, String)> = Box::new(move |each| {
                rows(&mut |r| {
                    if !shard.holds(r.0) {
                        return Err(input_err(
                            &file,
                            format!("row of instance {} does not belong to shard {shard}", r.0),
                        ));
                    }
                    each(r)
                })
            });
            s
        })
        .collect();
    let name = |s: usize| tables[s].path().display().to_string();
    let total = shards[0].1.total_instances;
    crate::sweep::fsio::write_atomic_with(path, |tmp| {
        let file = std::fs::File::create(tmp).map_err(|e| Error::io(tmp, e))?;
        let mut w = std::io::BufWriter::with_capacity(1 << 20, file);
        let io = |e| Error::io(tmp, e);
        writeln!(w, "{header}").map_err(io)?;
        // Rows come in ascending index order: the k-th must be instance k.
        let mut next = 0u64;
        merge_by_index(sources, |r| r.0, &name, &mut |(i, line)| {
            if i != next {
                return Err(Error::Other(format!(
                    "merge: instance {next} is missing or duplicated (found {i})"
                )));
            }
            next += 1;
            w.write_all(line.as_bytes())
                .and_then(|()| w.write_all(b"\n"))
                .map_err(io)
        })?;
        if next != total {
            return Err(Error::Other(format!(
                "merge: {next} instances found, the run has {total}"
            )));
        }
        w.into_inner()
            .map_err(|e| io(e.into_error()))?
            .sync_all()
            .map_err(io)
    })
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
