//! The exact steady-state response of the linearised model to one seeded road.
//!
//! The time-domain road of a seed is a finite sum of cosines (the random part's harmonics
//! on both tracks and the undulation), so the linear steady state is a finite sum of
//! sinusoids whose complex amplitudes R_k follow from the transfers, and its mean square
//! over a window [t0, t1] has a closed form (below). Compared with a time-domain run of the
//! same seed this leaves no Monte Carlo error at all: only the start transient, the road's
//! Catmull–Rom interpolation, RK4 and the model's sin/cos nonlinearity remain.

use num_complex::Complex64;

use super::freq_response::{FreqModel, N_OUT};
use crate::road::profile::{phase_angle, PhaseTable, RoadModel};

/// Fixed-point phase: 2^32 units per turn (as in `road::profile`).
const TURN: f64 = 4_294_967_296.0;

/// One sinusoid of the steady state: temporal frequency and complex amplitude per output
/// (the output is Re[R e^{iωt}]).
#[derive(Clone, Debug)]
pub struct Sinusoid {
    /// Angular frequency, rad/s.
    pub omega: f64,
    /// Complex amplitude per output.
    pub amp: Vec<Complex64>,
}

/// The steady-state sinusoids of every output for the road of `table` (seed) with
/// unevenness C: one per harmonic (both tracks combined with their own phases) and the
/// undulation. Frequencies are those the fixed-point phase increments actually realise.
pub fn steady_state_sinusoids(
    fm: &FreqModel,
    road: &RoadModel,
    table: &PhaseTable,
    c: f64,
) -> Vec<Sinusoid> {
    let v = fm.road.speed;
    let omega_of = |inc: u32| inc as f64 / TURN * std::f64::consts::TAU / road.dx;
    let scale = (1.0 - road.q) * c.sqrt();
    let mut out = Vec::with_capacity(road.harmonics.len() + 1);
    for (k, h) in road.harmonics.iter().enumerate() {
        let omega = v * omega_of(table.inc[k]);
        let g = fm.track_gains(omega);
        let a = scale * h.unit_amplitude;
        let zl = Complex64::from_polar(a, phase_angle(table.phi0_left[k]));
        let zr = Complex64::from_polar(a, phase_angle(table.phi0_right[k]));
        out.push(Sinusoid {
            omega,
            amp: (0..N_OUT)
                .map(|i| g.left[i] * zl + g.right[i] * zr)
                .collect(),
        });
    }
    let a1 = road.q * road.harmonic_amplitude(c);
    if a1 > 0.0 {
        let omega = v * omega_of(table.inc_h1);
        let g = fm.track_gains(omega);
        let z = Complex64::from_polar(a1, phase_angle(table.phi0_h1));
        out.push(Sinusoid {
            omega,
            amp: (0..N_OUT).map(|i| (g.left[i] + g.right[i]) * z).collect(),
        });
    }
    out
}

/// (1/T) ∫_{t0}^{t1} e^{iνt} dt.
fn window_mean(nu: f64, t0: f64, t1: f64) -> Complex64 {
    if nu.abs() * (t1 - t0) < 1e-9 {
        return Complex64::from_polar(1.0, 0.5 * nu * (t0 + t1));
    }
    let i = Complex64::new(0.0, 1.0);
    ((i * nu * t1).exp() - (i * nu * t0).exp()) / (i * nu * (t1 - t0))
}

/// Mean square of every output over [t0, t1] (s) of the steady state Σ_k Re[R_k e^{iω_k t}]:
/// ½ Re Σ_{k,l} [R_k R_l E(ω_k + ω_l) + R_k R̄_l E(ω_k − ω_l)] with E the window mean of
/// e^{iνt}. Exact for the finite window, beats between neighbouring harmonics included.
pub fn window_mean_square(s: &[Sinusoid], t0: f64, t1: f64) -> Vec<f64> {
    let mut out = vec![0.0; N_OUT];
    for a in s {
        for b in s {
            let e_sum = window_mean(a.omega + b.omega, t0, t1);
            let e_diff = window_mean(a.omega - b.omega, t0, t1);
            for i in 0..N_OUT {
                let t = a.amp[i] * b.amp[i] * e_sum + a.amp[i] * b.amp[i].conj() * e_diff;
                out[i] += 0.5 * t.re;
            }
        }
    }
    out
}

/// The steady-state value of output i at time t (s).
pub fn value_at(s: &[Sinusoid], i: usize, t: f64) -> f64 {
    s.iter()
        .map(|h| (h.amp[i] * Complex64::from_polar(1.0, h.omega * t)).re)
        .sum()
}
