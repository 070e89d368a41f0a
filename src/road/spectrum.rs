//! The road's random part: the displacement PSD S(Ω) = C·Ω^−w on [Ω_min, Ω_max]
//! (paper Appendix C), its variance D0, ISO 8608 classes, and the harmonics of the
//! superposition that realises it.

/// The ISO 8608 class table and C ↔ Gd(n0): the config layer's (a `class` in a file is
/// read through it), named here too, beside the PSD they parameterise.
pub use crate::config::road_class::{
    c_from_gd, c_of_class, class_of_gd, gd_from_c, ISO8608_CLASSES, ISO8608_N0,
};

/// One harmonic of the superposition: frequency Ω_k (rad/m) and amplitude for C = 1 m³.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Harmonic {
    /// Spatial angular frequency, rad/m.
    pub omega: f64,
    /// Amplitude for C = 1 m³ (the profile scales with sqrt(C)), m.
    pub unit_amplitude: f64,
}

/// The random part's spectrum.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoadSpectrum {
    /// Waviness w.
    pub w: f64,
    /// Lowest angular frequency 2π/L_M, rad/m.
    pub omega_min: f64,
    /// Highest angular frequency 2π/L_m, rad/m.
    pub omega_max: f64,
    /// Number of harmonics.
    pub harmonics: u32,
}

impl RoadSpectrum {
    /// PSD S(Ω) for C = 1 m³, m³ (zero outside the band).
    pub fn unit_psd(&self, omega: f64) -> f64 {
        if omega < self.omega_min || omega > self.omega_max {
            0.0
        } else {
            omega.powf(-self.w)
        }
    }

    /// ∫ Ω^−w dΩ over [lo, hi].
    fn band_integral(&self, lo: f64, hi: f64) -> f64 {
        if (self.w - 1.0).abs() < 1e-12 {
            (hi / lo).ln()
        } else {
            (hi.powf(1.0 - self.w) - lo.powf(1.0 - self.w)) / (1.0 - self.w)
        }
    }

    /// Variance D0 of the random part for unevenness C (paper Appendix C):
    /// D0 = C (2π)^(1−w) (w−1)^−1 (L_M^(w−1) − L_m^(w−1)) = ∫ S dΩ over the band.
    pub fn d0(&self, c: f64) -> f64 {
        c * self.band_integral(self.omega_min, self.omega_max)
    }

    /// Harmonics on log-spaced bins: Ω_k the bin's geometric centre, amplitude
    /// sqrt(2 ∫_bin S dΩ) so that Σ A_k²/2 = D0 exactly (no discretisation loss of variance).
    pub fn harmonics(&self) -> Vec<Harmonic> {
        let n = self.harmonics as usize;
        let ratio = (self.omega_max / self.omega_min).ln() / n as f64;
        (0..n)
            .map(|k| {
                let lo = self.omega_min * (ratio * k as f64).exp();
                let hi = self.omega_min * (ratio * (k + 1) as f64).exp();
                Harmonic {
                    omega: (lo * hi).sqrt(),
                    unit_amplitude: (2.0 * self.band_integral(lo, hi)).sqrt(),
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper() -> RoadSpectrum {
        RoadSpectrum {
            w: 2.0,
            omega_min: 0.1,
            omega_max: 80.0,
            harmonics: 200,
        }
    }

    #[test]
    fn d0_matches_the_papers_closed_form() {
        let s = paper();
        let c = 0.9527e-6;
        let (lm, lmax, w) = (
            std::f64::consts::TAU / 80.0,
            std::f64::consts::TAU / 0.1,
            2.0,
        );
        let closed = c * std::f64::consts::TAU.powf(1.0 - w) / (w - 1.0)
            * (lmax.powf(w - 1.0) - lm.powf(w - 1.0));
        assert!((s.d0(c) - closed).abs() < 1e-12 * closed);
        let var: f64 = s
            .harmonics()
            .iter()
            .map(|h| h.unit_amplitude.powi(2) / 2.0)
            .sum();
        assert!((var * c - closed).abs() < 1e-9 * closed);
    }

    #[test]
    fn paper_c_is_class_a() {
        let gd = gd_from_c(0.9527e-6, 2.0);
        assert!((gd - 15.16e-6).abs() < 0.05e-6, "Gd = {gd}");
        assert_eq!(class_of_gd(gd), 'A');
        assert_eq!(class_of_gd(64e-6), 'B');
        assert_eq!(class_of_gd(300e-6), 'C');
        let c_a = c_of_class("a", 2.0).unwrap();
        assert!((gd_from_c(c_a, 2.0) - 16e-6).abs() < 1e-12);
        assert!(c_of_class("Z", 2.0).is_err());
    }
}
