//! A finished run's instance table wherever and however it is stored, read row by row with
//! only the columns a reader asks for: `instances.csv` (streamed line by line, the other
//! fields not parsed), `instances/*.parquet` (a parquet run's part files, or a merge's
//! links to its shards' parts: one dataset for pandas, polars and DuckDB) or
//! `instances.parquet` (`ridesweep export`). Nothing holds the table whole.

use std::io::BufRead;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::index_order::{merge_by_index, Source};
use super::parquet_table::{
    for_each_line_by, for_each_record, for_each_value_row, parquet_layout, parquet_rows, ValueRow,
    PARQUET_FILE,
};
use super::table::{layout_of_header, parse_row_of, Record};
use crate::error::{Error, Result};
use crate::sweep::planning::columns::Layout;

/// The folder of a parquet run's table (one file per part, or per shard part after a merge).
pub const PARQUET_DIR: &str = "instances";
/// The CSV table.
pub const CSV_FILE: &str = "instances.csv";

/// Where a run's table is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum TableSource {
    /// One CSV file with its header.
    Csv(PathBuf),
    /// Parquet files, read in this order (together: the table).
    Parquet(Vec<PathBuf>),
}

fn input_err(file: &Path, msg: impl Into<String>) -> Error {
    Error::Input {
        file: file.to_path_buf(),
        line: None,
        message: msg.into(),
    }
}

/// Rows one reader among several decodes at a time in an ordered read of a merged Parquet
/// table (count): 1024 rows of every column ≈ 4 MB per shard, against 30 MB for a whole
/// row group, so that a read of 16 shards at once stays near 100 MB.
pub const MERGE_BATCH_ROWS: usize = 1024;

/// The instance index of a CSV line of the table (its first field), refused with the file
/// and line number `ln` (1-based; 0: not known) when it has none.
pub fn line_index(file: &Path, ln: usize, line: &str) -> Result<u64> {
    line.split(',')
        .next()
        .and_then(|f| f.parse().ok())
        .ok_or_else(|| Error::Input {
            file: file.to_path_buf(),
            line: (ln > 0).then_some(ln),
            message: format!(
                "a row without an instance index: `{}`",
                line.chars().take(80).collect::<String>()
            ),
        })
}

/// The Parquet files of folder `dir`, by name (part and shard numbers are zero-padded, so
/// the names sort in instance order within a shard).
pub fn parquet_files(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| Error::io(dir, e))?
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "parquet"))
        .collect();
    files.sort();
    Ok(files)
}

impl TableSource {
    /// The table of run folder `dir`: `instances.csv`, else `instances/`, else
    /// `instances.parquet`; None when it has none.
    pub fn of_run(dir: &Path) -> Result<Option<TableSource>> {
        let csv = dir.join(CSV_FILE);
        if csv.exists() {
            return Ok(Some(TableSource::Csv(csv)));
        }
        let folder = dir.join(PARQUET_DIR);
        if folder.is_dir() {
            return Ok(Some(TableSource::Parquet(parquet_files(&folder)?)));
        }
        let file = dir.join(PARQUET_FILE);
        if file.exists() {
            return Ok(Some(TableSource::Parquet(vec![file])));
        }
        Ok(None)
    }

    /// A path for messages.
    pub fn path(&self) -> PathBuf {
        match self {
            TableSource::Csv(p) => p.clone(),
            TableSource::Parquet(f) if f.len() == 1 => f[0].clone(),
            TableSource::Parquet(f) => f
                .first()
                .and_then(|p| p.parent())
                .map(Path::to_path_buf)
                .unwrap_or_else(|| PathBuf::from(PARQUET_DIR)),
        }
    }

    /// The files (for their size on disk).
    pub fn files(&self) -> Vec<PathBuf> {
        match self {
            TableSource::Csv(p) => vec![p.clone()],
            TableSource::Parquet(f) => f.clone(),
        }
    }

