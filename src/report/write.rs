//! Writing the report of a finished run folder: `report.md` and its SVG figures in
//! `plots/`, derived from the folder's instance table and manifest alone — after `run`
//! and `merge`, and by `ridesweep report DIR` without computing any instance.

use std::path::{Path, PathBuf};

use super::markdown::report;
use crate::error::Result;
use crate::sweep::finished::FinishedRun;
use crate::sweep::fsio::{create_dir, write_atomic};
use crate::sweep::lock::FolderLock;
use crate::sweep::output::derive;

/// Writes `dir/report.md` and `dir/plots/` of the finished run in `dir`; returns the
/// report's path.
///
/// Takes the folder's lock for the time it reads and writes (`run.lock`, as `run` does): a
/// `report` while a `run --resume` or another `report` works on the same folder is refused
/// with the holder's name, instead of both writing the same plots.
pub fn write_report(dir: &Path) -> Result<PathBuf> {
    write_report_with(dir, None)
}

/// [`write_report`] holding at most about `memory` bytes of rows (`--memory`; None: the
/// default budget, `sweep::budget`). Beyond the budget the report is written from the
/// folder's aggregates alone and says what it leaves out.
pub fn write_report_with(dir: &Path, memory: Option<u64>) -> Result<PathBuf> {
    let _lock = if dir.is_dir() {
        Some(FolderLock::acquire(dir)?)
    } else {
        None
    };
    let run = FinishedRun::load(dir)?;
    let budget = crate::sweep::budget::resolve(memory);
    let d = derive(&run.cfg, &run.sw, &run.plan, &run.table, &run.aggs, budget)?;
    let plots = dir.join("plots");
    create_dir(&plots)?;
    let text = if d.rows_loaded {
        crate::sweep::finished::check_rows_match(&run.table.path(), &run.plan, &d.records)?;
        report(&d, &run.info(), &run.manifest.git_commit, &plots)?
    } else {
        super::aggregate_report::report(&d, &run.info(), &run.manifest.git_commit)
    };
    let path = dir.join("report.md");
    write_atomic(&path, text.as_bytes())?;
    Ok(path)
}
