//! ISO 2631-1 / ISO 8041 frequency weightings: the analog definitions and their discrete
//! design.
//!
//! # Analog definition
//! H = Hh·Hl·Ht·Hs (band limiting high- and low-pass, acceleration–velocity transition, upward
//! step) with the corner frequencies of `shared/spec/iso2631.md` (ISO 8041 table); a corner of
//! ∞ makes its stage 1. Check values |H(100 rad/s)| are tested in `tests/iso2631/weighting.rs`.
//!
//! # Discretisation: magnitude-matched sections
//! Each of the four analog stages becomes one digital biquad ([`design_section`]):
//! - poles by impulse invariance, z = e^{sT}, so every pole lands exactly where the analog one is;
//! - the numerator by matching |H| of the analog stage at three frequencies: DC, Nyquist and
//!   the stage's pole frequency (Vicanek, "Matched second order digital filters", 2016). The
//!   high-pass stage Hh keeps its double zero at z = 1 and matches at Nyquist only.
//!
//! Why not the bilinear transform: it compresses the frequency axis by tan(πf/fs)/(πf/fs),
//! +2 % at 80 Hz for fs = 1 kHz, and Wk above 12.5 Hz falls as 1/f, so a bilinear Wk
//! (pre-warped at each stage's pole) is 2 % low at 80 Hz at 1 kHz (9 % at 500 Hz). The matched
//! design has no axis compression; its residual error comes from the transition stage Ht,
//! whose 1/f slope a biquad numerator follows only approximately: measured 3 % at 80 Hz at
//! fs = 500 Hz, 0.8 % at 1 kHz, 0.2 % at 2 kHz. Hence the evaluator runs the weightings at
//! ≥ 1 kHz (`evaluator.rs`), and Wf (nothing above 2 Hz) at level 3 of the band pyramid,
//! fb/8 ≥ 62.5 Hz (`octaves.rs`).
//!
//! Measured |H_digital|/|H_analog| − 1 at the 1/3-octave centres 0.5–80 Hz (Wf 0.1–2 Hz),
//! whole evaluator chain (anti-alias low-pass, decimation, weighting), printed by
//! `cargo test --test iso2631 weighting:: -- --nocapture`: at most 0.80 % (We, 80 Hz) for input
//! rates 1, 2, 3, 4 and 10 kHz; Wk 0.76 %, Wj 0.016 %, Wf 1.5e-5 (at level 3 of the band
//! pyramid). ISO 8041 allows about +12 %/−11 % in the pass band.

use super::biquad::Biquad;
use num_complex::Complex64;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::fmt;
use std::str::FromStr;

/// The frequency weightings of ISO 2631-1 (Wk, Wd, Wf, Wc, We, Wj) and BS 6841 (Wb).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Weighting {
    /// z axis, seated, standing, recumbent (health, comfort, perception).
    Wk,
    /// x and y axes (health, comfort).
    Wd,
    /// Motion sickness, z axis (used for MSDV).
    Wf,
    /// Seat back, x axis.
    Wc,
    /// Rotational vibration.
    We,
    /// Vertical vibration under the head of a recumbent person.
    Wj,
    /// BS 6841 z axis.
    Wb,
}

/// The ISO 8041 parameters of a weighting; frequencies in Hz, ∞ (`f64::INFINITY`) where the
/// stage is absent. `k` is the dimensionless gain of the transition stage.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WeightingParams {
    pub f1: f64,
    pub f2: f64,
    pub f3: f64,
    pub f4: f64,
    pub q4: f64,
    pub f5: f64,
    pub q5: f64,
    pub f6: f64,
    pub q6: f64,
    pub k: f64,
}

/// An analog second-order stage `(n[0] s² + n[1] s + n[2]) / (d[0] s² + d[1] s + d[2])`,
/// s in rad/s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AnalogSection {
    pub n: [f64; 3],
    pub d: [f64; 3],
}

/// Number of biquads in every weighting cascade (absent stages are [`Biquad::IDENTITY`]).
pub const WEIGHTING_SECTIONS: usize = 4;

impl Weighting {
    /// Every weighting, in declaration order.
    pub const ALL: [Weighting; 7] = [
        Weighting::Wk,
        Weighting::Wd,
        Weighting::Wf,
        Weighting::Wc,
        Weighting::We,
        Weighting::Wj,
        Weighting::Wb,
    ];

