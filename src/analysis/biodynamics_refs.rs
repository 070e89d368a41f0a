//! The published seated-body reference curves that an occupant model is checked against
//! (`shared/spec/biodynamics.md`): the ISO 5982:2001 mean seat-to-head transmissibility and
//! the Fairley & Griffin (1989) mean normalised apparent mass, both vertical, seated upright,
//! feet supported, no backrest.

use num_complex::Complex64;

/// Gain K of the ISO 5982:2001 Annex C rational fit of the mean seat-to-head transmissibility.
pub const ISO5982_K: f64 = 275.0;
/// Numerator quadratics s² + A_i s + B_i (s = j·f, f in Hz), ISO 5982 Annex C.
pub const ISO5982_NUM: [(f64, f64); 3] = [(13.16, 149.65), (4.24, 38.0), (3.62, 9.83)];
/// Denominator quadratics s² + C_j s + D_j, ISO 5982 Annex C.
pub const ISO5982_DEN: [(f64, f64); 4] =
    [(28.21, 324.0), (10.69, 121.0), (3.67, 30.25), (3.78, 12.96)];
/// Frequency range the ISO 5982 fit is stated for, Hz.
pub const ISO5982_RANGE_HZ: (f64, f64) = (0.5, 20.0);

/// ISO 5982:2001 mean seat-to-head transmissibility at `f_hz` (complex, dimensionless):
/// H(s) = K Π (s² + A_i s + B_i) / Π (s² + C_j s + D_j), s = j·f with f in Hz (the fit's
/// own convention: its coefficients are in Hz, not rad/s).
pub fn iso5982_stht(f_hz: f64) -> Complex64 {
    let s = Complex64::new(0.0, f_hz);
    let quad = |(a, b): (f64, f64)| s * s + s * a + b;
    let num: Complex64 = ISO5982_NUM.iter().map(|&q| quad(q)).product();
    let den: Complex64 = ISO5982_DEN.iter().map(|&q| quad(q)).product();
    num / den * ISO5982_K
}

/// Natural frequency of the Fairley & Griffin mean normalised apparent mass, Hz.
pub const FG_FN_HZ: f64 = 5.0;
/// Damping ratio of the Fairley & Griffin fit, dimensionless.
pub const FG_ZETA: f64 = 0.475;

/// Normalised apparent mass M(f)/M(0) of a single degree of freedom with natural frequency
/// `fn_hz` and damping ratio `zeta` on a driven base: (1 + 2jζr)/(1 − r² + 2jζr), r = f/f_n.
/// The same expression is the SDOF's base-to-mass transmissibility.
pub fn sdof_normalised(f_hz: f64, fn_hz: f64, zeta: f64) -> Complex64 {
    let r = f_hz / fn_hz;
    let num = Complex64::new(1.0, 2.0 * zeta * r);
    let den = Complex64::new(1.0 - r * r, 2.0 * zeta * r);
    num / den
}

/// Fairley & Griffin (1989) mean normalised apparent mass (60 subjects) at `f_hz`.
pub fn fairley_griffin_am(f_hz: f64) -> Complex64 {
    sdof_normalised(f_hz, FG_FN_HZ, FG_ZETA)
}

/// Exact 1/3-octave centre frequencies 10^(n/10) Hz from `lo_hz` to `hi_hz` (inclusive to
/// 1 %): the frequencies at which a response is compared with a reference.
pub fn third_octave_centres(lo_hz: f64, hi_hz: f64) -> Vec<f64> {
    let n0 = (10.0 * lo_hz.log10()).round() as i32;
    let n1 = (10.0 * hi_hz.log10()).round() as i32;
    (n0..=n1).map(|n| 10f64.powf(n as f64 / 10.0)).collect()
}

/// Nominal label of a 1/3-octave centre (0.5, 0.63, 0.8, 1, 1.25, …, 16, 20).
pub fn nominal_label(f_hz: f64) -> String {
    const NOMINAL: [f64; 10] = [1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0];
    let decade = f_hz.log10().floor();
    let mant = f_hz / 10f64.powf(decade);
    let best = NOMINAL
        .iter()
        .copied()
        .min_by(|a, b| (a / mant).ln().abs().total_cmp(&(b / mant).ln().abs()))
        .unwrap_or(mant);
    let v = best * 10f64.powf(decade);
    let s = format!("{v:.3}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The spec's table of the ISO 5982 fit (modulus to ±0.01, phase to ±1°).
    #[test]
    fn iso5982_matches_the_tabulated_values() {
        let table = [
            (0.5, 1.00, -1.0),
            (2.0, 1.07, -1.0),
            (4.0, 1.47, -17.0),
            (4.5, 1.50, -26.0),
            (5.0, 1.47, -35.0),
            (8.0, 1.04, -55.0),
            (16.0, 0.65, -95.0),
            (20.0, 0.50, -108.0),
        ];
        for (f, m, p) in table {
            let h = iso5982_stht(f);
            assert!((h.norm() - m).abs() < 0.011, "{f} Hz: |H| = {}", h.norm());
            assert!(
                (h.arg().to_degrees() - p).abs() < 1.5,
                "{f} Hz: {}°",
                h.arg().to_degrees()
            );
        }
    }

    #[test]
    fn fairley_griffin_peaks_at_about_1_5_near_4_4_hz() {
        let (f, m) = (300..600)
            .map(|i| i as f64 * 0.01)
            .map(|f| (f, fairley_griffin_am(f).norm()))
            .fold((0.0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
        assert!((f - 4.4).abs() < 0.15, "{f}");
        assert!((m - 1.50).abs() < 0.02, "{m}");
        assert!((fairley_griffin_am(16.0).norm() - 0.33).abs() < 0.02);
    }

    #[test]
    fn third_octave_centres_span_half_to_twenty_hz() {
        let c = third_octave_centres(0.5, 20.0);
        assert_eq!(c.len(), 17);
        let labels: Vec<String> = c.iter().map(|&f| nominal_label(f)).collect();
        assert_eq!(labels[0], "0.5");
        assert_eq!(labels[8], "3.15");
        assert_eq!(labels[16], "20");
    }
}
