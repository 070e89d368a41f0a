//! g / m without a division: the FMA-corrected reciprocal quotient the lane path uses for
//! the accelerations (`sim::lanes::rhs`), equal to the scalar reference's `g / m` bit for
//! bit. A vector division costs about 16 multiplies' throughput and the right-hand side
//! has 19 of them; the reciprocal r = RN(1/m) of each inertia is formed once per group.
//!
//! Markstein's theorem (P. Markstein, IBM J. Res. Dev. 34 (1990); Muller et al., *Handbook
//! of Floating-Point Arithmetic*, 2nd ed., §4.9): in binary floating point with rounding to
//! nearest, let y = RN(1/m) (within half an ulp of 1/m) and q a faithful approximation of
//! g/m (within one ulp). Then the remainder e = g − m·q is a floating-point number, an FMA
//! computes it exactly, and RN(q + e·y) = RN(g/m). Its conditions, and why they hold here:
//! - y is the correctly rounded reciprocal: `1.0 / m`, an IEEE division.
//! - q0 = RN(g·y) is faithful: g·y = (g/m)(1 + δ) with |δ| ≤ 2⁻⁵³, and the rounding of the
//!   product adds at most half an ulp.
//! - No overflow, and no underflow of q or of the remainder (the remainder is exact only
//!   while g's exponent leaves 53 bits above the subnormal range): |g| between 2⁻⁹⁰⁰ and
//!   2⁹⁰⁰, m between 2⁻⁹⁰ and 2⁹⁰. The inertias are 1–10⁴ kg or kg·m²; a generalised force
//!   below 10⁻²⁷⁰ N is zero for every purpose, and g = ±0 gives ±0 exactly as g / m does.
//!
//! `tests/physics/lanes_quotient.rs` checks it against `g / m` for every inertia of the
//! paper's and the calibrated occupant's model, on random and edge g.
//!
//! Written once, generic over the arithmetic ([`KernelArith`]: `f64` for the tests, a lane
//! vector in `sim::lanes::rhs`), so the sequence the tests hold to the division is the one
//! the lanes execute.

use super::small_angle::KernelArith;

/// g / m from r = RN(1/m) (`1.0 / m`): q0 = g·r, the negated remainder e = fma(q0, m, −g),
/// q = fma(−e, r, q0); equal to `g / m` under the module's conditions. The remainder is
/// formed negated (the same number, sign flipped exactly) so that the signed zeros come out
/// as the division's: for g = −0 the textbook fma(−q0, m, g) gives +0 and the result +0.
#[inline(always)]
pub fn reciprocal_quotient<T: KernelArith>(g: T, m: T, r: T) -> T {
    let q0 = g * r;
    let e = q0.fma(m, -g);
    (-e).fma(r, q0)
}
