//! The files of `ridesweep biodynamics`: the responses and the references as CSV, the
//! static deflections, the deviations at the 1/3-octave frequencies, the JSON summary and
//! SVG charts with the reference curves drawn in.
//!
//! Units: apparent mass kg, impedance N·s/m, transmissibilities dimensionless, phases
//! degrees, frequencies Hz, deflections m.

use std::path::{Path, PathBuf};

use super::biodynamics::{Biodynamics, FG_NAME, ISO5982_NAME};
use super::biodynamics_plots::{semilog_chart, Curve};
use super::biodynamics_refs::{fairley_griffin_am, iso5982_stht};
use crate::error::{Error, Result};

/// Names of the files written (so `--force` overwrites exactly these).
pub const FILES: [&str; 9] = [
    "responses.csv",
    "static_deflection.csv",
    "deviations.csv",
    "biodynamics.json",
    "stht.svg",
    "apparent_mass.svg",
    "phase.svg",
    "impedance.svg",
    "floor_to_seat.svg",
];

fn csv_err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Other(format!("{}: writing CSV failed: {e}", path.display()))
}

fn write_csv(path: &Path, header: &[&str], rows: Vec<Vec<String>>) -> Result<()> {
    let mut w = csv::Writer::from_path(path).map_err(|e| csv_err(path, e))?;
    w.write_record(header).map_err(|e| csv_err(path, e))?;
    for r in rows {
        w.write_record(&r).map_err(|e| csv_err(path, e))?;
    }
    w.flush().map_err(|e| Error::io(path, e))
}

/// Writes every file into `dir` (prepared by [`prepare_out`]); returns the paths.
pub fn write_all(b: &Biodynamics, dir: &Path) -> Result<Vec<PathBuf>> {
    // One writer per file, in [`FILES`] order.
    let writers: [fn(&Biodynamics, &Path) -> Result<()>; 9] = [
        write_responses,
        write_static_deflections,
        write_deviations,
        write_summary_json,
        write_stht_chart,
        write_apparent_mass_chart,
        write_phase_chart,
        write_impedance_chart,
        write_floor_to_seat_chart,
    ];
    let mut written = Vec::new();
    for (name, write) in FILES.iter().zip(writers) {
        let path = dir.join(name);
        write(b, &path)?;
        written.push(path);
    }
    Ok(written)
}

/// A number in the CSV files: 7 significant digits, exponent form.
fn sci(v: f64) -> String {
    format!("{v:.6e}")
}

/// A phase in the CSV files, degrees to 3 decimals.
fn deg(v: f64) -> String {
    format!("{v:.3}")
}

/// One response against frequency, a chart's curve.
fn series(
    b: &Biodynamics,
    f: &dyn Fn(&super::biodynamics::PointResponse) -> f64,
) -> Vec<(f64, f64)> {
    b.points.iter().map(|p| (p.f_hz, f(p))).collect::<Vec<_>>()
}

/// The responses and the reference curves at every frequency, one row each.
fn write_responses(b: &Biodynamics, path: &Path) -> Result<()> {
    let m0 = b.summary.apparent_mass_at_0_5hz_kg;
    let rows = b
        .points
        .iter()
        .map(|p| {
            let (h, fg) = (iso5982_stht(p.f_hz), fairley_griffin_am(p.f_hz));
            vec![
                sci(p.f_hz),
                sci(p.apparent_mass.norm()),
                deg(p.apparent_mass.arg().to_degrees()),
                sci(p.apparent_mass.norm() / m0),
                sci(p.impedance.norm()),
                deg(p.impedance.arg().to_degrees()),
                sci(p.stht.norm()),
                deg(p.stht.arg().to_degrees()),
                sci(p.floor_to_seat.norm()),
                deg(p.floor_to_seat.arg().to_degrees()),
                sci(h.norm()),
                deg(h.arg().to_degrees()),
                sci(fg.norm()),
                deg(fg.arg().to_degrees()),
            ]
        })
        .collect();
    write_csv(
        path,
        &[
            "freq_hz",
            "apparent_mass_kg",
            "apparent_mass_phase_deg",
            "normalised_apparent_mass",
            "impedance_Ns_per_m",
            "impedance_phase_deg",
            "stht",
            "stht_phase_deg",
            "floor_to_seat",
            "floor_to_seat_phase_deg",
            "iso5982_stht",
            "iso5982_stht_phase_deg",
            "fairley_griffin_normalised_apparent_mass",
            "fairley_griffin_phase_deg",
        ],
        rows,
    )?;
    Ok(())
}

/// Each link's stiffness, carried mass and static deflection.
fn write_static_deflections(b: &Biodynamics, path: &Path) -> Result<()> {
    let rows = b
        .summary
        .links
        .iter()
        .map(|l| {
            vec![
                l.name.clone(),
                sci(l.k),
                sci(l.carried_mass_kg),
                sci(l.static_deflection_m),
                l.occupant_or_seat.to_string(),
            ]
        })
        .collect();
    write_csv(
        path,
        &[
            "link",
            "k_N_per_m",
            "carried_mass_kg",
            "static_deflection_m",
            "occupant_or_seat",
        ],
        rows,
    )?;
    Ok(())
}

