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
}

/// Merges the shards; the result equals the unsharded run (same instances.csv bytes).
pub fn run(args: &MergeArgs) -> anyhow::Result<()> {
    let n = crate::sweep::merge_runs(&args.dirs, &args.out)?;
    crate::report::write_report(&args.out)?;
    eprintln!(
        "{}: {n} instances merged from {} shards → report.md",
        args.out.display(),
        args.dirs.len()
    );
    Ok(())
}
