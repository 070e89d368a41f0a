//! sin and cos of the body's pitch and roll angles: for |x| < [`SMALL_ANGLE`] Taylor
//! polynomials whose last roundings are carried in double-double ([`sin_cos_kernel`]: error
//! a small fraction of an ulp, so the results are the correctly rounded ones), else
//! `f64::sin_cos`. The library (glibc, which the old CPU path called) is off by its last bit
//! on about one value in 10⁵ body angles (1.6·10⁻³ over ±0.3 rad), always where the exact
//! value lies close to a rounding midpoint; those last bits reach the ill-conditioned 50–80 Hz
//! band metrics as 10⁻¹¹–10⁻¹⁰ relative changes. So where the kernel's double-double says
//! the value lies that close ([`MIDPOINT_TIERS`]), the library's pair is taken for that
//! angle (0.4–0.7 % of the angles of real runs): glibc's bits everywhere, 0 differences in
//! 10⁷ random angles. The kernel is written once, generic
//! over [`KernelArith`]: the scalar reference runs it on `f64`, the lane path
//! (`sim::lanes::rhs`) on vectors, the same operations in the same order (fused multiply-adds
//! in both), so the two agree bit for bit. A library sine per lane, a call that also spills
//! every vector register, cost about a fifth of the lane integration.
//!
//! Why not the fdlibm kernel polynomials (the first lane version): they are minimax over
//! [−π/4, π/4], and their S1 differs from −1/6 by 2·10⁻¹⁴ relative; on body angles of
//! 10⁻³–10⁻² rad that put them 10⁻⁴–10⁻³ ulp off the true sine, so on a few inputs in 10⁴
//! the result was the other neighbour of the library's, and over 20 000 steps those ulps
//! reached the 50–80 Hz bands as 10⁻¹⁰ relative changes against the old (library) CPU path.

use std::ops::{Add, Mul, Neg, Sub};

/// Where the polynomials stop, rad: at 0.3 the truncated Taylor series' error is below
/// 10⁻⁶ ulp. Body angles on a road stay two orders of magnitude below it; a larger one
/// takes the library path.
pub const SMALL_ANGLE: f64 = 0.3;

/// Below 2⁻²⁷ rad, sin x = x and cos x = 1 in f64 (x³/6 and x²/2 are below a quarter ulp; it
/// also keeps sin(−0) = −0).
pub const TINY_ANGLE: f64 = 7.450_580_596_923_828e-9;

/// −1/6 rounded to nearest, and the rest: −1/6 = S1_HI + S1_LO within 10⁻³³ relative.
const S1_HI: f64 = -1.0 / 6.0;
const S1_LO: f64 = -9.251_858_538_542_97e-18;

/// The sine's Taylor coefficients of x⁵ … x¹⁵ (±1/k!, rounded to nearest; k! is exact).
/// Truncation after x¹⁵: x¹⁷/17! ≤ 4·10⁻²⁴ at 0.3 rad.
pub const SIN_TAYLOR: [f64; 6] = [
    1.0 / 120.0,
    -1.0 / 5_040.0,
    1.0 / 362_880.0,
    -1.0 / 39_916_800.0,
    1.0 / 6_227_020_800.0,
    -1.0 / 1_307_674_368_000.0,
];

/// The cosine's Taylor coefficients of x⁴ … x¹⁶. Truncation after x¹⁶: x¹⁸/18! ≤ 10⁻²⁶.
pub const COS_TAYLOR: [f64; 7] = [
    1.0 / 24.0,
    -1.0 / 720.0,
    1.0 / 40_320.0,
    -1.0 / 3_628_800.0,
    1.0 / 479_001_600.0,
    -1.0 / 87_178_291_200.0,
    1.0 / 20_922_789_888_000.0,
];

/// The arithmetic the kernel (and `model::quotient`) needs: IEEE +, −, ×, negation, a fused
/// multiply-add, and constants, for `f64` (here) and for a lane vector
/// (`sim::lanes::simd::V`).
pub trait KernelArith:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Neg<Output = Self>
{
    /// The constant k (in every lane).
    fn konst(self, k: f64) -> Self;
    /// self·b + c with one rounding.
    fn fma(self, b: Self, c: Self) -> Self;
}

impl KernelArith for f64 {
    #[inline(always)]
    fn konst(self, k: f64) -> f64 {
        k
    }
    #[inline(always)]
    fn fma(self, b: f64, c: f64) -> f64 {
        self.mul_add(b, c)
    }
}

/// How close to a rounding midpoint the kernel's exact value may lie before the library
/// decides the angle, by |x|: (up to this |x| rad, the threshold). The threshold is in units
/// of the gap from hi to its neighbour on lo's side (½ is the midpoint): the library's pair
/// is taken where |lo| > threshold · gap for the sine or the cosine, tested as
/// fl(hi + lo·½/threshold) ≠ hi, one fused multiply-add ([`midpoint_probe_factor`]).
/// Chosen from measurement (`examples/sin_cos_midpoints.rs`, 10⁷ angles, "glibc's bits" in
/// `results/bench/cpu-lanes-cpufast2.md`): every value where glibc's sin or cos differs from
/// the kernel's lies at |lo| ≥ 0.499989 gap below 0.01 rad, ≥ 0.4969 gap below 0.1 rad and
/// ≥ 0.4847 gap up to 0.3 rad (glibc's own error grows with its range split at 0.126 rad),
/// so the distances from the midpoint that trigger, 10⁻³, 10⁻² and 0.05 gap, are 90, 3.3
/// and 3.3 times the farthest disagreement seen, and all are beyond the kernel's own error
/// (< 10⁻³ ulp at 0.3 rad, ≈ x²/6 ulp below). Body angles on a road lie mostly in the
/// first tier, where 0.4 % of angles go to the library.
pub const MIDPOINT_TIERS: [(f64, f64); 3] = [(0.01, 0.499), (0.1, 0.49), (SMALL_ANGLE, 0.45)];

