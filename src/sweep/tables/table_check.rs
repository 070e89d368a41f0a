//! Whether a finished table is its run's, before anything is derived from it (`report`,
//! `run --resume` of a finished run, `merge`, `export`): every Parquet file's footer
//! carries this run's config hash and its shard, its metric columns the run's precision,
//! and the rows are exactly the folder's instances, each once, in order. A part copied in
//! from another run (other roads under the same column names), a part given twice or a
//! CSV row duplicated over another would otherwise be summarised with exit 0.
//!
//! One pass over the index and status columns (a Parquet table) or the first field of
//! every line (CSV); nothing is held but the next expected index.

use std::io::BufRead;
use std::path::Path;

use super::parquet_table::{
    for_each_value_row, metric_precision_of, read_metadata, META_PREFIX, ROWS_PER_GROUP,
};
use super::table_source::{line_index, TableSource};
use crate::error::{Error, Result};
use crate::sweep::config::MetricPrecision;
use crate::sweep::identity::RunIdentity;
use crate::sweep::shard::Shard;

/// What a folder's table must be.
pub struct Expected<'a> {
    /// The folder's `run.json`.
    pub id: &'a RunIdentity,
    /// The shards the folder holds (its manifest's; one for a run, all after a merge).
    pub shards: &'a [Shard],
    /// The precision of the metric columns (`[sweep.output] metric_precision`).
    pub precision: MetricPrecision,
}

fn refuse(file: &Path, message: String) -> Error {
    Error::Input {
        file: file.to_path_buf(),
        line: None,
        message: format!("{message}; nothing was changed"),
    }
}

/// Checks `table` against `exp` (see the module text): the first problem, naming the file.
pub fn check_table(table: &TableSource, exp: &Expected) -> Result<()> {
    for run in table.ordered_runs() {
        let shards = match &run {
            TableSource::Parquet(files) => match files.first().and_then(|f| merged_shard(f)) {
                Some(k) => vec![shard_of_folder(&files[0], k, exp)?],
                None => exp.shards.to_vec(),
            },
            TableSource::Csv(_) => exp.shards.to_vec(),
        };
        if let TableSource::Parquet(files) = &run {
            // A merged folder's file names its shard; a run's and an export's are the run's.
            let footer_shard = if merged_shard(&files[0]).is_some() {
                shards[0]
            } else {
                exp.id.shard
            };
            for f in files {
                check_footer(f, exp, footer_shard)?;
            }
        }
        check_indices(&run, &shards, exp.id.total_instances)?;
    }
    Ok(())
}

/// The shard number K of a merged folder's file `shard-KKKKK-…` (None: not such a name).
fn merged_shard(file: &Path) -> Option<u64> {
    let name = file.file_name()?.to_str()?;
    let rest = name.strip_prefix("shard-")?;
    rest.get(..rest.find('-')?)?.parse().ok()
}

fn shard_of_folder(file: &Path, k: u64, exp: &Expected) -> Result<Shard> {
    exp.shards
        .iter()
        .copied()
        .find(|s| s.k == k)
        .ok_or_else(|| {
            refuse(
                file,
                format!(
                "is named as a part of shard {k}, which this folder does not hold (it holds {})",
                list(exp.shards)
            ),
            )
        })
}

fn list(shards: &[Shard]) -> String {
    let v: Vec<String> = shards.iter().map(|s| s.to_string()).collect();
    v.join(", ")
}

/// The footer of `file`: this run's config hash, shard `shard`, metric columns of the run's
/// precision (also each part of a run being resumed, `runner`).
pub fn check_footer(file: &Path, exp: &Expected, shard: Shard) -> Result<()> {
    let meta = read_metadata(file)?;
    let get = |k: &str| {
        let key = format!("{META_PREFIX}{k}");
        meta.iter().find(|(m, _)| *m == key).map(|(_, v)| v.clone())
    };
    let hash = get("config_hash").unwrap_or_else(|| "(none)".into());
    if hash != exp.id.config_hash {
        return Err(refuse(
            file,
            format!(
                "its config hash {hash} is not this run's {} (a part of another run?)",
                exp.id.config_hash
            ),
        ));
    }
    let found = get("shard").unwrap_or_else(|| "(none)".into());
    if found != shard.to_string() {
        return Err(refuse(
            file,
            format!("is a part of shard {found}, where shard {shard}'s rows belong"),
        ));
    }
    if let Some(p) = metric_precision_of(file)? {
        if p != exp.precision {
            return Err(refuse(
                file,
                format!(
                    "its metric columns are {}, this run's `sweep.output.metric_precision` is \
                     \"{}\"",
                    p.name(),
                    exp.precision.name()
                ),
            ));
        }
    }
    Ok(())
}

/// The instances of `shards` among 0..total in ascending order, one at a time.
struct Instances<'a> {
    shards: &'a [Shard],
    total: u64,
}

impl Instances<'_> {
    /// The first instance after `i` (None: the first of all) that a shard holds.
    fn after(&self, i: Option<u64>) -> Option<u64> {
        let from = i.map_or(0, |i| i + 1);
        self.shards
            .iter()
            .map(|s| from + (s.k - 1 + s.n - from % s.n) % s.n)
            .filter(|&j| j < self.total)
            .min()
    }

    fn count(&self) -> u64 {
        // The shards of one folder are distinct: their counts add up.
        self.shards.iter().map(|s| s.count(self.total)).sum()
    }
}

/// The rows of `run` (one file after another) are the instances of `shards`, each once,
/// in order: the first that is not names its file and row.
fn check_indices(run: &TableSource, shards: &[Shard], total: u64) -> Result<()> {
    let want = Instances { shards, total };
    let mut next = want.after(None);
    let mut seen = 0u64;
    let mut visit = |file: &Path, row: u64, i: u64| -> Result<()> {
        match next {
            Some(e) if e == i => {
                seen += 1;
                next = want.after(Some(i));
                Ok(())
            }
            e => Err(refuse(
                file,
                format!(
                    "row {row} is instance {i}, expected {}: the table holds an instance twice \
                     or lacks one, or holds a part of another run or shard",
                    e.map_or("no further row".to_string(), |e| format!("instance {e}"))
                ),
            )),
        }
    };
    match run {
        TableSource::Csv(p) => for_each_csv_index(p, &mut |row, i| visit(p, row, i))?,
        TableSource::Parquet(files) => {
            for f in files {
                let mut row = 0u64;
                for_each_value_row(f, &[], ROWS_PER_GROUP, &mut |(i, _)| {
                    row += 1;
                    visit(f, row, i)
                })?;
            }
        }
    }
    if let Some(e) = next {
        return Err(refuse(
            &run.path(),
            format!(
                "holds {seen} instances, its manifest {} (shard(s) {}): instance {e} is the \
                 first missing",
                want.count(),
                list(shards)
            ),
        ));
    }
    Ok(())
}

/// Calls `each(row, index)` with every row of the CSV table `p` (row 1 the first after
/// the header), reading only up to each line's first comma.
fn for_each_csv_index(p: &Path, each: &mut dyn FnMut(u64, u64) -> Result<()>) -> Result<()> {
    let f = std::fs::File::open(p).map_err(|e| Error::io(p, e))?;
    for (k, line) in std::io::BufReader::with_capacity(1 << 20, f)
        .lines()
        .enumerate()
        .skip(1)
    {
        let line = line.map_err(|e| Error::io(p, e))?;
        each(k as u64, line_index(p, k + 1, &line)?)?;
    }
    Ok(())
}
