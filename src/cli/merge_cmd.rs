//! `ridesweep merge DIR… --out DIR`: join the shards of one run into its complete result.

use std::path::PathBuf;

/// Options of `ridesweep merge`.
#[derive(clap::Args, Clone, Debug)]
pub struct MergeArgs {
    /// The shard folders (each a complete `ridesweep run --shard K/N`), in any order.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Output folder (new or empty).
    #[arg(long)]
    pub out: PathBuf,
    /// Memory the statistics may hold, bytes (K, M, G, T suffixes). Counts, means and
    /// exceedances come from the shards' aggregates without reading a row; within the
    /// budget the rows are read again for exact quantiles and the report, beyond it the
    /// sketches answer. Default: a quarter of the machine's memory, or of this process's
    /// limit where one is smaller (ulimit -v or -d, the cgroup's memory.max: a Slurm job's
    /// allocation).
    #[arg(long, value_parser = crate::sweep::budget::parse_bytes)]
    pub memory: Option<u64>,
}

/// Merges the shards; the result equals the unsharded run (same instances.csv bytes).
pub fn run(args: &MergeArgs) -> anyhow::Result<()> {
    let n = crate::sweep::merge::merge_runs_with(&args.dirs, &args.out, args.memory)?;
    crate::report::write_report_with(&args.out, args.memory)?;
    eprintln!(
        "{}: {n} instances merged from {} shards → report.md",
        args.out.display(),
        args.dirs.len()
    );
    Ok(())
}
