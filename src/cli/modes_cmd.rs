//! `ridesweep modes`: natural frequencies, eigenvalues, the RK4 step limit and the
//! parameter sanity report of the linearised model.

use std::path::PathBuf;

use anyhow::Context;

use crate::analysis::modal_report;
use crate::config::load_config;
use crate::sim::Scenario;

/// Which controller the state matrix includes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ControllerChoice {
    /// The passive suspension.
    Passive,
    /// The sliding-mode controller with the config's gains and τ.
    SlidingMode,
    /// Whatever the config's `[controller] kind` says.
    Config,
}

/// Arguments of `ridesweep modes`.
#[derive(clap::Args, Debug, Clone)]
pub struct ModesArgs {
    /// Configuration file (TOML).
    pub config: PathBuf,
    /// Print the report as JSON (keys modes[], eigenvalues[], fastest_eigenvalue_per_s,
    /// rk4_dt_limit_s, unstable[], sanity) instead of text.
    #[arg(long)]
    pub json: bool,
    /// Controller of the linearised model (the undamped modes are always the passive
    /// structure's).
    #[arg(long, value_enum, default_value_t = ControllerChoice::Config)]
    pub controller: ControllerChoice,
}

/// Runs `ridesweep modes`.
pub fn run(args: &ModesArgs) -> anyhow::Result<()> {
    let cfg = load_config(&args.config)?;
    let scn = Scenario::new(cfg).map_err(|e| crate::config::load::in_config(&args.config, e))?;
    let mut ctrl = scn.base_control();
    match args.controller {
        ControllerChoice::Passive => ctrl.active = false,
        ControllerChoice::SlidingMode => ctrl.active = true,
        ControllerChoice::Config => {}
    }
    let report = modal_report(&scn.model, &ctrl)
        .map_err(|e| crate::config::load::in_config(&args.config, e))?;
    if args.json {
        crate::outln!(
            "{}",
            serde_json::to_string_pretty(&report).context("serialising the report")?
        )?;
    } else {
        crate::out!("{}", report.to_text())?;
    }
    // Loudly, and on stderr too, so that a JSON consumer's terminal still shows it.
    for e in &report.unstable {
        eprintln!("WARNING: closed loop UNSTABLE: {}", e.describe());
    }
    if scn.dt > report.rk4_dt_limit_s {
        eprintln!(
            "WARNING: simulation.dt_s = {} s exceeds the RK4 limit {:.4e} s",
            scn.dt, report.rk4_dt_limit_s
        );
    }
    Ok(())
}
