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
    let g = |v: f64| format!("{v:.6e}");
    let deg = |v: f64| format!("{v:.3}");
    let m0 = b.summary.apparent_mass_at_0_5hz_kg;
    let mut written = Vec::new();

    let path = dir.join(FILES[0]);
    let rows = b
        .points
        .iter()
        .map(|p| {
            let (h, fg) = (iso5982_stht(p.f_hz), fairley_griffin_am(p.f_hz));
            vec![
                g(p.f_hz),
                g(p.apparent_mass.norm()),
                deg(p.apparent_mass.arg().to_degrees()),
                g(p.apparent_mass.norm() / m0),
                g(p.impedance.norm()),
                deg(p.impedance.arg().to_degrees()),
                g(p.stht.norm()),
                deg(p.stht.arg().to_degrees()),
                g(p.floor_to_seat.norm()),
                deg(p.floor_to_seat.arg().to_degrees()),
                g(h.norm()),
                deg(h.arg().to_degrees()),
                g(fg.norm()),
                deg(fg.arg().to_degrees()),
            ]
        })
        .collect();
    write_csv(
        &path,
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
    written.push(path);

    let path = dir.join(FILES[1]);
    let rows = b
        .summary
        .links
        .iter()
        .map(|l| {
            vec![
                l.name.clone(),
                g(l.k),
                g(l.carried_mass_kg),
                g(l.static_deflection_m),
                l.occupant_or_seat.to_string(),
            ]
        })
        .collect();
    write_csv(
        &path,
        &[
            "link",
            "k_N_per_m",
            "carried_mass_kg",
            "static_deflection_m",
            "occupant_or_seat",
        ],
        rows,
    )?;
    written.push(path);

    let path = dir.join(FILES[2]);
    let rows = b
        .summary
        .deviations
        .iter()
        .flat_map(|d| {
            d.points.iter().map(|p| {
                vec![
                    d.response.clone(),
                    d.reference.clone(),
                    g(p.freq_hz),
                    g(p.model),
                    g(p.reference),
                    g(p.model - p.reference),
                    deg(p.model_phase_deg),
                    deg(p.reference_phase_deg),
                ]
            })
        })
        .collect();
    write_csv(
        &path,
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
    written.push(path);

    let path = dir.join(FILES[3]);
    let json = serde_json::to_string_pretty(&b.summary)
        .map_err(|e| Error::Other(format!("serialising the summary: {e}")))?;
    std::fs::write(&path, json + "\n").map_err(|e| Error::io(&path, e))?;
    written.push(path);

    let series = |f: &dyn Fn(&super::biodynamics::PointResponse) -> f64| {
        b.points.iter().map(|p| (p.f_hz, f(p))).collect::<Vec<_>>()
    };
    let path = dir.join(FILES[4]);
    semilog_chart(
        &path,
        "Seat-to-head transmissibility, rigid seat",
        "|a_head / a_seat| (-)",
        &[
            Curve {
                name: "model",
                points: series(&|p| p.stht.norm()),
                reference: false,
            },
            Curve {
                name: ISO5982_NAME,
                points: series(&|p| iso5982_stht(p.f_hz).norm()),
                reference: true,
            },
        ],
    )?;
    written.push(path);

    let path = dir.join(FILES[5]);
    semilog_chart(
        &path,
        "Normalised apparent mass, rigid seat (÷ its 0.5 Hz modulus)",
        "|M(f)| / |M(0.5 Hz)| (-)",
        &[
            Curve {
                name: "model",
                points: series(&|p| p.apparent_mass.norm() / m0),
                reference: false,
            },
            Curve {
                name: FG_NAME,
                points: series(&|p| fairley_griffin_am(p.f_hz).norm()),
                reference: true,
            },
        ],
    )?;
    written.push(path);

    let path = dir.join(FILES[6]);
    semilog_chart(
        &path,
        "Phases, rigid seat",
        "phase (degrees)",
        &[
            Curve {
                name: "model STHT",
                points: series(&|p| p.stht.arg().to_degrees()),
                reference: false,
            },
            Curve {
                name: "model apparent mass",
                points: series(&|p| p.apparent_mass.arg().to_degrees()),
                reference: false,
            },
            Curve {
                name: "ISO 5982 STHT",
                points: series(&|p| iso5982_stht(p.f_hz).arg().to_degrees()),
                reference: true,
            },
            Curve {
                name: "Fairley & Griffin apparent mass",
                points: series(&|p| fairley_griffin_am(p.f_hz).arg().to_degrees()),
                reference: true,
            },
        ],
    )?;
    written.push(path);

    let path = dir.join(FILES[7]);
    semilog_chart(
        &path,
        "Driving-point impedance, rigid seat",
        "|F / v| (N·s/m)",
        &[
            Curve {
                name: "model",
                points: series(&|p| p.impedance.norm()),
                reference: false,
            },
            Curve {
                name: "Fairley & Griffin × model's 0.5 Hz mass",
                points: series(&|p| {
                    (fairley_griffin_am(p.f_hz) * m0 * std::f64::consts::TAU * p.f_hz).norm()
                }),
                reference: true,
            },
        ],
    )?;
    written.push(path);

    let path = dir.join(FILES[8]);
    semilog_chart(
        &path,
        "Floor-to-seat-surface transmissibility, with the cushion",
        "|a_seat / a_floor| (-)",
        &[Curve {
            name: "model",
            points: series(&|p| p.floor_to_seat.norm()),
            reference: false,
        }],
    )?;
    written.push(path);
    Ok(written)
}
