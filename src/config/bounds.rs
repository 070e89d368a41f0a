//! The range of values a road vehicle and its occupant can have, beyond the signs that
//! `load::validate` checks. A value outside it is not a vehicle: it makes the linearised
//! model's eigenvalues diverge (τ = 1e-300 s, Γ = 1e300 1/s), its results overflow to
//! inf/NaN (k_body = 1e300 N/m, m5 = 1e308 kg) or its road grid take terabytes (speed 1e8
//! m/s, l_min = 1e-9 m). Refused with the key, the value and the range, before anything runs.

use super::schema::{Config, ControllerKind};
use crate::error::{Error, Result};

/// Masses, kg: a 50 g body segment up to a 1000 t vehicle.
pub const MASS_KG: (f64, f64) = (1e-3, 1e6);
/// Pitch and roll inertias, kg·m².
pub const INERTIA_KGM2: (f64, f64) = (1e-3, 1e8);
/// Springs, N/m.
pub const SPRING_N_PER_M: (f64, f64) = (1e-3, 1e10);
/// Dampers, N·s/m (0 allowed: the paper has no tyre damping).
pub const DAMPER_NS_PER_M: (f64, f64) = (0.0, 1e9);
/// Lengths of the geometry, m.
pub const LENGTH_M: (f64, f64) = (1e-4, 100.0);
/// Controller gains Γ and α, 1/s.
pub const GAIN_PER_S: (f64, f64) = (0.0, 1e6);
/// The controller's low-pass time constant τ, s: below 1 µs its pole is faster than any
/// RK4 step the model allows.
pub const TAU_S: (f64, f64) = (1e-6, 1e3);
/// Factors on the passive suspension and the seat (`[sweep.params]` `*_scale`, -): a
/// thousandth to a thousand times the file's spring or damper (beyond, the RK4 step limit
/// or the car's statics break long before; a damper factor may be 0: no damping).
pub const PASSIVE_SCALE: (f64, f64) = (0.0, 1e3);
/// Forward speed, m/s (beyond 1000 m/s no road vehicle; the road grid grows with it).
pub const SPEED_MPS: (f64, f64) = (1e-3, 1e3);
/// Road wavelengths l_min, l_max and l1, m.
pub const WAVELENGTH_M: (f64, f64) = (1e-4, 1e5);
/// Unevenness index C, m³ (class H is ≈ 4e-3 m³).
pub const UNEVENNESS_M3: (f64, f64) = (0.0, 1.0);
/// Waviness w of the road's PSD (ISO 8608: 2; measured roads 1.5–3.5).
pub const WAVINESS: (f64, f64) = (0.1, 10.0);
/// Samples per shortest wavelength of the road grid.
pub const SAMPLES_PER_WAVELENGTH: (u32, u32) = (4, 4096);
/// The RK4 step, s: beyond 10 ms no step resolves the 80 Hz band the assessment needs;
/// below 1 µs a drive of a minute is 6e7 steps, far below any step limit the model has.
pub const STEP_S: (f64, f64) = (1e-6, 1e-2);
/// Daily exposure, h (a day has 24).
pub const DAILY_EXPOSURE_H: (f64, f64) = (0.0, 24.0);

/// Refuses `v` outside `[lo, hi]` (or NaN), naming `key`, the value, the range and its unit.
pub fn within(key: &str, v: f64, (lo, hi): (f64, f64), unit: &str) -> Result<()> {
    if v.is_finite() && v >= lo && v <= hi {
        return Ok(());
    }
    let u = |x: f64| match unit {
        "" => show(x),
        _ => format!("{} {unit}", show(x)),
    };
    // Why the range is what it is, as the reader needs it.
    let why = match key.split('.').next() {
        Some("assessment") => "the range of a daily exposure (a day has 24 h)",
        Some("simulation") if key.ends_with("dt_s") => {
            "the range of an RK4 step that resolves the 80 Hz band"
        }
        _ => "the range a road vehicle and its occupant can have",
    };
    Err(Error::param(
        key,
        format!("{} is outside {why}, [{}, {}]", u(v), show(lo), u(hi)),
    ))
}

