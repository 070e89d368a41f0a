//! Eigenvalues of the linearised model with an iteration limit.
//!
//! nalgebra's plain `complex_eigenvalues` iterates without a limit; a
//! matrix with non-finite or wildly scaled entries (τ → 0, Γ = 1e300, m5 = 1e100) never
//! converges and the process spins at 100 % CPU. Every non-symmetric eigen-solve of the
//! model goes through here (the symmetric ones of `analysis` see only the mechanical matrices,
//! whose entries `config::bounds` keeps within a vehicle's range): a bounded Schur iteration whose failure is an error that says why.

use nalgebra::{DMatrix, Schur};
use num_complex::Complex64;

use crate::error::{Error, Result};

/// QR sweeps allowed per eigenvalue: a well-scaled 44 × 44 state matrix converges in a few
/// hundred sweeps in all; this leaves two orders of magnitude of headroom.
const SWEEPS_PER_ROW: usize = 1000;

fn check_entries(a: &DMatrix<f64>, what: &str) -> Result<()> {
    if let Some(v) = a.iter().find(|v| !v.is_finite()) {
        return Err(Error::param(
            "model",
            format!(
                "the {what} holds a non-finite entry ({v}): the model's parameters are out of \
                 range (a mass, spring, damper or controller.tau/gamma far from a vehicle's)"
            ),
        ));
    }
    Ok(())
}

fn not_converged(what: &str, a: &DMatrix<f64>) -> Error {
    let big = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    Error::param(
        "model",
        format!(
            "the eigenvalues of the {what} did not converge within {} iterations (largest \
             entry {big:.3e}): the model's parameters are out of range (a mass, spring, damper \
             or controller.tau/gamma far from a vehicle's)",
            SWEEPS_PER_ROW * a.nrows()
        ),
    )
}

/// The eigenvalues of the real square matrix `a` (the linearised state matrix), or an
/// error when they are not finite or the bounded Schur iteration does not converge.
pub fn eigenvalues(a: &DMatrix<f64>) -> Result<Vec<Complex64>> {
    let what = "linearised state matrix";
    check_entries(a, what)?;
    let schur = Schur::try_new(a.clone(), f64::EPSILON, SWEEPS_PER_ROW * a.nrows())
        .ok_or_else(|| not_converged(what, a))?;
    let ev: Vec<Complex64> = schur.complex_eigenvalues().iter().copied().collect();
    if ev.iter().any(|l| !l.re.is_finite() || !l.im.is_finite()) {
        return Err(not_converged(what, a));
    }
    Ok(ev)
}
