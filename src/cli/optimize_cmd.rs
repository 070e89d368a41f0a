//! `ridesweep optimize CONFIG`: robust design of controller settings over the road
//! distribution of the config's `[sweep]`, driven by its `[optimize]` table.

use std::path::PathBuf;

use crate::optimize::{self, FrontSpec, Options};
use crate::sim::Backend;

use super::run_cmd::{default_backend, BackendArg, BackendFactory};

/// Options of `ridesweep optimize`.
#[derive(clap::Args, Clone, Debug)]
pub struct OptimizeArgs {
    /// Configuration file with a [sweep] section (the road distribution: classes or C,
    /// speeds, seed) and an [optimize] table (variables, objective, constraints; see
    /// configs/study_gain_design.toml).
    pub config: PathBuf,
    /// Output folder (created; refused if it holds anything else). Default:
    /// results/<config stem>.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Integration backend (the GPU is the faster on every adapter measured; `auto` takes
    /// it where an adapter exists).
    #[arg(long, value_enum, default_value_t = BackendArg::Auto)]
    pub backend: BackendArg,
    /// Continue the search recorded in --out (history.csv is replayed: the same seed gives
    /// the same best.toml as an uninterrupted run).
    #[arg(long)]
    pub resume: bool,
    /// An ε-constraint front: NAME=LO..HI:N steps the limit of the constraint named NAME
    /// (a chance constraint's threshold `above`, a risk constraint's `limit` or
    /// `limit_vs_passive`) over N values from LO to HI and repeats the search at each,
    /// warm-started from the previous point's best or least-infeasible candidate (the first
    /// from the main search's); each point's candidate is checked out of sample, feasible or
    /// not, so that every point of front.csv carries numbers.
    /// May be given more than once. Example: --front travel=0.05..0.12:4
    #[arg(long, value_parser = clap::value_parser!(FrontSpec))]
    pub front: Vec<FrontSpec>,
    /// No progress bars (hidden anyway when stderr is not a terminal).
    #[arg(long)]
    pub quiet: bool,
}

impl clap::builder::ValueParserFactory for FrontSpec {
    type Parser = clap::builder::ValueParser;
    fn value_parser() -> Self::Parser {
        clap::builder::ValueParser::new(|s: &str| s.parse::<FrontSpec>())
    }
}

impl OptimizeArgs {
    /// The output folder: --out, or results/<config file stem>.
    pub fn out_dir(&self) -> PathBuf {
        super::common::out_dir_or_default(self.out.as_deref(), &self.config, "optimize")
    }
}

/// Runs the command with `backend` (tests hand in a fake).
pub fn run_with_backend(args: &OptimizeArgs, backend: &dyn Backend) -> anyhow::Result<()> {
    let loaded = optimize::load(&args.config)?;
    let opts = Options {
        out: args.out_dir(),
        resume: args.resume,
        progress: !args.quiet,
        fronts: args.front.clone(),
    };
    let r = optimize::optimize(&loaded, backend, &opts)?;
    let scn = crate::sim::Scenario::new(loaded.cfg.clone())?;
    let problem = optimize::evaluate::Problem::new(&loaded.cfg, &loaded.sw, &loaded.opt, &scn)?;
    optimize::outputs::write_all(&loaded, &opts.out, &problem, &r)?;
    optimize::report::write(&loaded, &opts.out, &problem, &r)?;
    let what = match (&r.best, r.checks.iter().find(|c| c.name == "best")) {
        (Some(_), Some(c)) => format!(
            "best {} = {} out of sample ({})",
            loaded.opt.objective.label(),
            c.objective
                .map_or("—".into(), |o| format!("{:.4}", o.value)),
            if c.judgement.feasible() {
                "every constraint holds"
            } else {
                "a constraint fails out of sample"
            }
        ),
        _ => format!(
            "infeasible: constraint `{}` binds",
            r.binding.as_ref().map_or("—".into(), |b| b.0.clone())
        ),
    };
    eprintln!(
        "{}: {} candidates recorded, {} evaluated now ({} unstable, not simulated); {what} → report.md",
        opts.out.display(),
        r.rows.len(),
        r.work.candidates,
        r.work.rejected_unstable
    );
    Ok(())
}

/// The synthetic backend is a rehearsal of the sweep pipeline: its closed-form rows are no
/// simulation of the car, so a "best design" found on them would be a design of no car,
/// and best.toml is made to be used as a config. Refused, naming the flag.
fn refuse_rehearsal(backend: BackendArg) -> anyhow::Result<()> {
    if backend == BackendArg::Synthetic {
        anyhow::bail!(
            "--backend synthetic: a rehearsal of the sweep pipeline, not physics (its \
             closed-form rows simulate no car, so best.toml would hold a design of no car); \
             optimize needs --backend auto, gpu or cpu"
        );
    }
    Ok(())
}

/// Runs `ridesweep optimize` with the backend that `factory` makes.
pub fn run_with_factory(args: &OptimizeArgs, factory: BackendFactory) -> anyhow::Result<()> {
    refuse_rehearsal(args.backend)?;
    // The config is checked before a backend (possibly a GPU) is started.
    optimize::load(&args.config)?;
    let backend = factory(args.backend)?;
    run_with_backend(args, backend.as_ref())
}

/// `ridesweep optimize` with the default backend.
pub fn run(args: &OptimizeArgs) -> anyhow::Result<()> {
    run_with_factory(args, default_backend)
}
