//! The files of `ridesweep freq`: response PSDs, transmissibilities and rms values as CSV,
//! and their SVG charts.
//!
//! Units: PSDs are one-sided per Hz (S_Hz(f) = 2π S_ω(2πf)), so that ∫ S_Hz df is the
//! variance; accelerations in m/s² (rad/s² for pitch and roll); road heights in m.

use std::path::{Path, PathBuf};

use super::bands::{band_edges, third_octave_rms};
use super::freq_response::{
    log_frequencies, output_name, output_unit, FreqModel, N_OUT, OUT_SEAT_ATTACHMENT,
};
use super::plots::{loglog_chart, Series};
use crate::error::{Error, Result};
use crate::model::description::{DOF_BOUNCE, DOF_PELVIS, DOF_SEAT};
use crate::model::{DOF_NAMES, N_DOF};
use crate::sim::metrics::BAND_LABELS;

/// The frequency grid of the tables and charts.
#[derive(Clone, Copy, Debug)]
pub struct FreqSetup {
    /// Lowest frequency, Hz.
    pub f_min_hz: f64,
    /// Highest frequency, Hz.
    pub f_max_hz: f64,
    /// Number of log-spaced points.
    pub points: usize,
}

/// Simpson intervals for the rms over the whole road band (≈ 1000 per decade: converged
/// to 1e-6 for the model's least damped peaks, ζ ≈ 0.15).
pub const RMS_INTERVALS: usize = 3000;

/// rms of one output, and how it splits.
#[derive(Clone, Debug, serde::Serialize)]
pub struct RmsRow {
    /// Output name.
    pub output: String,
    /// Unit of the acceleration.
    pub unit: String,
    /// Continuous road PSD plus the undulation's line.
    pub rms_continuous: f64,
    /// The discrete harmonics actually simulated plus the line (what long runs converge to).
    pub rms_discrete: f64,
    /// Random part alone (continuous PSD).
    pub rms_random: f64,
    /// Undulation's line alone.
    pub rms_line: f64,
    /// 1/3-octave band rms, bands of [`BAND_LABELS`].
    pub bands: Vec<f64>,
}

/// Everything `ridesweep freq` computes.
#[derive(Clone, Debug)]
pub struct FreqResults {
    /// Frequencies of the tables, Hz.
    pub freq_hz: Vec<f64>,
    /// Road height PSD of one track's random part, m²/Hz, per frequency.
    pub road_psd: Vec<f64>,
    /// Response PSD per frequency per output, (unit)²/Hz.
    pub psd: Vec<[f64; N_OUT]>,
    /// Transmissibility columns: (name, per-frequency values).
    pub transmissibility: Vec<(String, Vec<f64>)>,
    /// rms per output.
    pub rms: Vec<RmsRow>,
}

/// Computes the tables.
pub fn compute(fm: &FreqModel, setup: &FreqSetup) -> FreqResults {
    let freq_hz = log_frequencies(setup.f_min_hz, setup.f_max_hz, setup.points);
    let tau = std::f64::consts::TAU;
    let gains: Vec<_> = freq_hz.iter().map(|f| fm.track_gains(tau * f)).collect();
    let road_psd = freq_hz
        .iter()
        .map(|f| tau * fm.road.temporal_psd(tau * f))
        .collect();
    let psd: Vec<[f64; N_OUT]> = gains
        .iter()
        .map(|g| {
            let p = fm.response_psd(g);
            std::array::from_fn(|i| tau * p[i])
        })
        .collect();

    let mut transmissibility = Vec::new();
    for seg in DOF_PELVIS..N_DOF {
        let v = gains
            .iter()
            .map(|g| FreqModel::transmissibility(g, DOF_SEAT, seg))
            .collect();
        transmissibility.push((format!("seat_to_{}", DOF_NAMES[seg]), v));
    }
    let v = gains
        .iter()
        .map(|g| FreqModel::transmissibility(g, OUT_SEAT_ATTACHMENT, DOF_SEAT))
        .collect();
    transmissibility.push(("seat_attachment_to_seat".to_string(), v));
    // Body bounce to seat depends on how the road drives the car (pitch and roll also move
    // the seat's attachment), so it is the ratio of the two outputs' power gains for this
    // road's track relation (the ratio of their response spectra, defined at every f).
    let tracks = fm.road.tracks;
    let v = gains
        .iter()
        .map(|g| (g.random_gain(DOF_SEAT, tracks) / g.random_gain(DOF_BOUNCE, tracks)).sqrt())
        .collect();
    transmissibility.push(("body_bounce_to_seat".to_string(), v));

    let (b0, b1) = fm.road.band();
    let random = fm.random_variance(b0, b1, RMS_INTERVALS);
    let line = fm.line_variance();
    let discrete = fm.mean_square_discrete();
    let bands = third_octave_rms(fm);
    let rms = (0..N_OUT)
        .map(|i| RmsRow {
            output: output_name(i).to_string(),
            unit: output_unit(i).to_string(),
            rms_continuous: (random[i] + line[i]).sqrt(),
            rms_discrete: discrete[i].sqrt(),
            rms_random: random[i].sqrt(),
            rms_line: line[i].sqrt(),
            bands: bands.iter().map(|b| b[i]).collect(),
        })
        .collect();
    FreqResults {
        freq_hz,
        road_psd,
        psd,
        transmissibility,
        rms,
    }
}

