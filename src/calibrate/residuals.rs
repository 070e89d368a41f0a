//! The residuals the calibration minimises, as functions of a candidate model config.
//!
//! Stage 1 (occupant on a rigid seat): at every exact 1/3-octave centre from 0.5 to 20 Hz,
//! the seat-to-head transmissibility against the ISO 5982:2001 mean and the normalised
//! apparent mass against Fairley & Griffin's mean, each as a modulus difference and a phase
//! difference; plus a one-sided penalty on any occupant link whose static deflection exceeds
//! [`DEFLECTION_SOFT_LIMIT_M`], and a weak pull of every log-scale towards 0 (the starting
//! value), so that a group the references cannot see stays as it was instead of drifting.
//!
//! Stage 2 (seat cushion, occupant fixed): the floor-to-seat transmissibility's peak against
//! the middle of issue 8's window (3.5–5 Hz, 1.5–2.5) and the cushion's static deflection.

use num_complex::Complex64;

use crate::analysis::biodynamics::{
    find_peak, floor_to_seat, rigid_seat_link_deflections, rigid_seat_response, NORMALISE_AT_HZ,
};
use crate::analysis::biodynamics_refs::{fairley_griffin_am, iso5982_stht, third_octave_centres};
use crate::analysis::freq_response::log_frequencies;
use crate::analysis::mechanical_matrices;
use crate::analysis::sanity::G;
use crate::config::ModelConfig;
use crate::model::ModelDescription;

/// Weight of a modulus difference (dimensionless per unit of modulus).
pub const W_MODULUS: f64 = 1.0;
/// Weight of a phase difference, per radian: 0.5 makes 11.5° of phase count like 0.1 of
/// modulus, about the scatter of the mean curves themselves.
pub const W_PHASE: f64 = 0.5;
/// Static deflection (m) beyond which a link is penalised: 2.5 cm, inside issue 8's 3 cm.
pub const DEFLECTION_SOFT_LIMIT_M: f64 = 0.025;
/// Deflection (m) beyond the soft limit that costs as much as a unit modulus error.
pub const DEFLECTION_SCALE_M: f64 = 0.002;
/// Weight of the pull of each ln(scale) towards 0 (small: it decides only what the
/// references leave undecided).
pub const W_PRIOR: f64 = 0.02;
/// Floor-to-seat peak the cushion is fitted to: frequency, Hz, and modulus (the middles of
/// issue 8's windows 3.5–5 Hz and 1.5–2.5; a typical foam car seat peaks near 2).
pub const SEAT_TARGET: (f64, f64) = (4.25, 2.0);
/// Tolerances that make a peak miss of (0.25 Hz, 0.2) cost like a unit modulus error.
pub const SEAT_TARGET_SCALE: (f64, f64) = (0.25, 0.2);
/// Lumped cushion stiffness range, N/m, outside which the fit is penalised. The spec's
/// typical foam values are 30–90 kN/m (marked "from memory"); the upper end is left open
/// here because, with the model's 28 kg seat mass between cushion and pelvis, a cushion
/// below about 150 kN/m puts the floor-to-seat peak under issue 8's 3.5 Hz (measured with
/// this fit), and that window is the hard requirement.
pub const CUSHION_K_RANGE: (f64, f64) = (30e3, f64::INFINITY);
/// Typical lumped cushion damping, N·s/m (same source: 200–1000 N·s/m).
pub const CUSHION_C_RANGE: (f64, f64) = (200.0, 1000.0);
/// ln-distance outside a typical range that costs like a unit modulus error (10 %).
pub const RANGE_SCALE: f64 = 0.1;

/// One-sided penalty on `v` outside `(lo, hi)`, in ln units over [`RANGE_SCALE`].
pub fn range_penalty(v: f64, (lo, hi): (f64, f64)) -> f64 {
    ((lo / v).ln().max(0.0) + (v / hi).ln().max(0.0)) / RANGE_SCALE
}

/// Frequencies (Hz) from 1 to 10 Hz on which the floor-to-seat peak is searched.
pub const SEAT_SEARCH: (f64, f64, usize) = (1.0, 10.0, 240);

/// The reference comparisons of stage 1.
#[derive(Clone, Debug, Default)]
pub struct OccupantFit {
    /// STHT modulus minus ISO 5982, per 1/3-octave frequency.
    pub stht_modulus: Vec<f64>,
    /// STHT phase minus ISO 5982, rad.
    pub stht_phase: Vec<f64>,
    /// Normalised apparent mass modulus minus Fairley & Griffin.
    pub am_modulus: Vec<f64>,
    /// Its phase difference, rad.
    pub am_phase: Vec<f64>,
    /// Occupant link deflections, m, by name.
    pub deflections: Vec<(String, f64)>,
}

