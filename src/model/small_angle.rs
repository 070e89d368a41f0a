//! sin and cos of the body's pitch and roll angles: for |x| < [`SMALL_ANGLE`] the fdlibm
//! kernel polynomials (`__kernel_sin`, `__kernel_cos` of Sun's fdlibm, which FreeBSD's and
//! musl's libm still use: error below 1 ulp there, no range reduction needed), else
//! `f64::sin_cos`. Plain multiplies and adds in a fixed order, so the lane path
//! (`sim::lanes::rhs`) evaluates the same polynomials in vectors and equals this bit for bit;
//! a library sine per lane, a call that also spills every vector register, cost about a
//! fifth of the lane integration. Against `f64::sin_cos` the results differ by at most an
//! ulp or two (`tests/physics/lanes_kernels.rs` holds it to 2e-16 relative).

/// Where the polynomials stop, rad: fdlibm's kernel cosine takes the simple form below
/// 0.3 (beyond, it needs a correction term). Body angles on a road stay two orders of
/// magnitude below it; a larger one takes the library path.
pub const SMALL_ANGLE: f64 = 0.3;

/// Below 2⁻²⁷ rad, sin x = x and cos x = 1 in f64 (fdlibm's early return; it also keeps
/// sin(−0) = −0).
pub const TINY_ANGLE: f64 = 7.450_580_596_923_828e-9;

/// `__kernel_sin` coefficients S1..S6.
pub const SIN_COEF: [f64; 6] = [
    -1.666_666_666_666_663_243_48e-1,
    8.333_333_333_322_489_461_24e-3,
    -1.984_126_982_985_794_931_34e-4,
    2.755_731_370_707_006_767_89e-6,
    -2.505_076_025_340_686_341_95e-8,
    1.589_690_995_211_550_102_21e-10,
];

/// `__kernel_cos` coefficients C1..C6.
pub const COS_COEF: [f64; 6] = [
    4.166_666_666_666_660_190_37e-2,
    -1.388_888_888_887_410_957_49e-3,
    2.480_158_728_947_672_941_78e-5,
    -2.755_731_435_139_066_330_35e-7,
    2.087_572_321_298_174_827_90e-9,
    -1.135_964_755_778_819_482_65e-11,
];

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
    let [s1, s2, s3, s4, s5, s6] = SIN_COEF;
    let [c1, c2, c3, c4, c5, c6] = COS_COEF;
    let z = x * x;
    let v = z * x;
    let r = s2 + z * (s3 + z * (s4 + z * (s5 + z * s6)));
    let sin = x + v * (s1 + z * r);
    let rc = z * (c1 + z * (c2 + z * (c3 + z * (c4 + z * (c5 + z * c6)))));
    let cos = 1.0 - (0.5 * z - z * rc);
    (sin, cos)
}
