//! Second-order sections: designed in f64 as digital biquads, run as a TPT state-variable
//! filter (SVF) so that f32 arithmetic stays accurate for poles close to z = 1.
//!
//! # Why not a direct form
//! A 0.4 Hz high-pass or a 1 Hz one-third-octave section at a few hundred hertz has its poles
//! within about 1e-3 of z = 1. In a direct form the feedback coefficients a1 ≈ −2 and a2 ≈ 1
//! carry the pole position only in their last digits: rounding them to f32 (2^-24 relative)
//! moves a 1 Hz band's poles by about 1 % of its bandwidth. The state-variable form
//! (Zavalishin's topology-preserving transform, in Simper's formulation) is parametrised by
//! g = tan(ω0/2) and the damping k = 1/Q, both small numbers held to full relative precision,
//! and its states are integrator outputs of the size of the signal. [`Svf::tick`] is further
//! rearranged so that no coefficient of the form 1 − ε appears (see there).
//!
//! Measured (`cargo test --test iso2631 evaluator::svf_beats -- --nocapture`): the 1 Hz band at
//! 500 Hz on a broadband signal, rms error of f32 against f64, is 1.2e-3 in transposed direct
//! form II and 6e-7 in this SVF; Wk at 1 kHz 2e-4 against 2e-7.
//!
//! Any digital biquad with no pole at z = −1 is realised exactly by the SVF: it is the bilinear
//! image (s = (z−1)/(z+1)) of an analog biquad, which the SVF integrates trapezoidally.

use num_complex::Complex64;
use num_traits::Float;

/// Number of coefficients of one SVF section in [`Svf::coeffs`] and in the flat tables.
pub const SVF_COEFFS: usize = 6;
/// Number of state values of one SVF section.
pub const SVF_STATES: usize = 2;

/// A digital biquad H(z) = (b0 + b1 z⁻¹ + b2 z⁻²) / (1 + a1 z⁻¹ + a2 z⁻²), as designed (f64).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Biquad(pub [f64; 5]);

impl Biquad {
    /// The pass-through section H(z) = 1: pads fixed-length cascades (e.g. weightings that
    /// lack a stage) so that the state layout is the same for every weighting.
    pub const IDENTITY: Biquad = Biquad([1.0, 0.0, 0.0, 0.0, 0.0]);

    /// Bilinear transform s = c·(z−1)/(z+1) of the analog section
    /// `(n[0] s² + n[1] s + n[2]) / (d[0] s² + d[1] s + d[2])`, s in rad/s.
    /// `c` = 2·fs for the plain transform, or ω_p / tan(ω_p/(2 fs)) to pre-warp at ω_p.
    pub fn bilinear(n: [f64; 3], d: [f64; 3], c: f64) -> Biquad {
        let c2 = c * c;
        let (nb0, nb1, nb2) = (
            n[0] * c2 + n[1] * c + n[2],
            2.0 * (n[2] - n[0] * c2),
            n[0] * c2 - n[1] * c + n[2],
        );
        let (da0, da1, da2) = (
            d[0] * c2 + d[1] * c + d[2],
            2.0 * (d[2] - d[0] * c2),
            d[0] * c2 - d[1] * c + d[2],
        );
        Biquad([nb0 / da0, nb1 / da0, nb2 / da0, da1 / da0, da2 / da0])
    }

    /// Complex frequency response at `f_hz` for sampling rate `fs_hz`.
    pub fn response(&self, f_hz: f64, fs_hz: f64) -> Complex64 {
        let [b0, b1, b2, a1, a2] = self.0;
        let zi = Complex64::from_polar(1.0, -2.0 * std::f64::consts::PI * f_hz / fs_hz);
        let zi2 = zi * zi;
        (b0 + b1 * zi + b2 * zi2) / (1.0 + a1 * zi + a2 * zi2)
    }
}

/// Coefficients of one TPT state-variable section, `[g, g + k, h, m0, m1, m2]`:
/// g = tan(ω0/2) of the section's analog pre-image, k = 1/Q, h = g/(1 + g(g + k)), and the
/// output mix y = m0·x + m1·band + m2·low. Dimensionless.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Svf {
    /// `[g, g + k, h, m0, m1, m2]`, in this order in every flat table.
    pub coeffs: [f64; SVF_COEFFS],
}

