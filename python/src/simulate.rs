//! `simulate` from Python: one instance through the CLI's checks and `sim::integrate_instance`,
//! its time histories as one NumPy array with the columns (and units) of `ridesweep
//! simulate`'s history.csv, and the rms per channel it prints.

use std::path::PathBuf;

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2};
use pyo3::prelude::*;
use ridesweep::config::parse_config;
use ridesweep::model::{DOF_NAMES, N_DOF};
use ridesweep::sim::metrics::FLOOR_CHANNEL;
use ridesweep::sim::{integrate_instance, road_grid, ChannelAt, Sample, Scenario, CHANNELS};

use crate::{arg_error, guarded, OrPy};

/// The columns of history.csv, as `ridesweep simulate` names them.
fn header() -> Vec<String> {
    let mut h = vec!["t".to_string()];
    h.extend((1..=4).map(|c| format!("road_{c} [m]")));
    h.extend(DOF_NAMES.iter().enumerate().map(|(d, n)| {
        let unit = if d == 1 || d == 2 { "rad/s^2" } else { "m/s^2" };
        format!("acc_{n} [{unit}]")
    }));
    h.push(format!("acc_{} [m/s^2]", CHANNELS[FLOOR_CHANNEL].name));
    for (q, unit) in [
        ("travel", "m"),
        ("tyre_force", "N"),
        ("actuator_force", "N"),
    ] {
        h.extend((1..=4).map(|c| format!("{q}_{c} [{unit}]")));
    }
    h
}

/// One row of history.csv (full precision).
fn row(scn: &Scenario, s: &Sample, out: &mut Vec<f64>) {
    out.push(s.t);
    out.extend(s.road.iter());
    out.extend((0..N_DOF).map(|d| s.accel(d)));
    out.push(CHANNELS[FLOOR_CHANNEL].accel(&scn.model, &s.dx[N_DOF..]));
    for q in [&s.extras.travel, &s.extras.tyre_force, &s.extras.actuator] {
        out.extend(q.iter());
    }
}

/// `ridesweep simulate CONFIG --seed S --every N --controller C`, in memory: returns
/// (column names, array of rows × columns, JSON of what it prints: road seed, c_m3,
/// speed_mps, controller, steps, dt_s, metrics_start_s, samples, rms (m/s², rad/s² for
/// pitch and roll) per channel and DOF, iri_m_per_km [left, right], warnings).
#[pyfunction]
#[pyo3(signature = (text, path, seed=1, every=4, controller="config"))]
#[allow(clippy::type_complexity)]
pub fn simulate<'py>(
    py: Python<'py>,
    text: &str,
    path: PathBuf,
    seed: u32,
    every: u64,
    controller: &str,
) -> PyResult<(Vec<String>, Bound<'py, PyArray2<f64>>, String)> {
    guarded(py, || {
        if every == 0 {
            return Err(arg_error(py, "every", "must be ≥ 1 (1 = every step)"));
        }
        let cfg = parse_config(text, &path).or_py(py)?;
        let in_config = |e| ridesweep::config::load::in_config(&path, e);
        let scn = Scenario::new(cfg).map_err(in_config).or_py(py)?;
        let mut p = scn.base_instance(seed).map_err(in_config).or_py(py)?;
        match controller {
            "config" => {}
            "passive" => p.control.active = false,
            "sliding-mode" | "sliding_mode" => p.control.active = true,
            other => {
                return Err(arg_error(
                    py,
                    "controller",
                    format!("unknown controller `{other}` (config, passive or sliding-mode)"),
                ))
            }
        }
        scn.check_step(&p.control).map_err(in_config).or_py(py)?;
        scn.check_window(p.speed).map_err(in_config).or_py(py)?;
        let warnings: Vec<String> = [
            scn.short_window_warning(p.speed),
            scn.road_resolution_warning(p.speed),
        ]
        .into_iter()
        .flatten()
        .collect();
        let (data, sq, n) = py.detach(|| integrate(&scn, &p, every)).or_py(py)?;
        let cols = header().len();
        let rows = data.len() / cols;
        let array = Array2::from_shape_vec((rows, cols), data)
            .or_py(py)?
            .into_pyarray(py);
        let info = info_json(&scn, &p, &sq, n, warnings);
        Ok((header(), array, info))
    })
}

/// Integrates, keeping every `every`-th row and the sums of squares of the channels and
/// DOFs over the evaluation window (t ≥ metrics start): (rows, (channels, dofs), count).
fn integrate(
    scn: &Scenario,
    p: &ridesweep::sim::InstanceParams,
    every: u64,
) -> ridesweep::Result<(Vec<f64>, (Vec<f64>, Vec<f64>), u64)> {
    let grid = road_grid(scn, p);
    let t0 = scn.metrics_start(p.speed);
    let mut dof_sq = vec![0.0; N_DOF];
    let mut ch_sq = vec![0.0; CHANNELS.len()];
    let mut n = 0u64;
    let mut data = Vec::new();
    integrate_instance(scn, p, &grid, 0, |s| {
        if s.t >= t0 {
            for (d, acc) in dof_sq.iter_mut().enumerate() {
                *acc += s.accel(d).powi(2);
            }
            for (acc, ch) in ch_sq.iter_mut().zip(&CHANNELS) {
                *acc += ch.accel(&scn.model, &s.dx[N_DOF..]).powi(2);
            }
            n += 1;
        }
        if s.step % every == 0 {
            row(scn, s, &mut data);
        }
    })?;
    Ok((data, (ch_sq, dof_sq), n))
}

/// What `ridesweep simulate` prints, as JSON.
fn info_json(
    scn: &Scenario,
    p: &ridesweep::sim::InstanceParams,
    (ch_sq, dof_sq): &(Vec<f64>, Vec<f64>),
    n: u64,
    warnings: Vec<String>,
) -> String {
    let rms = |sq: f64| (sq / n.max(1) as f64).sqrt();
    let mut channels = serde_json::Map::new();
    for (ch, sq) in CHANNELS.iter().zip(ch_sq) {
        channels.insert(ch.name.to_string(), serde_json::json!(rms(*sq)));
    }
    for (d, name) in DOF_NAMES.iter().enumerate() {
        if !CHANNELS.iter().any(|c| c.at == ChannelAt::Dof(d)) {
            channels.insert(name.to_string(), serde_json::json!(rms(dof_sq[d])));
        }
    }
    let iri = ridesweep::sim::road_columns::road_iri(scn, p);
    serde_json::json!({
        "road_seed": p.road_seed,
        "c_m3": p.c,
        "speed_mps": p.speed,
        "controller": if p.control.active { "sliding-mode" } else { "passive" },
        "steps": scn.steps,
        "dt_s": scn.dt,
        "metrics_start_s": scn.metrics_start(p.speed),
        "samples": n,
        "rms": channels,
        "iri_m_per_km": iri,
        "warnings": warnings,
    })
    .to_string()
}
