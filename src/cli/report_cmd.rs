//! `ridesweep report DIR`: the report of a finished run folder written again from its
//! results, computing no instance.

use std::path::PathBuf;

/// Options of `ridesweep report`.
#[derive(clap::Args, Clone, Debug)]
pub struct ReportArgs {
    /// A finished run folder (of `ridesweep run` or `ridesweep merge`): its run.json,
    /// manifest.json and instances.csv are read; report.md and plots/ are rewritten.
    pub dir: PathBuf,
    /// Memory the report may hold, bytes (K, M, G, T suffixes): within it the report reads
    /// the rows it tabulates; beyond it it is written from the aggregates alone and says
    /// what it leaves out. Default: a quarter of the machine's memory, or of this
    /// process's limit where one is smaller (ulimit -v or -d, the cgroup's memory.max).
    #[arg(long, value_parser = crate::sweep::budget::parse_bytes)]
    pub memory: Option<u64>,
}

/// Regenerates `DIR/report.md` and `DIR/plots/`.
pub fn run(args: &ReportArgs) -> anyhow::Result<()> {
    let path = crate::report::write_report_with(&args.dir, args.memory)?;
    eprintln!("{}: written from the run's results", path.display());
    Ok(())
}