    /// Bytes on disk.
    pub fn bytes(&self) -> u64 {
        self.files()
            .iter()
            .filter_map(|p| std::fs::metadata(p).ok())
            .map(|m| m.len())
            .sum()
    }

    /// Rows, where the format knows them without reading the rows (Parquet's footers).
    pub fn rows_known(&self) -> Result<Option<u64>> {
        match self {
            TableSource::Csv(_) => Ok(None),
            TableSource::Parquet(f) => f
                .iter()
                .map(|p| parquet_rows(p))
                .sum::<Result<u64>>()
                .map(Some),
        }
    }

    /// The metric columns the table keeps; every file must keep the same.
    pub fn layout(&self) -> Result<Arc<Layout>> {
        match self {
            TableSource::Csv(p) => {
                let f = std::fs::File::open(p).map_err(|e| Error::io(p, e))?;
                let mut head = String::new();
                std::io::BufReader::new(f)
                    .read_line(&mut head)
                    .map_err(|e| Error::io(p, e))?;
                let l = layout_of_header(head.trim_end_matches(['\n', '\r'])).map_err(|m| {
                    Error::Input {
                        file: p.clone(),
                        line: Some(1),
                        message: m,
                    }
                })?;
                Ok(Arc::new(l))
            }
            TableSource::Parquet(files) => {
                let Some(first) = files.first() else {
                    return Err(input_err(&self.path(), "holds no Parquet file"));
                };
                let l = parquet_layout(first)?;
                for f in &files[1..] {
                    if parquet_layout(f)? != l {
                        return Err(input_err(
                            f,
                            format!("keeps other metric columns than {}", first.display()),
                        ));
                    }
                }
                Ok(Arc::new(l))
            }
        }
    }

    /// Calls `each` with every row, holding the metric columns of `keep` (a subset of the
    /// table's), in file order. Returns the rows read.
    pub fn for_each(
        &self,
        keep: &Arc<Layout>,
        each: &mut dyn FnMut(Record) -> Result<()>,
    ) -> Result<u64> {
        match self {
            TableSource::Csv(p) => {
                let table = self.layout()?;
                let keep = Arc::new(keep.intersect(&table));
                for_each_csv_line(p, &mut |line_no, line| {
                    each(parse_row_of(p, line_no, &line, &table, &keep)?)
                })
            }
            TableSource::Parquet(files) => {
                let mut rows = 0;
                for f in files {
                    rows += for_each_record(f, keep, each)?;
                }
                Ok(rows)
            }
        }
    }

    /// The parts of this table that are each in instance order: a CSV table, a run's
    /// Parquet parts and an exported file are one; a merge's Parquet files
    /// (`shard-KKKKK-part-NNNNNN.parquet`, see `merge`) one per shard, in file order.
    pub fn ordered_runs(&self) -> Vec<TableSource> {
        let TableSource::Parquet(files) = self else {
            return vec![self.clone()];
        };
        let shard_of = |p: &PathBuf| -> String {
            let name = p.file_name().and_then(|n| n.to_str()).unwrap_or_default();
            match (name.strip_prefix("shard-"), name.find("-part-")) {
                (Some(_), Some(end)) => name[..end].to_string(),
                _ => String::new(),
            }
        };
        let mut runs: Vec<(String, Vec<PathBuf>)> = Vec::new();
        for f in files {
            let key = shard_of(f);
            match runs.last_mut() {
                Some((k, v)) if *k == key => v.push(f.clone()),
                _ => runs.push((key, vec![f.clone()])),
            }
        }
        runs.into_iter()
            .map(|(_, v)| TableSource::Parquet(v))
            .collect()
    }

