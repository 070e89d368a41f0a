//! Where lightly damped closed-loop modes come from and at which speeds the road excites
//! them: the road's harmonic undulation H1 = A_d cos(2π l / l1 + φ) (`road.l1`, m) reaches a
//! car at speed v as a pure tone of f = v / l1, so a mode of frequency f is driven at
//! resonance at v = f · l1.

use crate::analysis::modes::modal_report;
use crate::model::{ControlParams, ModelDescription};

/// One oscillatory mode of a closed loop.
#[derive(Clone, Debug, PartialEq)]
pub struct ModeLine {
    /// Damped frequency, Hz.
    pub freq_hz: f64,
    /// Damping ratio ζ = −Re λ / |λ|.
    pub zeta: f64,
    /// Dominant degree of freedom.
    pub dominant: String,
    /// Speed at which the harmonic undulation excites it, m/s: f · l1.
    pub speed_mps: f64,
}

/// ζ below which a mode is listed as lightly damped. 0.1: a resonance peak of
/// 1/(2ζ) ≥ 5, which a harmonic road component visibly excites.
pub const LIGHT_ZETA: f64 = 0.1;

/// The oscillatory modes (Im λ > 0) with ζ < [`LIGHT_ZETA`] or frequency within 0.5–20 Hz,
/// at most `max` of them, least damped first; l1 is the harmonic's wavelength, m.
pub fn modes(
    desc: &ModelDescription,
    ctrl: &ControlParams,
    l1: f64,
    max: usize,
) -> crate::error::Result<Vec<ModeLine>> {
    let rep = modal_report(desc, ctrl)?;
    let mut out: Vec<ModeLine> = rep
        .eigenvalues
        .iter()
        .filter(|e| e.im > 0.0 && e.damped_freq_hz >= 0.5 && e.damped_freq_hz <= 20.0)
        .map(|e| ModeLine {
            freq_hz: e.damped_freq_hz,
            zeta: e.damping_ratio,
            dominant: e.dominant.clone(),
            speed_mps: e.damped_freq_hz * l1,
        })
        .collect();
    out.sort_by(|a, b| a.zeta.total_cmp(&b.zeta));
    out.truncate(max);
    Ok(out)
}
