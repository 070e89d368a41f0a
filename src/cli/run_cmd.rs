//! `ridesweep run CONFIG`: a Monte Carlo sweep (or one shard of it) into a results folder.

use std::path::PathBuf;

use crate::sim::Backend;
use crate::sweep::{self, RunOptions, Shard};

/// Which backend integrates the instances (`--backend auto|gpu|cpu|synthetic`; the last
/// is a rehearsal with closed-form rows, not physics).
pub use crate::gpu::BackendChoice as BackendArg;

/// Options of `ridesweep run`.
#[derive(clap::Args, Clone, Debug)]
pub struct RunArgs {
    /// Configuration file with a [sweep] section.
    pub config: PathBuf,
    /// Output folder (created; refused if it holds another run). Default: results/<config stem>.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Integration backend.
    #[arg(long, value_enum, default_value_t = BackendArg::Auto)]
    pub backend: BackendArg,
    /// Override sweep.instances (sample points, each run once per scenario; for a Saltelli
    /// design the base size n; for a grid a multiple of the number of cells).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub instances: Option<u64>,
    /// Run only shard K of N: the instances i with i mod N = K − 1 (merge with `ridesweep merge`).
    #[arg(long, default_value = "1/1")]
    pub shard: Shard,
    /// Continue an interrupted run in --out (finished batches are kept), or re-derive the
    /// statistics and report of a finished one (`ridesweep report DIR` redoes the report
    /// alone).
    #[arg(long)]
    pub resume: bool,
    /// No progress bar (it is hidden anyway when stderr is not a terminal).
    #[arg(long)]
    pub quiet: bool,
    /// Memory the statistics may hold, bytes (suffix K, M, G or T: powers of 1024). Within
    /// it quantiles are exact (one group of columns read at a time) and the report reads its
    /// rows; beyond it quantiles come from mergeable sketches (0.5 % relative error, said in
    /// summary.csv and report.md), paired differences from one pass over the report
    /// metrics' columns, and sensitivities are computed one output column at a time.
    /// Default: a quarter of the machine's memory, or of this process's limit where one is
    /// smaller (ulimit -v or -d, the cgroup's memory.max: a Slurm job's allocation).
    ///
    /// The table's format is the config's `[sweep.output] format`: csv (default) or
    /// parquet, which pays from about 10⁵ instances and for pandas, polars and DuckDB
    /// (`instances/` is one dataset): ≈ 9 kB of CSV per instance with every column, 32 % of
    /// that as Parquet, 20 % with a column selection (`[sweep.output] columns`). With
    /// `[sweep.output] metric_precision = "f32"` (Parquet only; default "f64") the metric
    /// columns are stored as f32, each within 2⁻²⁴ ≈ 6e-8 relative of the computed value:
    /// ≈ 15 % of the CSV with every column; the manifest and report say which results use
    /// the stored values.
    #[arg(long, value_parser = crate::sweep::budget::parse_bytes)]
    pub memory: Option<u64>,
}

impl RunArgs {
    /// The output folder: --out, or results/<config file stem>.
    pub fn out_dir(&self) -> PathBuf {
        super::common::out_dir_or_default(self.out.as_deref(), &self.config, "sweep")
    }
}

/// Runs the sweep with `backend` (the CLI picks it from `--backend`; tests pass a fake).
pub fn run_with_backend(args: &RunArgs, backend: &dyn Backend) -> anyhow::Result<()> {
    if let Some(n) = args.instances {
        super::common::check_counter_limit("--instances", n)?;
    }
    let (cfg, sw) = sweep::load(&args.config, args.instances)?;
    let opts = RunOptions {
        out: args.out_dir(),
        shard: args.shard,
        resume: args.resume,
        progress: !args.quiet,
        memory: args.memory,
    };
    // A sampled point outside its parameter's domain is said against the config's line.
    let r = sweep::run_sweep(&cfg, &sw, backend, &opts)
        .map_err(|e| crate::config::load::in_config(&args.config, e))?;
    // The sweep has written its results; the report is derived from them.
    crate::report::write_report_with(&opts.out, args.memory)?;
    eprintln!(
        "{}: {} instances ({} diverged; {} batches computed, {} resumed) → report.md",
        opts.out.display(),
        r.instances,
        r.diverged,
        r.computed_batches,
        r.resumed_batches
    );
    Ok(())
}

/// Makes the backend `--backend` names (tests hand in their own).
pub type BackendFactory = fn(BackendArg) -> anyhow::Result<Box<dyn Backend>>;

/// Runs `ridesweep run` with the backend that `factory` makes for `--backend`.
pub fn run_with_factory(args: &RunArgs, factory: BackendFactory) -> anyhow::Result<()> {
    // The config is checked before a backend (possibly a GPU) is started; an --instances
    // beyond the counters is said of the flag, not of the key it overrides.
    if let Some(n) = args.instances {
        super::common::check_counter_limit("--instances", n)?;
    }
    sweep::load(&args.config, args.instances)?;
    let backend = factory(args.backend)?;
    run_with_backend(args, backend.as_ref())
}

/// `ridesweep run` with the default factory ([`default_backend`]).
pub fn run(args: &RunArgs) -> anyhow::Result<()> {
    run_with_factory(args, default_backend)
}

/// The default backend factory: [`crate::gpu::select_backend`] (`auto` takes a GPU
/// adapter where one exists, else the CPU path and says how to get one).
pub fn default_backend(choice: BackendArg) -> anyhow::Result<Box<dyn Backend>> {
    Ok(crate::gpu::select_backend(choice)?)
}