/// The 1/3-octave frequencies of the fit, Hz.
pub fn fit_frequencies() -> Vec<f64> {
    third_octave_centres(0.5, 20.0)
}

fn phase_diff(a: Complex64, b: Complex64) -> f64 {
    (a / b).arg()
}

/// Compares the occupant of `m` with the references.
pub fn occupant_fit(m: &ModelConfig) -> OccupantFit {
    let desc = ModelDescription::from_config(m);
    let mech = mechanical_matrices(&desc);
    let m0 = rigid_seat_response(&mech, NORMALISE_AT_HZ).0.norm();
    let mut out = OccupantFit {
        deflections: rigid_seat_link_deflections(&desc, &mech),
        ..Default::default()
    };
    for f in fit_frequencies() {
        let (am, stht) = rigid_seat_response(&mech, f);
        let (h, fg) = (iso5982_stht(f), fairley_griffin_am(f));
        let nam = am / m0;
        out.stht_modulus.push(stht.norm() - h.norm());
        out.stht_phase.push(phase_diff(stht, h));
        out.am_modulus.push(nam.norm() - fg.norm());
        out.am_phase.push(phase_diff(nam, fg));
    }
    out
}

/// One-sided deflection penalty.
pub fn deflection_penalty(delta_m: f64) -> f64 {
    (delta_m.abs() - DEFLECTION_SOFT_LIMIT_M).max(0.0) / DEFLECTION_SCALE_M
}

/// Stage-1 residual vector for log-scales `log_scales` (the prior terms last).
pub fn occupant_residuals(fit: &OccupantFit, log_scales: &[f64]) -> Vec<f64> {
    let mut r = Vec::new();
    r.extend(fit.stht_modulus.iter().map(|d| W_MODULUS * d));
    r.extend(fit.stht_phase.iter().map(|d| W_PHASE * d));
    r.extend(fit.am_modulus.iter().map(|d| W_MODULUS * d));
    r.extend(fit.am_phase.iter().map(|d| W_PHASE * d));
    r.extend(fit.deflections.iter().map(|(_, d)| deflection_penalty(*d)));
    r.extend(log_scales.iter().map(|s| W_PRIOR * s));
    r.iter()
        .map(|v| if v.is_finite() { *v } else { 1e3 })
        .collect()
}

/// The floor-to-seat peak of `m` (largest modulus over [`SEAT_SEARCH`], refined), the
/// static deflection of the cushion (m) and whether the peak is inside the search range.
pub fn seat_fit(m: &ModelConfig) -> ((f64, f64), f64, bool) {
    let desc = ModelDescription::from_config(m);
    let mech = mechanical_matrices(&desc);
    let fs = log_frequencies(SEAT_SEARCH.0, SEAT_SEARCH.1, SEAT_SEARCH.2);
    let ys: Vec<f64> = fs.iter().map(|&f| floor_to_seat(&mech, f).norm()).collect();
    let carried: f64 = m.m_seat + m.m_body.iter().sum::<f64>();
    let deflection = carried * G / m.k_seat;
    match find_peak(&fs, &ys) {
        Some(p) => ((p.freq_hz, p.value), deflection, true),
        None => {
            let (i, v) = ys
                .iter()
                .enumerate()
                .fold(
                    (0, f64::NEG_INFINITY),
                    |a, (i, &y)| if y > a.1 { (i, y) } else { a },
                );
            ((fs[i], v), deflection, false)
        }
    }
}

/// Stage-2 residual vector.
pub fn seat_residuals(m: &ModelConfig, log_scales: &[f64]) -> Vec<f64> {
    let ((f, v), d, _) = seat_fit(m);
    let mut r = vec![
        (f - SEAT_TARGET.0) / SEAT_TARGET_SCALE.0,
        (v - SEAT_TARGET.1) / SEAT_TARGET_SCALE.1,
        deflection_penalty(d),
        range_penalty(m.k_seat, CUSHION_K_RANGE),
        range_penalty(m.b_seat, CUSHION_C_RANGE),
    ];
    r.extend(log_scales.iter().map(|s| W_PRIOR * s));
    r.iter()
        .map(|v| if v.is_finite() { *v } else { 1e3 })
        .collect()
}