/// ½ / threshold of [`MIDPOINT_TIERS`] for |x| = `ax` (the caller's probe factor; the lane
/// path selects the same constants by vector compares).
#[inline(always)]
pub fn midpoint_probe_factor(ax: f64) -> f64 {
    let [(x0, t0), (x1, t1), (_, t2)] = MIDPOINT_TIERS;
    0.5 / if ax < x0 {
        t0
    } else if ax < x1 {
        t1
    } else {
        t2
    }
}

/// The kernel's results: the rounded sine and cosine and what their last roundings dropped
/// (sin x ≈ sin + sin_lo within 10⁻³ ulp), from which the caller tells whether the exact
/// value lies near a rounding midpoint, where the library may round the other way.
#[derive(Clone, Copy, Debug)]
pub struct KernelSinCos<T> {
    /// sin x, rounded to nearest (within the kernel's 10⁻³ ulp).
    pub sin: T,
    /// cos x, likewise.
    pub cos: T,
    /// What the sine's last rounding dropped: sin x ≈ sin + sin_lo.
    pub sin_lo: T,
    /// What the cosine's last rounding dropped.
    pub cos_lo: T,
}

impl<T: KernelArith + PartialEq> KernelSinCos<T> {
    /// Whether the sine or the cosine lies near a rounding midpoint, given the probe factor
    /// k = [`midpoint_probe_factor`]: fl(hi + lo·k) ≠ hi. Then the library's pair is taken
    /// (both, so an angle's pair is the library's or the kernel's, never mixed).
    #[inline(always)]
    pub fn near_midpoint(&self, k: T) -> bool {
        self.sin_lo.fma(k, self.sin) != self.sin || self.cos_lo.fma(k, self.cos) != self.cos
    }
}

/// (sin x, cos x) for TINY_ANGLE ≤ |x| < SMALL_ANGLE (outside, see [`body_sin_cos`]).
///
/// sin x = x + x³·(−1/6 + z·Q(z)), z = x²: x² and x³ are formed exactly as double-doubles
/// (the FMA gives each product's rounding error), −1/6 is carried as S1_HI + S1_LO, the
/// product x³·(…) as a double-double, and the final x + tail by Fast2Sum (|x| > |tail|), so
/// the only roundings left are those of the small terms, below 10⁻³ ulp of the result at
/// 0.3 rad and ≈ x²/6 ulp below it. cos x = 1 − z/2 + z²·C(z): z/2 exactly as a
/// double-double, 1 − z/2 by Fast2Sum, and the z²·C term (≤ x⁴/24) in plain doubles.
#[inline(always)]
pub fn sin_cos_kernel<T: KernelArith>(x: T) -> KernelSinCos<T> {
    let z = x * x;
    let zl = x.fma(x, -z);
    // sin: x³ = a + al.
    let a = x * z;
    let al = x.fma(z, -a) + x * zl;
    let [t2, t3, t4, t5, t6, t7] = SIN_TAYLOR;
    let q = x.konst(t2)
        + z * (x.konst(t3)
            + z * (x.konst(t4) + z * (x.konst(t5) + z * (x.konst(t6) + z * x.konst(t7)))));
    let pl = x.konst(S1_LO) + z * q;
    let s1 = x.konst(S1_HI);
    let th = a * s1;
    let tl = a.fma(s1, -th) + (a * pl + al * s1);
    let s = x + th;
    let e = (x - s) + th;
    let r = e + tl;
    let sin = s + r;
    // cos: 1 − w + z²·C, w = z/2 + zl/2.
    let [c2, c3, c4, c5, c6, c7, c8] = COS_TAYLOR;
    let one = x.konst(1.0);
    let half = x.konst(0.5);
    let w = half * z;
    let h = one - w;
    let eh = (one - h) - w;
    let c = x.konst(c2)
        + z * (x.konst(c3)
            + z * (x.konst(c4)
                + z * (x.konst(c5) + z * (x.konst(c6) + z * (x.konst(c7) + z * x.konst(c8))))));
    let tail = (eh - half * zl) + (z * z) * c;
    let cos = h + tail;
    // What each last rounding dropped (Fast2Sum: |s| ≥ |r|, |h| ≥ |tail|).
    let sin_lo = (s - sin) + r;
    let cos_lo = (h - cos) + tail;
    KernelSinCos {
        sin,
        cos,
        sin_lo,
        cos_lo,
    }
}

/// (sin x, cos x) of a body angle x, rad.
#[inline]
pub fn body_sin_cos(x: f64) -> (f64, f64) {
    let ax = x.abs();
    if ax < TINY_ANGLE {
        return (x, 1.0);
    }
    if !(ax < SMALL_ANGLE) {
        return x.sin_cos();
    }
    let k = sin_cos_kernel(x);
    if k.near_midpoint(midpoint_probe_factor(ax)) {
        return x.sin_cos();
    }
    (k.sin, k.cos)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// S1_LO is the rest of −1/6: 6·(S1_HI + S1_LO) = −1 to within 10⁻³² (FMA-exact residue).
    #[test]
    fn the_split_of_minus_a_sixth_is_exact_to_double_double() {
        let residue = 6f64.mul_add(S1_HI, 1.0); // 1 + 6·S1_HI, exact
        assert!(residue != 0.0);
        assert!((residue + 6.0 * S1_LO).abs() < 1e-32, "{residue:e}");
    }
}