    /// Lower-case name, as accepted by [`FromStr`] and written by serde ("wk", …).
    pub fn name(self) -> &'static str {
        match self {
            Weighting::Wk => "wk",
            Weighting::Wd => "wd",
            Weighting::Wf => "wf",
            Weighting::Wc => "wc",
            Weighting::We => "we",
            Weighting::Wj => "wj",
            Weighting::Wb => "wb",
        }
    }

    /// ISO 8041 parameters (spec table; Wb from BS 6841).
    pub fn params(self) -> WeightingParams {
        const INF: f64 = f64::INFINITY;
        let p = |f1, f2, f3, f4, q4, f5, q5, f6, q6, k| WeightingParams {
            f1,
            f2,
            f3,
            f4,
            q4,
            f5,
            q5,
            f6,
            q6,
            k,
        };
        match self {
            Weighting::Wk => p(0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91, 1.0),
            Weighting::Wd => p(0.4, 100.0, 2.0, 2.0, 0.63, INF, 1.0, INF, 1.0, 1.0),
            Weighting::Wf => p(0.08, 0.63, INF, 0.25, 0.86, 0.0625, 0.80, 0.10, 0.80, 1.0),
            Weighting::Wc => p(0.4, 100.0, 8.0, 8.0, 0.63, INF, 1.0, INF, 1.0, 1.0),
            Weighting::We => p(0.4, 100.0, 1.0, 1.0, 0.63, INF, 1.0, INF, 1.0, 1.0),
            Weighting::Wj => p(0.4, 100.0, INF, INF, 1.0, 3.75, 0.91, 5.32, 0.91, 1.0),
            Weighting::Wb => p(0.4, 100.0, 16.0, 16.0, 0.55, 2.5, 0.9, 4.0, 0.95, 1.024),
        }
    }

    /// The four analog stages [Hh, Hl, Ht, Hs]; an absent stage is the constant 1 (or K).
    pub fn analog_sections(self) -> [AnalogSection; WEIGHTING_SECTIONS] {
        let p = self.params();
        let w = |f: f64| 2.0 * PI * f;
        let unity = AnalogSection {
            n: [0.0, 0.0, 1.0],
            d: [0.0, 0.0, 1.0],
        };
        // Butterworth band limits, Q1 = Q2 = 1/√2.
        let q12 = std::f64::consts::FRAC_1_SQRT_2;
        let hh = if p.f1.is_finite() {
            let w1 = w(p.f1);
            AnalogSection {
                n: [1.0, 0.0, 0.0],
                d: [1.0, w1 / q12, w1 * w1],
            }
        } else {
            unity
        };
        let hl = if p.f2.is_finite() {
            let w2 = w(p.f2);
            AnalogSection {
                n: [0.0, 0.0, w2 * w2],
                d: [1.0, w2 / q12, w2 * w2],
            }
        } else {
            unity
        };
        // K (1 + s/ω3) / (1 + s/(Q4 ω4) + s²/ω4²), multiplied through by ω4². With f4 = ∞
        // the stage is the constant K (the table never has f3 finite with f4 infinite).
        let ht = if p.f4.is_finite() {
            let w4 = w(p.f4);
            let s1 = if p.f3.is_finite() {
                p.k * w4 * w4 / w(p.f3)
            } else {
                0.0
            };
            AnalogSection {
                n: [0.0, s1, p.k * w4 * w4],
                d: [1.0, w4 / p.q4, w4 * w4],
            }
        } else {
            AnalogSection {
                n: [0.0, 0.0, p.k],
                d: [0.0, 0.0, 1.0],
            }
        };
        // (1 + s/(Q5ω5) + s²/ω5²)/(1 + s/(Q6ω6) + s²/ω6²)·(ω5/ω6)² = (s² + ω5/Q5 s + ω5²)/(s² + ω6/Q6 s + ω6²).
        let hs = if p.f5.is_finite() && p.f6.is_finite() {
            let (w5, w6) = (w(p.f5), w(p.f6));
            AnalogSection {
                n: [1.0, w5 / p.q5, w5 * w5],
                d: [1.0, w6 / p.q6, w6 * w6],
            }
        } else {
            unity
        };
        [hh, hl, ht, hs]
    }

    /// The digital cascade [Hh, Hl, Ht, Hs] at sampling rate `fs_hz` (magnitude-matched,
    /// module docs). The lowest rate the evaluator uses is 250 Hz; above Nyquist nothing is
    /// matched.
    pub fn design(self, fs_hz: f64) -> [Biquad; WEIGHTING_SECTIONS] {
        self.analog_sections().map(|s| design_section(&s, fs_hz))
    }
}

impl AnalogSection {
    /// Complex response at `f_hz`.
    pub fn response(&self, f_hz: f64) -> Complex64 {
        let s = Complex64::new(0.0, 2.0 * PI * f_hz);
        let num = self.n[0] * s * s + self.n[1] * s + self.n[2];
        let den = self.d[0] * s * s + self.d[1] * s + self.d[2];
        num / den
    }
}

/// Response of the analog definition of `w` at `f_hz` (H = Hh·Hl·Ht·Hs).
pub fn analog_response(w: Weighting, f_hz: f64) -> Complex64 {
    w.analog_sections()
        .iter()
        .fold(Complex64::new(1.0, 0.0), |acc, s| acc * s.response(f_hz))
}