fn csv_err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Other(format!("{}: writing CSV failed: {e}", path.display()))
}

fn write_csv(
    path: &Path,
    header: &[String],
    rows: impl Iterator<Item = Vec<String>>,
) -> Result<()> {
    let mut w = csv::Writer::from_path(path).map_err(|e| csv_err(path, e))?;
    w.write_record(header).map_err(|e| csv_err(path, e))?;
    for r in rows {
        w.write_record(&r).map_err(|e| csv_err(path, e))?;
    }
    w.flush().map_err(|e| Error::io(path, e))
}

/// Writes the CSV tables and SVG charts into `dir` (created if missing); returns the paths.
pub fn write_all(res: &FreqResults, fm: &FreqModel, dir: &Path) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let mut written = Vec::new();
    let path = dir.join("response_psd.csv");
    write_response_psd_csv(res, &path)?;
    written.push(path);
    let path = dir.join("transmissibility.csv");
    write_transmissibility_csv(res, &path)?;
    written.push(path);
    let path = dir.join("rms.csv");
    write_rms_csv(res, &path)?;
    written.push(path);
    let path = dir.join("response_psd.svg");
    write_response_psd_chart(res, fm, &path)?;
    written.push(path);
    let path = dir.join("transmissibility.svg");
    write_transmissibility_chart(res, &path)?;
    written.push(path);
    let path = dir.join("third_octave_rms.svg");
    write_third_octave_chart(res, fm, &path)?;
    written.push(path);
    Ok(written)
}

/// A number in the CSV files: 7 significant digits, exponent form.
fn sci(v: f64) -> String {
    format!("{v:.6e}")
}

/// A chart's curve: `ys` against the results' frequencies.
fn freq_curve<'a>(res: &FreqResults, name: &'a str, ys: Vec<f64>) -> Series<'a> {
    Series {
        name,
        points: res.freq_hz.iter().copied().zip(ys).collect(),
    }
}

/// The road's and every output's PSD at each frequency.
fn write_response_psd_csv(res: &FreqResults, path: &Path) -> Result<()> {
    let mut header = vec![
        "freq_hz".to_string(),
        "road_height_one_track[m^2/Hz]".to_string(),
    ];
    header.extend((0..N_OUT).map(|i| format!("{}[({})^2/Hz]", output_name(i), output_unit(i))));
    write_csv(
        path,
        &header,
        (0..res.freq_hz.len()).map(|j| {
            let mut r = vec![sci(res.freq_hz[j]), sci(res.road_psd[j])];
            r.extend(res.psd[j].iter().map(|&v| sci(v)));
            r
        }),
    )?;
    Ok(())
}

/// Each transmissibility at each frequency.
fn write_transmissibility_csv(res: &FreqResults, path: &Path) -> Result<()> {
    let mut header = vec!["freq_hz".to_string()];
    header.extend(res.transmissibility.iter().map(|(n, _)| n.clone()));
    write_csv(
        path,
        &header,
        (0..res.freq_hz.len()).map(|j| {
            let mut r = vec![sci(res.freq_hz[j])];
            r.extend(res.transmissibility.iter().map(|(_, v)| sci(v[j])));
            r
        }),
    )?;
    Ok(())
}

