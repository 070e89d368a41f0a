//! `ridesweep freq`: frequency responses of the linearised model to the configured road —
//! response PSDs, transmissibilities, rms and 1/3-octave band rms — as CSV and SVG.

use std::path::PathBuf;

use crate::analysis::freq_report::{compute, write_all, FreqSetup};
use crate::analysis::modes::state_eigen;
use crate::analysis::FreqModel;
use crate::config::load_config;
use crate::model::description::{DOF_PELVIS, DOF_SEAT};
use crate::sim::Scenario;

/// Arguments of `ridesweep freq`.
#[derive(clap::Args, Debug, Clone)]
pub struct FreqArgs {
    /// Configuration file (TOML).
    pub config: PathBuf,
    /// Output folder for transmissibility.csv, response_psd.csv, rms.csv and the SVG charts.
    /// Created if missing; a folder holding anything but an earlier `freq`'s output is refused.
    #[arg(long, default_value = "results/freq")]
    pub out: PathBuf,
    /// Overwrite the files of a folder that `freq` did not write (refused otherwise).
    #[arg(long)]
    pub force: bool,
    /// Lowest frequency of the tables and charts, Hz (at least 0.001 Hz).
    #[arg(long, default_value_t = 0.1)]
    pub fmin: f64,
    /// Highest frequency of the tables and charts, Hz (at most 10 000 Hz).
    #[arg(long, default_value_t = 100.0)]
    pub fmax: f64,
    /// Number of log-spaced frequencies, 16 to 100 000 (the charts and the 1/3-octave band
    /// integrals need at least a few per decade).
    #[arg(long, default_value_t = 400)]
    pub points: usize,
    /// Forward speed, m/s (default: the config's simulation.speed_mps).
    #[arg(long)]
    pub speed: Option<f64>,
}

/// Runs `ridesweep freq`.
pub fn run(args: &FreqArgs) -> anyhow::Result<()> {
    check_range(args)?;
    let cfg = load_config(&args.config)?;
    let scn = Scenario::new(cfg).map_err(|e| crate::config::load::in_config(&args.config, e))?;
    let speed = args.speed.unwrap_or(scn.config.simulation.speed_mps);
    if !(speed > 0.0 && speed.is_finite()) {
        anyhow::bail!("--speed must be positive, got {speed}");
    }
    let ctrl = scn.base_control();
    let fm = FreqModel::new(&scn, &ctrl, speed, scn.base_c()?);
    let unstable: Vec<_> = state_eigen(&fm.lin, &scn.model.inertia)
        .map_err(|e| crate::config::load::in_config(&args.config, e))?
        .into_iter()
        .filter(|e| e.unstable)
        .collect();
    for e in &unstable {
        eprintln!(
            "WARNING: closed loop UNSTABLE ({}): the frequency response is not a steady state",
            e.describe()
        );
    }
    let setup = FreqSetup {
        f_min_hz: args.fmin,
        f_max_hz: args.fmax,
        points: args.points,
    };
    let res = compute(&fm, &setup);
    // A result that overflowed is an error naming the inputs, never a table of NaN.
    if let Some(r) = res.rms.iter().find(|r| {
        !(r.rms_continuous.is_finite() && r.rms_discrete.is_finite())
            || r.bands.iter().any(|b| !b.is_finite())
    }) {
        anyhow::bail!(
            "{}: the rms of `{}` is not finite ({} {}): the model or road values are out of \
             range for --fmin {} Hz to --fmax {} Hz",
            args.config.display(),
            r.output,
            r.rms_continuous,
            r.unit,
            args.fmin,
            args.fmax
        );
    }
    crate::sweep::fsio::claim_output_dir(&args.out, "freq", args.force)?;
    let files = write_all(&res, &fm, &args.out)?;
    crate::outln!(
        "road C = {:.4e} m³, q = {}, {} tracks, V = {speed} m/s",
        fm.road.c,
        fm.road.q,
        crate::sweep::units::config_name(&fm.road.tracks)
    )?;
    crate::outln!(
        "{:<16} {:>12} {:>12} {:>10}",
        "output",
        "rms (cont.)",
        "rms (disc.)",
        "unit"
    )?;
    for i in [0, DOF_SEAT, DOF_PELVIS, DOF_PELVIS + 4, DOF_PELVIS + 8] {
        let r = &res.rms[i];
        crate::outln!(
            "{:<16} {:>12.4e} {:>12.4e} {:>10}",
            r.output,
            r.rms_continuous,
            r.rms_discrete,
            r.unit
        )?;
    }
    for f in files {
        crate::outln!("wrote {}", f.display())?;
    }
    Ok(())
}

/// Lowest and highest frequencies and point counts `freq` accepts: below 1 mHz the road's
/// wavelengths exceed any l_max, above 10 kHz any RK4 step, and 16 points are the fewest
/// that give every chart a line.
const F_RANGE_HZ: (f64, f64) = (1e-3, 1e4);
const POINTS: (usize, usize) = (16, 100_000);

/// Refuses a frequency range or point count outside what the tables and charts can hold,
/// before anything is computed or written.
fn check_range(args: &FreqArgs) -> anyhow::Result<()> {
    use crate::config::bounds::show;
    let (lo, hi) = F_RANGE_HZ;
    for (flag, v) in [("--fmin", args.fmin), ("--fmax", args.fmax)] {
        if !(v.is_finite() && (lo..=hi).contains(&v)) {
            anyhow::bail!("{flag} {} Hz: must lie in [{lo}, {hi}] Hz", show(v));
        }
    }
    if args.fmax <= args.fmin {
        anyhow::bail!(
            "need --fmin < --fmax, got {} Hz and {} Hz",
            show(args.fmin),
            show(args.fmax)
        );
    }
    if !(POINTS.0..=POINTS.1).contains(&args.points) {
        anyhow::bail!(
            "--points {}: must lie in {}..={} log-spaced frequencies",
            args.points,
            POINTS.0,
            POINTS.1
        );
    }
    Ok(())
}