/// One analog stage as a digital biquad at `fs_hz`: impulse-invariant poles and a numerator
/// matching |H| at DC, Nyquist and the pole frequency (module docs). A stage with a double
/// zero at s = 0 (a high-pass) keeps it at z = 1 and is matched at Nyquist. Constant stages
/// become a gain. Falls back to the bilinear transform pre-warped at the pole frequency if the
/// three-point match has no real solution (does not happen for the ISO weightings).
pub fn design_section(sec: &AnalogSection, fs_hz: f64) -> Biquad {
    matched_section(sec, fs_hz).unwrap_or_else(|| {
        let f_pole = (sec.d[2] / sec.d[0]).sqrt() / (2.0 * PI);
        let wp = 2.0 * PI * f_pole.min(0.45 * fs_hz);
        Biquad::bilinear(sec.n, sec.d, wp / (wp / (2.0 * fs_hz)).tan())
    })
}

/// The magnitude-matched design, `None` where the three-point match has no real solution.
fn matched_section(sec: &AnalogSection, fs_hz: f64) -> Option<Biquad> {
    let [d2, d1, d0] = sec.d;
    if d2 == 0.0 && d1 == 0.0 {
        // No poles: a constant gain (an absent stage, or Ht = K of Wj).
        return Some(Biquad([sec.n[2] / d0, 0.0, 0.0, 0.0, 0.0]));
    }
    let disc = Complex64::new(d1 * d1 - 4.0 * d2 * d0, 0.0).sqrt();
    let p1 = (-d1 + disc) / (2.0 * d2);
    let p2 = (-d1 - disc) / (2.0 * d2);
    let (z1, z2) = ((p1 / fs_hz).exp(), (p2 / fs_hz).exp());
    let a1 = -(z1 + z2).re;
    let a2 = (z1 * z2).re;
    let big_a0 = (1.0 + a1 + a2).powi(2);
    let big_a1 = (1.0 - a1 + a2).powi(2);
    let big_a2 = -4.0 * a2;
    let h_nyq = sec.response(fs_hz / 2.0).norm();
    if sec.n[1] == 0.0 && sec.n[2] == 0.0 {
        let beta = h_nyq * big_a1.sqrt() / 4.0;
        return Some(Biquad([beta, -2.0 * beta, beta, a1, a2]));
    }
    let f_pole = (d0 / d2).sqrt() / (2.0 * PI);
    let f_m = f_pole.min(0.45 * fs_hz);
    let h0 = sec.response(0.0).norm();
    let hm = sec.response(f_m).norm();
    let phi1 = (PI * f_m / fs_hz).sin().powi(2);
    let phi0 = 1.0 - phi1;
    let phi2 = 4.0 * phi0 * phi1;
    let den_m = big_a0 * phi0 + big_a1 * phi1 + big_a2 * phi2;
    let big_b0 = h0 * h0 * big_a0;
    let big_b1 = h_nyq * h_nyq * big_a1;
    let big_b2 = (hm * hm * den_m - big_b0 * phi0 - big_b1 * phi1) / phi2;
    let (sb0, sb1) = (big_b0.sqrt(), big_b1.sqrt());
    let w = 0.5 * (sb0 + sb1);
    let disc_b = w * w + big_b2;
    if disc_b < 0.0 || w <= 0.0 {
        return None;
    }
    let b0 = 0.5 * (w + disc_b.sqrt());
    let b1 = 0.5 * (sb0 - sb1);
    let b2 = -big_b2 / (4.0 * b0);
    Some(Biquad([b0, b1, b2, a1, a2]))
}

impl fmt::Display for Weighting {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Weighting {
    type Err = String;

    /// Accepts "wk", "Wk", "WK", … .
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let lower = s.trim().to_ascii_lowercase();
        Weighting::ALL
            .into_iter()
            .find(|w| w.name() == lower)
            .ok_or_else(|| {
                format!("unknown weighting `{s}` (expected one of wk, wd, wf, wc, we, wj, wb)")
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The documented claim: the matched design never falls back to the bilinear transform
    /// at the rates the evaluator uses.
    #[test]
    fn matched_design_exists_at_evaluator_rates() {
        for w in Weighting::ALL {
            for fs in [500.0, 700.0, 999.0, 1000.0, 1500.0, 1999.0] {
                for sec in w.analog_sections() {
                    assert!(
                        matched_section(&sec, fs).is_some(),
                        "{w} at {fs} Hz: {sec:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn names_round_trip() {
        for w in Weighting::ALL {
            assert_eq!(w.name().parse::<Weighting>(), Ok(w));
            assert_eq!(
                serde_json::to_string(&w).unwrap(),
                format!("\"{}\"", w.name())
            );
        }
        assert_eq!("WK".parse::<Weighting>(), Ok(Weighting::Wk));
        assert!("wz".parse::<Weighting>().is_err());
    }
}