/// Each output's rms values, whole and per 1/3-octave band.
fn write_rms_csv(res: &FreqResults, path: &Path) -> Result<()> {
    let mut header: Vec<String> = [
        "output",
        "unit",
        "rms_continuous",
        "rms_discrete",
        "rms_random",
        "rms_line",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    header.extend(BAND_LABELS.iter().map(|b| format!("band_{b}")));
    write_csv(
        path,
        &header,
        res.rms.iter().map(|r| {
            let mut v = vec![
                r.output.clone(),
                r.unit.clone(),
                sci(r.rms_continuous),
                sci(r.rms_discrete),
                sci(r.rms_random),
                sci(r.rms_line),
            ];
            v.extend(r.bands.iter().map(|&b| sci(b)));
            v
        }),
    )?;
    Ok(())
}

/// The acceleration PSD chart of the body, seat and occupant.
fn write_response_psd_chart(res: &FreqResults, fm: &FreqModel, path: &Path) -> Result<()> {
    let speed = fm.road.speed;
    let psd_of = |i: usize| res.psd.iter().map(|p| p[i]).collect::<Vec<_>>();
    let head = DOF_PELVIS + 4;
    crate::sweep::fsio::write_atomic_with(path, |tmp| {
        loglog_chart(
            tmp,
            &format!(
                "Acceleration PSD, road C = {:.3e} m³ at {speed} m/s (random part)",
                fm.road.c
            ),
            "frequency (Hz)",
            "PSD ((m/s²)²/Hz)",
            &[
                freq_curve(res, "body bounce", psd_of(DOF_BOUNCE)),
                freq_curve(res, "seat attachment", psd_of(OUT_SEAT_ATTACHMENT)),
                freq_curve(res, "seat", psd_of(DOF_SEAT)),
                freq_curve(res, "pelvis", psd_of(DOF_PELVIS)),
                freq_curve(res, "head", psd_of(head)),
                freq_curve(res, "torso", psd_of(DOF_PELVIS + 8)),
            ],
        )
    })?;
    Ok(())
}

/// The transmissibility chart, seat to occupant and body to seat.
fn write_transmissibility_chart(res: &FreqResults, path: &Path) -> Result<()> {
    let tr = |name: &str| {
        res.transmissibility
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.clone())
            .unwrap_or_default()
    };
    crate::sweep::fsio::write_atomic_with(path, |tmp| {
        loglog_chart(
            tmp,
            "Acceleration transmissibility",
            "frequency (Hz)",
            "|a_out / a_in| (-)",
            &[
                freq_curve(res, "seat → head", tr("seat_to_head")),
                freq_curve(res, "seat → pelvis", tr("seat_to_pelvis")),
                freq_curve(res, "seat → torso", tr("seat_to_torso")),
                freq_curve(res, "seat → lower arm", tr("seat_to_lower_arm")),
                freq_curve(res, "seat attachment → seat", tr("seat_attachment_to_seat")),
                freq_curve(res, "body bounce → seat", tr("body_bounce_to_seat")),
            ],
        )
    })?;
    Ok(())
}

/// The 1/3-octave band rms chart.
fn write_third_octave_chart(res: &FreqResults, fm: &FreqModel, path: &Path) -> Result<()> {
    let speed = fm.road.speed;
    let head = DOF_PELVIS + 4;
    let centres: Vec<f64> = (0..BAND_LABELS.len()).map(|n| band_edges(n).0).collect();
    let band_curve = |name: &'static str, i: usize| Series {
        name,
        points: centres
            .iter()
            .copied()
            .zip(res.rms[i].bands.iter().copied())
            .collect(),
    };
    crate::sweep::fsio::write_atomic_with(path, |tmp| {
        loglog_chart(
            tmp,
            &format!("1/3-octave band rms acceleration at {speed} m/s (frequency domain)"),
            "band centre frequency (Hz)",
            "band rms (m/s²)",
            &[
                band_curve("body bounce", DOF_BOUNCE),
                band_curve("seat", DOF_SEAT),
                band_curve("pelvis", DOF_PELVIS),
                band_curve("head", head),
            ],
        )
    })?;
    Ok(())
}