/// The deviations from the references at the 1/3-octave frequencies.
fn write_deviations(b: &Biodynamics, path: &Path) -> Result<()> {
    let rows = b
        .summary
        .deviations
        .iter()
        .flat_map(|d| {
            d.points.iter().map(|p| {
                vec![
                    d.response.clone(),
                    d.reference.clone(),
                    sci(p.freq_hz),
                    sci(p.model),
                    sci(p.reference),
                    sci(p.model - p.reference),
                    deg(p.model_phase_deg),
                    deg(p.reference_phase_deg),
                ]
            })
        })
        .collect();
    write_csv(
        path,
        &[
            "response",
            "reference",
            "freq_hz",
            "model",
            "reference_value",
            "difference",
            "model_phase_deg",
            "reference_phase_deg",
        ],
        rows,
    )?;
    Ok(())
}

/// The JSON summary.
fn write_summary_json(b: &Biodynamics, path: &Path) -> Result<()> {
    let json = serde_json::to_string_pretty(&b.summary)
        .map_err(|e| Error::Other(format!("serialising the summary: {e}")))?;
    std::fs::write(path, json + "\n").map_err(|e| Error::io(path, e))?;
    Ok(())
}

/// The seat-to-head transmissibility chart, ISO 5982 drawn in.
fn write_stht_chart(b: &Biodynamics, path: &Path) -> Result<()> {
    semilog_chart(
        path,
        "Seat-to-head transmissibility, rigid seat",
        "|a_head / a_seat| (-)",
        &[
            Curve {
                name: "model",
                points: series(b, &|p| p.stht.norm()),
                reference: false,
            },
            Curve {
                name: ISO5982_NAME,
                points: series(b, &|p| iso5982_stht(p.f_hz).norm()),
                reference: true,
            },
        ],
    )?;
    Ok(())
}

/// The normalised apparent mass chart, Fairley & Griffin drawn in.
fn write_apparent_mass_chart(b: &Biodynamics, path: &Path) -> Result<()> {
    let m0 = b.summary.apparent_mass_at_0_5hz_kg;
    semilog_chart(
        path,
        "Normalised apparent mass, rigid seat (÷ its 0.5 Hz modulus)",
        "|M(f)| / |M(0.5 Hz)| (-)",
        &[
            Curve {
                name: "model",
                points: series(b, &|p| p.apparent_mass.norm() / m0),
                reference: false,
            },
            Curve {
                name: FG_NAME,
                points: series(b, &|p| fairley_griffin_am(p.f_hz).norm()),
                reference: true,
            },
        ],
    )?;
    Ok(())
}

/// The phases chart: the model's and the references'.
fn write_phase_chart(b: &Biodynamics, path: &Path) -> Result<()> {
    semilog_chart(
        path,
        "Phases, rigid seat",
        "phase (degrees)",
        &[
            Curve {
                name: "model STHT",
                points: series(b, &|p| p.stht.arg().to_degrees()),
                reference: false,
            },
            Curve {
                name: "model apparent mass",
                points: series(b, &|p| p.apparent_mass.arg().to_degrees()),
                reference: false,
            },
            Curve {
                name: "ISO 5982 STHT",
                points: series(b, &|p| iso5982_stht(p.f_hz).arg().to_degrees()),
                reference: true,
            },
            Curve {
                name: "Fairley & Griffin apparent mass",
                points: series(b, &|p| fairley_griffin_am(p.f_hz).arg().to_degrees()),
                reference: true,
            },
        ],
    )?;
    Ok(())
}

/// The driving-point impedance chart, Fairley & Griffin scaled by the model's mass.
fn write_impedance_chart(b: &Biodynamics, path: &Path) -> Result<()> {
    let m0 = b.summary.apparent_mass_at_0_5hz_kg;
    semilog_chart(
        path,
        "Driving-point impedance, rigid seat",
        "|F / v| (N·s/m)",
        &[
            Curve {
                name: "model",
                points: series(b, &|p| p.impedance.norm()),
                reference: false,
            },
            Curve {
                name: "Fairley & Griffin × model's 0.5 Hz mass",
                points: series(b, &|p| {
                    (fairley_griffin_am(p.f_hz) * m0 * std::f64::consts::TAU * p.f_hz).norm()
                }),
                reference: true,
            },
        ],
    )?;
    Ok(())
}

/// The floor-to-seat-surface transmissibility chart (with the cushion).
fn write_floor_to_seat_chart(b: &Biodynamics, path: &Path) -> Result<()> {
    semilog_chart(
        path,
        "Floor-to-seat-surface transmissibility, with the cushion",
        "|a_seat / a_floor| (-)",
        &[Curve {
            name: "model",
            points: series(b, &|p| p.floor_to_seat.norm()),
            reference: false,
        }],
    )?;
    Ok(())
}
