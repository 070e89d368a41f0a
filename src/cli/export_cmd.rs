//! `ridesweep export DIR --to csv|parquet`: a finished run's instance table converted
//! between `instances.csv` and `instances.parquet` (same columns, same values; see
//! `sweep::parquet_table`).

use std::path::PathBuf;

use crate::error::Error;
use crate::sweep::identity::read_identity;
use crate::sweep::parquet_table::{
    csv_to_parquet_expecting, identity_metadata, parquet_rows, parquet_to_csv, read_metadata,
    META_PREFIX, PARQUET_FILE,
};

/// The table format to write.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum TableFormat {
    /// `instances.csv`: text, one line per instance (what `run` writes; every tool reads it).
    Csv,
    /// `instances.parquet`: typed columns (f64, u64, dictionary-encoded categories),
    /// zstd-compressed (level 3, the writer `run` uses), the run's identity in its
    /// metadata. Pays from about 10⁴ instances (9 kB of CSV each) and for
    /// pandas/polars/DuckDB, which read one column without parsing the rest.
    Parquet,
}

/// Options of `ridesweep export`.
#[derive(clap::Args, Clone, Debug)]
pub struct ExportArgs {
    /// A finished run folder (of `ridesweep run` or `ridesweep merge`: its run.json and
    /// manifest.json are read, and the table in the other format).
    pub dir: PathBuf,
    /// The format to write: `parquet` reads DIR/instances.csv and writes
    /// DIR/instances.parquet; `csv` the reverse.
    #[arg(long, value_enum)]
    pub to: TableFormat,
    /// Where to write the table instead of DIR (a file that exists is refused: export
    /// never replaces a file it did not write).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Runs `ridesweep export`.
pub fn run(args: &ExportArgs) -> anyhow::Result<()> {
    let dir = &args.dir;
    let id = read_identity(dir)?.ok_or_else(|| Error::Input {
        file: dir.join(crate::sweep::identity::RUN_FILE),
        line: None,
        message: "missing: not a ridesweep run folder".into(),
    })?;
    let manifest = dir.join("manifest.json");
    if !manifest.exists() {
        return Err(Error::Input {
            file: manifest,
            line: None,
            message: "missing: the run has not finished (finish it with `ridesweep run --resume`)"
                .into(),
        }
        .into());
    }
    // A parquet run's table is the folder instances/ (one file per part, or per shard part
    // after a merge): its CSV is written from the files in instance order.
    let folder = dir.join(crate::sweep::table_source::PARQUET_DIR);
    let (from, default_to) = match args.to {
        TableFormat::Parquet => (dir.join("instances.csv"), dir.join(PARQUET_FILE)),
        TableFormat::Csv => (dir.join(PARQUET_FILE), dir.join("instances.csv")),
    };
    let to = args.out.clone().unwrap_or(default_to);
    check_target(args, &from, &folder, &to)?;
    if to.exists() {
        return Err(Error::Input {
            file: to,
            line: None,
            message: "exists; export never replaces a file: remove it or choose --out".into(),
        }
        .into());
    }
    refuse_inside_a_table(&to)?;
    let here = manifest_rows(&manifest)?;
    if args.to == TableFormat::Csv && folder.is_dir() && !from.exists() {
        return export_folder(&folder, &to, &id, here);
    }
    let rows = match args.to {
        TableFormat::Parquet => {
            csv_to_parquet_expecting(&from, &to, &identity_metadata(&id), Some(here))?
        }
        TableFormat::Csv => {
            // A table of another run is refused, not mixed into this folder.
            check_same_run(&from, &id)?;
            check_rows(&from, parquet_rows(&from)?, here)?;
            parquet_to_csv(&from, &to)?
        }
    };
    let bytes = |p: &std::path::Path| std::fs::metadata(p).map(|m| m.len()).unwrap_or(0);
    eprintln!(
        "{}: {rows} instances, {} bytes (from {}, {} bytes: {:.1} %)",
        to.display(),
        bytes(&to),
        from.display(),
        bytes(&from),
        100.0 * bytes(&to) as f64 / bytes(&from).max(1) as f64
    );
    Ok(())
}

/// The instances the run's manifest counts in its folder (`counts.here`).
fn manifest_rows(manifest: &std::path::Path) -> anyhow::Result<u64> {
    let text = std::fs::read_to_string(manifest).map_err(|e| Error::io(manifest, e))?;
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| Error::Input {
        file: manifest.to_path_buf(),
        line: Some(e.line()),
        message: format!("not a ridesweep manifest: {e}"),
    })?;
    v["counts"]["here"].as_u64().ok_or_else(|| {
        Error::Input {
            file: manifest.to_path_buf(),
            line: None,
            message: "has no `counts.here`: not a ridesweep manifest".into(),
        }
        .into()
    })
}

/// Refuses a table `from` of `rows` rows where the manifest counts `here`: a part lost, a
/// file cut short, rows added (nothing is written).
fn check_rows(from: &std::path::Path, rows: u64, here: u64) -> anyhow::Result<()> {
    if rows == here {
        return Ok(());
    }
    Err(Error::Input {
        file: from.to_path_buf(),
        line: None,
        message: format!(
            "holds {rows} instances, its manifest {here}: the table is incomplete or holds \
             rows twice; nothing was written"
        ),
    }
    .into())
}

