//! `ridesweep biodynamics`: the occupant of a config checked against the published
//! seated-body responses — apparent mass, driving-point impedance and seat-to-head
//! transmissibility on a rigid seat, floor-to-seat transmissibility with the cushion, static
//! deflections, peaks and deviations from ISO 5982 and Fairley & Griffin.

use std::path::PathBuf;

use anyhow::Context;

use crate::analysis::biodynamics::biodynamics;
use crate::analysis::biodynamics_report::write_all;
use crate::config::load_config;
use crate::sim::Scenario;

/// Arguments of `ridesweep biodynamics`.
///
/// Example: `ridesweep biodynamics configs/occupant_calibrated.toml --out runs/bio`
/// writes responses.csv, static_deflection.csv, deviations.csv, biodynamics.json and five
/// SVG charts with the reference curves drawn in.
#[derive(clap::Args, Debug, Clone)]
pub struct BiodynamicsArgs {
    /// Configuration file (TOML); only its [model] is used.
    pub config: PathBuf,
    /// Folder for the CSV tables, the JSON summary and the SVG charts (created; an earlier
    /// biodynamics folder is reused; one holding anything else is refused, unless --force).
    /// Without it nothing is written.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Overwrite this command's files in a non-empty --out folder (other files are left alone).
    #[arg(long)]
    pub force: bool,
    /// Print the summary as JSON (peaks with freq_hz and value — null when the largest value
    /// lies at an end of 0.5–20 Hz —, rigid_seat_sag_m, links[] with static_deflection_m,
    /// deviations[] with worst_modulus and worst_phase_deg) instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Runs `ridesweep biodynamics`.
pub fn run(args: &BiodynamicsArgs) -> anyhow::Result<()> {
    let cfg = load_config(&args.config)?;
    let scn = Scenario::new(cfg).map_err(|e| crate::config::load::in_config(&args.config, e))?;
    // The folder is claimed before any output, as simulate and freq do: a folder holding
    // files of another kind is refused with their names, before anything is printed.
    if let Some(dir) = &args.out {
        crate::sweep::fsio::claim_output_dir(dir, "biodynamics", args.force)?;
    }
    let b = biodynamics(&scn.model);
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&b.summary).context("serialising the summary")?
        );
    } else {
        print!("{}", b.summary.to_text());
    }
    if let Some(dir) = &args.out {
        for f in write_all(&b, dir)? {
            eprintln!("wrote {}", f.display());
        }
    }
    Ok(())
}
