//! `ridesweep report DIR`: the report of a finished run folder written again from its
//! results, computing no instance.

use std::path::PathBuf;

/// Options of `ridesweep report`.
#[derive(clap::Args, Clone, Debug)]
pub struct ReportArgs {
    /// A finished run folder (of `ridesweep run` or `ridesweep merge`): its run.json,
    /// manifest.json and instances.csv are read; report.md and plots/ are rewritten.
    pub dir: PathBuf,
}

/// Regenerates `DIR/report.md` and `DIR/plots/`.
pub fn run(args: &ReportArgs) -> anyhow::Result<()> {
    let path = crate::report::write_report(&args.dir)?;
    eprintln!("{}: written from the run's results", path.display());
    Ok(())
}