/// Each element of `vs` within the range, named `key[i]`.
pub fn each_within(key: &str, vs: &[f64], range: (f64, f64), unit: &str) -> Result<()> {
    for (i, &v) in vs.iter().enumerate() {
        within(&format!("{key}[{i}]"), v, range, unit)?;
    }
    Ok(())
}

/// A number as a person reads it: plain for ordinary magnitudes, in exponent form for very
/// large or small ones (never 300 digits for 1e300 or 1e-300).
pub fn show(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() || (1e-4..1e6).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Checks every model, road, controller, simulation and assessment value of `cfg` against
/// its range (after `load::validate` has checked signs and finiteness).
pub fn check(cfg: &Config) -> Result<()> {
    let m = &cfg.model;
    for (k, v) in [("model.m5", m.m5), ("model.m_seat", m.m_seat)] {
        within(k, v, MASS_KG, "kg")?;
    }
    each_within("model.m_wheel", &m.m_wheel, MASS_KG, "kg")?;
    each_within("model.m_body", &m.m_body, MASS_KG, "kg")?;
    within("model.i_theta", m.i_theta, INERTIA_KGM2, "kg·m²")?;
    within("model.i_alpha", m.i_alpha, INERTIA_KGM2, "kg·m²")?;
    for (k, v) in [("model.k_seat", m.k_seat), ("model.k159", m.k159)] {
        within(k, v, SPRING_N_PER_M, "N/m")?;
    }
    each_within("model.k_susp", &m.k_susp, SPRING_N_PER_M, "N/m")?;
    each_within("model.k_tyre", &m.k_tyre, SPRING_N_PER_M, "N/m")?;
    each_within("model.k_body", &m.k_body, SPRING_N_PER_M, "N/m")?;
    for (k, v) in [("model.b_seat", m.b_seat), ("model.b159", m.b159)] {
        within(k, v, DAMPER_NS_PER_M, "N·s/m")?;
    }
    each_within("model.b_susp", &m.b_susp, DAMPER_NS_PER_M, "N·s/m")?;
    each_within("model.b_tyre", &m.b_tyre, DAMPER_NS_PER_M, "N·s/m")?;
    each_within("model.b_body", &m.b_body, DAMPER_NS_PER_M, "N·s/m")?;
    for (k, v) in [
        ("model.a", m.a),
        ("model.b", m.b),
        ("model.c", m.c),
        ("model.d", m.d),
    ] {
        within(k, v, LENGTH_M, "m")?;
    }
    for (k, v) in [("model.s_y", m.s_y), ("model.s_a", m.s_a)] {
        within(k, v.abs(), (0.0, LENGTH_M.1), "m (magnitude)")?;
    }

    let r = &cfg.road;
    if let Some(c) = r.c {
        within("road.c", c, UNEVENNESS_M3, "m³")?;
    }
    within("road.w", r.w, WAVINESS, "")?;
    for (k, v) in [
        ("road.l_min", r.l_min),
        ("road.l_max", r.l_max),
        ("road.l1", r.l1),
    ] {
        within(k, v, WAVELENGTH_M, "m")?;
    }
    let (lo, hi) = SAMPLES_PER_WAVELENGTH;
    within(
        "road.samples_per_min_wavelength",
        r.samples_per_min_wavelength as f64,
        (lo as f64, hi as f64),
        "samples",
    )?;

    let c = &cfg.controller;
    each_within("controller.gamma", &c.gamma, GAIN_PER_S, "1/s")?;
    each_within("controller.alpha", &c.alpha, GAIN_PER_S, "1/s")?;
    if c.kind == ControllerKind::SlidingMode || c.tau != 0.0 {
        within("controller.tau", c.tau, TAU_S, "s")?;
    }

    within("simulation.dt_s", cfg.simulation.dt_s, STEP_S, "s")?;
    within(
        "simulation.speed_mps",
        cfg.simulation.speed_mps,
        SPEED_MPS,
        "m/s",
    )?;
    within(
        "assessment.daily_exposure_h",
        cfg.assessment.daily_exposure_h,
        DAILY_EXPOSURE_H,
        "h",
    )
}