/// Refuses an output inside a run's table folder (`instances/` or `parts/` beside a
/// run.json): a file there becomes part of that run's table for every reader.
fn refuse_inside_a_table(to: &std::path::Path) -> anyhow::Result<()> {
    let parent = to
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(std::path::Path::new("."));
    let parent = std::fs::canonicalize(parent).unwrap_or_else(|_| parent.to_path_buf());
    let named = parent.file_name().and_then(|n| n.to_str());
    let in_run = parent
        .parent()
        .is_some_and(|run| run.join(crate::sweep::identity::RUN_FILE).exists());
    if in_run && matches!(named, Some("instances") | Some("parts")) {
        return Err(Error::Input {
            file: to.to_path_buf(),
            line: None,
            message: format!(
                "is inside {}, the table folder of a run: a file there becomes part of its \
                 table; choose --out elsewhere",
                parent.display()
            ),
        }
        .into());
    }
    Ok(())
}

/// Refusals that name what the user gave rather than a file the export would have read or
/// written: `--to parquet` of a run whose table is Parquet already (its missing
/// instances.csv is no news), and an `--out` in a folder that does not exist (not the
/// temporary file beside it that could not be created).
fn check_target(
    args: &ExportArgs,
    from: &std::path::Path,
    folder: &std::path::Path,
    to: &std::path::Path,
) -> anyhow::Result<()> {
    if args.to == TableFormat::Parquet && !from.exists() && folder.is_dir() {
        anyhow::bail!(
            "{}: holds its table as Parquet already ({}/): nothing to export with --to \
             parquet; --to csv writes instances.csv from it",
            args.dir.display(),
            folder.display()
        );
    }
    let parent = to
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(std::path::Path::new("."));
    if !parent.is_dir() {
        anyhow::bail!(
            "--out {}: its folder {} does not exist (export creates no folders)",
            to.display(),
            parent.display()
        );
    }
    Ok(())
}

/// Refuses the Parquet file `f` unless its metadata's config hash is the run's `id`'s (a
/// table of another run is never mixed into an export).
fn check_same_run(
    f: &std::path::Path,
    id: &crate::sweep::identity::RunIdentity,
) -> anyhow::Result<()> {
    let key = format!("{META_PREFIX}config_hash");
    let hash = read_metadata(f)?
        .into_iter()
        .find(|(k, _)| *k == key)
        .map(|(_, v)| v);
    if hash.as_deref() == Some(id.config_hash.as_str()) {
        return Ok(());
    }
    Err(Error::Input {
        file: f.to_path_buf(),
        line: None,
        message: format!(
            "its config hash {} is not this run's {} (a table of another run?)",
            hash.unwrap_or_else(|| "(none)".into()),
            id.config_hash
        ),
    }
    .into())
}

/// `instances/`'s Parquet files as one CSV table `to`, rows in instance order, streamed: a
/// run's parts are in order already; a merge's (shard by shard) are read at once and
/// merged by index, a chunk of rows per shard in memory. Refuses files of another run;
/// `to` does not exist (the caller checked).
fn export_folder(
    folder: &std::path::Path,
    to: &std::path::Path,
    id: &crate::sweep::identity::RunIdentity,
    here: u64,
) -> anyhow::Result<()> {
    use std::io::Write as _;
    let files = crate::sweep::table_source::parquet_files(folder)?;
    for f in &files {
        check_same_run(f, id)?;
    }
    let table = crate::sweep::table_source::TableSource::Parquet(files.clone());
    check_rows(folder, table.rows_known()?.unwrap_or(0), here)?;
    let head = crate::sweep::table::header_of(&*table.layout()?);
    // A run's parts are one source in index order; a merge's, one per shard, merged by
    // index (a chunk of rows per shard in memory).
    let runs = table.ordered_runs();
    let names: Vec<String> = runs
        .iter()
        .map(|r| r.path().display().to_string())
        .collect();
    let sources = runs
        .iter()
        .map(|r| r.line_source(crate::sweep::table_source::MERGE_BATCH_ROWS))
        .collect();
    let mut rows = 0u64;
    crate::sweep::fsio::write_atomic_with(to, |tmp| {
        let file = std::fs::File::create(tmp).map_err(|e| Error::io(tmp, e))?;
        let mut w = std::io::BufWriter::with_capacity(1 << 20, file);
        let io = |e| Error::io(tmp, e);
        writeln!(w, "{head}").map_err(io)?;
        rows = crate::sweep::index_order::merge_by_index(
            sources,
            |r| r.0,
            &|s| names[s].clone(),
            &mut |(_, line)| {
                w.write_all(line.as_bytes())
                    .and_then(|()| w.write_all(b"\n"))
                    .map_err(io)
            },
        )?;
        w.into_inner()
            .map_err(|e| io(e.into_error()))?
            .sync_all()
            .map_err(io)
    })?;
    eprintln!(
        "{}: {} instances, from {}",
        to.display(),
        rows,
        folder.display()
    );
    Ok(())
}