impl Svf {
    /// The SVF that realises the digital biquad `b` exactly (up to rounding).
    ///
    /// The bilinear pre-image of H(z) with s = (z−1)/(z+1) is
    /// (n2 s² + n1 s + n0)/(d2 s² + d1 s + d0) with d2 = 1 − a1 + a2, d1 = 2(1 − a2),
    /// d0 = 1 + a1 + a2 and n2 = b0 − b1 + b2, n1 = 2(b0 − b2), n0 = b0 + b1 + b2; its poles give
    /// g = √(d0/d2), k = d1/(d2 g), and its numerator the high/band/low-pass mix.
    /// Requires stable complex or real poles away from z = −1 (d0, d2 > 0), which every
    /// section designed in this module has.
    pub fn from_biquad(b: &Biquad) -> Svf {
        let [b0, b1, b2, a1, a2] = b.0;
        let d2 = 1.0 - a1 + a2;
        let d1 = 2.0 * (1.0 - a2);
        let d0 = 1.0 + a1 + a2;
        let n2 = b0 - b1 + b2;
        let n1 = 2.0 * (b0 - b2);
        let n0 = b0 + b1 + b2;
        let g = (d0 / d2).sqrt();
        let k = d1 / (d2 * g);
        let c_hp = n2 / d2;
        let c_bp = n1 / (d2 * g);
        let c_lp = n0 / d0;
        let h = g / (1.0 + g * (g + k));
        Svf {
            coeffs: [g, g + k, h, c_hp, c_bp - k * c_hp, c_lp - c_hp],
        }
    }

    /// One sample through the section: `c` its coefficients cast to `T`, `s` its two states
    /// `[s1, s2]` (band-pass and low-pass integrator memories, starting at 0).
    ///
    /// The update, in this order (transcribe literally into WGSL):
    /// ```text
    /// v3 = x - s2
    /// v1 = s1 + h*(v3 - (g+k)*s1)     // band-pass output
    /// v2 = s2 + g*v1                  // low-pass output
    /// s1 = 2*v1 - s1
    /// s2 = 2*v2 - s2
    /// y  = m0*x + m1*v1 + m2*v2
    /// ```
    /// Simper writes v1 = a1·s1 + a2·v3 with a1 = 1/(1 + g(g+k)) ≈ 1 − ε; the form above is the
    /// same value without that ill-conditioned coefficient.
    #[inline(always)]
    pub fn tick<T: Float>(c: &[T; SVF_COEFFS], s: &mut [T], x: T) -> T {
        let two = T::one() + T::one();
        let v3 = x - s[1];
        let v1 = s[0] + c[2] * (v3 - c[1] * s[0]);
        let v2 = s[1] + c[0] * v1;
        s[0] = two * v1 - s[0];
        s[1] = two * v2 - s[1];
        c[3] * x + c[4] * v1 + c[5] * v2
    }

    /// The coefficients cast to `T` (the f32 instantiation rounds each once, here).
    pub fn cast<T: Float>(&self) -> [T; SVF_COEFFS] {
        self.coeffs.map(|v| T::from(v).unwrap_or_else(T::zero))
    }
}

/// Product of the responses of a cascade of biquads at `f_hz`.
pub fn cascade_response(sections: &[Biquad], f_hz: f64, fs_hz: f64) -> Complex64 {
    sections.iter().fold(Complex64::new(1.0, 0.0), |acc, s| {
        acc * s.response(f_hz, fs_hz)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The SVF realisation must reproduce the direct-form biquad sample by sample.
    #[test]
    fn svf_matches_direct_form() {
        let fs = 500.0;
        let w = 2.0 * std::f64::consts::PI * 3.0;
        let b = Biquad::bilinear([1.0, 0.3 * w, 0.5 * w * w], [1.0, w / 0.7, w * w], 2.0 * fs);
        let svf = Svf::from_biquad(&b);
        let c = svf.cast::<f64>();
        let mut s = [0.0; 2];
        let (mut x1, mut x2, mut y1, mut y2) = (0.0, 0.0, 0.0, 0.0);
        let [b0, b1, b2, a1, a2] = b.0;
        for n in 0..2000 {
            let x = ((n * 7919) % 101) as f64 / 50.0 - 1.0;
            let y_df = b0 * x + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
            (x2, x1, y2, y1) = (x1, x, y1, y_df);
            let y = Svf::tick(&c, &mut s, x);
            assert!((y - y_df).abs() < 1e-9, "n={n}: {y} vs {y_df}");
        }
    }

    #[test]
    fn identity_is_pass_through() {
        let c = Svf::from_biquad(&Biquad::IDENTITY).cast::<f64>();
        let mut s = [0.0; 2];
        for x in [1.0, -2.0, 0.5] {
            assert!((Svf::tick(&c, &mut s, x) - x).abs() < 1e-15);
        }
    }
}
