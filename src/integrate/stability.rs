//! The stability limit of explicit RK4 for a linear(ised) system.
//!
//! RK4 applied to x' = λx multiplies x by R(z) = 1 + z + z²/2 + z³/6 + z⁴/24, z = hλ, per
//! step; the step is stable when |R(hλ)| ≤ 1 for every eigenvalue λ. For each eigenvalue the
//! largest stable h along its ray is found by bisection on |R|; the limit is their minimum.
//! On the negative real axis this gives the textbook 2.7853/|λ|.

use num_complex::Complex64;

/// |R(z)| of classical RK4.
pub fn rk4_amplification(z: Complex64) -> f64 {
    (1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0).norm()
}

/// Largest h > 0 with |R(hλ)| ≤ 1 for one eigenvalue (∞ for λ = 0 or for roots in the
/// right half-plane, which no step makes stable: those are reported by the caller).
pub fn max_stable_step(lambda: Complex64) -> f64 {
    if lambda.norm() == 0.0 || lambda.re > 0.0 {
        return f64::INFINITY;
    }
    // |R| ≤ 1 near 0 along rays in the left half-plane (for purely imaginary λ, up to
    // |z| = 2√2). Find the first crossing beyond a small start by scanning, then bisect.
    let dir = lambda / lambda.norm();
    let mut lo = 0.0_f64;
    let mut hi = 0.05;
    while hi < 4.0 && rk4_amplification(dir * hi) <= 1.0 + 1e-12 {
        lo = hi;
        hi += 0.05;
    }
    if hi >= 4.0 {
        return 4.0 / lambda.norm();
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if rk4_amplification(dir * mid) <= 1.0 + 1e-12 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo / lambda.norm()
}

/// The RK4 step limit of a set of eigenvalues: min over λ of [`max_stable_step`].
pub fn rk4_step_limit(eigenvalues: &[Complex64]) -> f64 {
    eigenvalues
        .iter()
        .map(|&l| max_stable_step(l))
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn real_axis_limit_is_2_785() {
        let h = max_stable_step(Complex64::new(-1.0, 0.0));
        assert!((h - 2.785_293_563).abs() < 1e-6, "{h}");
    }

    #[test]
    fn imaginary_axis_limit_is_2_sqrt2() {
        let h = max_stable_step(Complex64::new(-1e-9, 1.0));
        assert!((h - 2.0 * 2f64.sqrt()).abs() < 1e-3, "{h}");
    }
}