    /// A reader of this table's rows as (index, the CSV line `instances.csv` holds for
    /// it), in file order, decoding `batch_rows` Parquet rows at a time.
    pub fn line_source(&self, batch_rows: usize) -> Source<'static, (u64, String)> {
        let me = self.clone();
        Box::new(move |each| match &me {
            TableSource::Csv(p) => for_each_csv_line(p, &mut |line_no, line| {
                each((line_index(p, line_no, &line)?, line))
            }),
            TableSource::Parquet(files) => {
                let mut rows = 0;
                for f in files {
                    rows += for_each_line_by(f, batch_rows, |line| {
                        each((line_index(f, 0, line)?, line.to_string()))
                    })?;
                }
                Ok(rows)
            }
        })
    }

    /// Calls `each` with every row's index and the values of metric columns `ks` (None:
    /// diverged), in instance order, decoding only those columns of a Parquet table (a CSV
    /// line is parsed for them); a merged table's shards are read at once and merged by
    /// index. For passes over a few columns of a table of any size.
    pub fn for_each_values_ordered(
        &self,
        ks: &[usize],
        each: &mut dyn FnMut(ValueRow) -> Result<()>,
    ) -> Result<u64> {
        let runs = self.ordered_runs();
        let names: Vec<String> = runs
            .iter()
            .map(|r| r.path().display().to_string())
            .collect();
        let keep = Arc::new(Layout::of_indices(ks.to_vec()));
        let sources: Vec<Source<'static, ValueRow>> = runs
            .into_iter()
            .map(|r| {
                let (keep, ks) = (keep.clone(), ks.to_vec());
                let s: Source<'static, ValueRow> = Box::new(move |each| match &r {
                    TableSource::Csv(_) => r.for_each(&keep, &mut |rec| {
                        let v = rec.metrics.map(|m| ks.iter().map(|&k| m[k]).collect());
                        each((rec.index, v))
                    }),
                    TableSource::Parquet(files) => {
                        let mut rows = 0;
                        for f in files {
                            rows += for_each_value_row(f, &ks, MERGE_BATCH_ROWS, each)?;
                        }
                        Ok(rows)
                    }
                });
                s
            })
            .collect();
        merge_by_index(sources, |r| r.0, &|s| names[s].clone(), each)
    }

    /// [`Self::read`] into room for `rows` records reserved first: None when the allocator
    /// refuses that much (an address-space limit the budget did not know of), so that the
    /// caller takes the path that holds no rows instead of the process aborting.
    pub fn read_reserved(&self, keep: &Arc<Layout>, rows: u64) -> Result<Option<Vec<Record>>> {
        let mut out: Vec<Record> = Vec::new();
        if out.try_reserve_exact(rows as usize).is_err() {
            return Ok(None);
        }
        self.read_into(keep, out).map(Some)
    }

    /// Every row holding the metric columns of `keep`, in instance order.
    pub fn read(&self, keep: &Arc<Layout>) -> Result<Vec<Record>> {
        self.read_into(keep, Vec::new())
    }

    fn read_into(&self, keep: &Arc<Layout>, mut out: Vec<Record>) -> Result<Vec<Record>> {
        self.for_each(keep, &mut |r| {
            out.push(r);
            Ok(())
        })?;
        // A merged Parquet table lists its shards' parts shard by shard.
        if !out.windows(2).all(|w| w[0].index < w[1].index) {
            out.sort_by_key(|r| r.index);
        }
        Ok(out)
    }
}

/// Calls `each` with the (1-based) line number and text of every row of the CSV table `p`
/// (the header skipped), read through a 1 MiB buffer. Returns the rows read.
fn for_each_csv_line(p: &Path, each: &mut dyn FnMut(usize, String) -> Result<()>) -> Result<u64> {
    let f = std::fs::File::open(p).map_err(|e| Error::io(p, e))?;
    let mut rows = 0;
    for (k, line) in std::io::BufReader::with_capacity(1 << 20, f)
        .lines()
        .enumerate()
        .skip(1)
    {
        let line = line.map_err(|e| Error::io(p, e))?;
        each(k + 1, line)?;
        rows += 1;
    }
    Ok(rows)
}
