//! `ridesweep calibrate`: fits one stiffness scale and one damping scale per link group of
//! the occupant (pelvis–seat, spine, viscera, torso, arms) to the ISO 5982 seat-to-head
//! transmissibility and the Fairley & Griffin apparent mass, then the seat cushion to a
//! floor-to-seat peak, and writes a config overlay that builds on the input config.

use std::path::PathBuf;

use crate::analysis::biodynamics::{biodynamics, BiodynamicsSummary};
use crate::calibrate::overlay::{
    overlay_text, relative_path, residual_lines, round_step_below, swap_text, OverlayContext,
};
use crate::calibrate::{calibrate, Calibration, Start, SwapChoice};
use crate::config::{load_config, parse_config, Config};
use crate::model::ModelDescription;
use crate::sim::Scenario;

/// Arguments of `ridesweep calibrate`.
///
/// Example: `ridesweep calibrate configs/paper.toml --out configs/occupant_calibrated.toml`
/// (about a minute in a release build). The overlay holds `base = "<CONFIG>"` and the fitted
/// keys, each with a comment; load it like any config.
#[derive(clap::Args, Debug, Clone)]
pub struct CalibrateArgs {
    /// Configuration file (TOML) whose [model] is the starting point; scales are relative to it.
    pub config: PathBuf,
    /// Overlay file to write (refused if it exists, unless --force).
    #[arg(long)]
    pub out: PathBuf,
    /// Overwrite an existing --out file.
    #[arg(long)]
    pub force: bool,
    /// Starting point: the best points of a coarse grid (default), or the config's own values.
    #[arg(long, value_enum, default_value_t = Start::Grid)]
    pub start: Start,
    /// k15 ↔ k159: fit both assignments and keep the better (auto), or only one.
    #[arg(long, value_enum, default_value_t = SwapChoice::Auto)]
    pub k15_k159: SwapChoice,
}

/// Runs `ridesweep calibrate`.
pub fn run(args: &CalibrateArgs) -> anyhow::Result<()> {
    if args.out.exists() && !args.force {
        anyhow::bail!(
            "{}: exists; choose a new file or pass --force to overwrite it",
            args.out.display()
        );
    }
    let cfg = load_config(&args.config)?;
    let scn =
        Scenario::new(cfg.clone()).map_err(|e| crate::config::load::in_config(&args.config, e))?;
    let t0 = std::time::Instant::now();
    let cal = calibrate(&cfg.model, args.k15_k159, args.start);
    let secs = t0.elapsed().as_secs_f64();
    let desc = ModelDescription::from_config(&cal.fitted);
    let bio = biodynamics(&desc);
    let limits = fitted_step_limits(&cfg, &cal)?;
    let limit = limits.0.min(limits.1);
    let new_dt = (scn.dt > 0.8 * limit).then(|| round_step_below(limit));
    let text = overlay_text(
        &cal,
        &OverlayContext {
            base: overlay_base(args),
            command: overlay_command(args),
            summary: &bio.summary,
            rk4_limits_s: limits,
            start_dt_s: scn.dt,
            new_dt_s: new_dt,
        },
    );
    // The overlay must load as written: parse it against its own location before saving.
    parse_config(&text, &args.out)
        .map_err(|e| anyhow::anyhow!("the overlay does not load ({e}); nothing written"))?;
    std::fs::write(&args.out, &text).map_err(|e| anyhow::anyhow!("{}: {e}", args.out.display()))?;
    print_calibration(&cal, &bio.summary, secs);
    println!(
        "RK4 step limit: {:.4e} s passive, {:.4e} s sliding-mode{}",
        limits.0,
        limits.1,
        new_dt.map_or(String::new(), |d| format!("; overlay sets dt_s = {d:e} s"))
    );
    println!("wrote {}", args.out.display());
    Ok(())
}

/// The fitted set's RK4 step limits, s: (passive, sliding-mode controller).
fn fitted_step_limits(cfg: &Config, cal: &Calibration) -> anyhow::Result<(f64, f64)> {
    let mut fitted_cfg = cfg.clone();
    fitted_cfg.model = cal.fitted.clone();
    let fitted = Scenario::new(fitted_cfg)?;
    let mut smc = fitted.base_control();
    smc.active = true;
    let mut passive = smc;
    passive.active = false;
    Ok((fitted.step_limit(&passive)?, fitted.step_limit(&smc)?))
}

/// The overlay's `base`: the config's path relative to the overlay's folder, with `/`.
fn overlay_base(args: &CalibrateArgs) -> String {
    let out_dir = args
        .out
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("."));
    let base = relative_path(&out_dir, &args.config);
    base.display().to_string().replace('\\', "/")
}

/// The command line that wrote the overlay, as its header names it.
fn overlay_command(args: &CalibrateArgs) -> String {
    format!(
        "ridesweep calibrate {} --out {} --start {:?} --k15-k159 {:?}",
        args.config.display(),
        args.out.display(),
        args.start,
        args.k15_k159
    )
    .to_lowercase()
}

/// Prints the run: time and evaluations, the k15 ↔ k159 choice, the optimiser's runs, the
/// fitted scales per group and the residuals per reference.
fn print_calibration(cal: &Calibration, summary: &BiodynamicsSummary, secs: f64) {
    println!(
        "calibrated in {secs:.1} s ({} residual evaluations)",
        cal.evaluations
    );
    println!("k15 ↔ k159: {}", swap_text(cal));
    for l in &cal.terminations {
        println!("  {l}");
    }
    println!("fitted scales (stiffness × , damping ×):");
    for g in crate::calibrate::groups::OCCUPANT_GROUPS
        .iter()
        .chain([crate::calibrate::Group::Cushion].iter())
    {
        let (k, c) = cal.scales.of(*g);
        println!("  {:<12} k × {k:>10.4}   c × {c:>10.4}", g.name());
    }
    println!("residuals per reference:");
    for l in residual_lines(summary) {
        println!("  {l}");
    }
}
