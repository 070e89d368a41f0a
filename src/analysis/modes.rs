//! Natural frequencies, modal damping and the eigenvalues of the full state matrix.
//!
//! Two complementary views:
//! * the undamped modes of the passive structure, from the symmetric problem
//!   M^−½ K M^−½ ψ = ω² ψ (φ = M^−½ ψ), each with its dominant degree of freedom (largest
//!   share of modal kinetic energy m_i φ_i² = ψ_i²) and its modal damping ratio
//!   φᵀCφ / (2ω φᵀMφ) (exact only for proportional damping, a guide otherwise);
//! * the complex eigenvalues λ of the full state matrix A (with the controller when it is
//!   active), with ζ = −Re λ / |λ|. These decide stability (Re λ > 0 is an unstable loop)
//!   and the explicit RK4 step limit, which the undamped modes cannot.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use serde::Serialize;

use crate::error::Result;

use super::mechanics::{mechanical_matrices, MechanicalMatrices};
use super::sanity::{sanity_report, SanityReport};
use crate::integrate::{max_stable_step, rk4_step_limit};
use crate::model::{linearise, ControlParams, LinearModel, ModelDescription, DOF_NAMES, N_DOF};

/// One undamped mode of the passive structure.
#[derive(Clone, Debug, Serialize)]
pub struct Mode {
    /// Undamped natural frequency, Hz.
    pub freq_hz: f64,
    /// Modal damping ratio φᵀCφ / (2ω φᵀMφ), dimensionless.
    pub damping_ratio: f64,
    /// Degree of freedom with the largest share of the modal kinetic energy.
    pub dominant: String,
    /// That share, 0..1.
    pub dominant_share: f64,
    /// Mass-normalised mode shape φ (φᵀMφ = 1), q order; m or rad per √kg.
    pub shape: Vec<f64>,
}

/// One eigenvalue of the state matrix (of a conjugate pair, the one with Im λ ≥ 0).
#[derive(Clone, Debug, Serialize)]
pub struct Eigen {
    /// Re λ, 1/s.
    pub re: f64,
    /// Im λ, rad/s (≥ 0).
    pub im: f64,
    /// |λ|, 1/s.
    pub abs: f64,
    /// |λ| / 2π, Hz: the undamped frequency of the pole.
    pub freq_hz: f64,
    /// Im λ / 2π, Hz: the damped oscillation frequency (0 for real poles).
    pub damped_freq_hz: f64,
    /// ζ = −Re λ / |λ|.
    pub damping_ratio: f64,
    /// Degree of freedom with the largest share m_i |v_i|² of the eigenvector's motion.
    pub dominant: String,
    /// Re λ > 0: the linearised motion grows.
    pub unstable: bool,
    /// Largest stable RK4 step for this eigenvalue alone, s (null when unstable).
    pub rk4_step_s: Option<f64>,
}

/// The whole modal report of `ridesweep modes`.
#[derive(Clone, Debug, Serialize)]
pub struct ModalReport {
    /// "passive" or "sliding-mode": which state matrix the eigenvalues belong to.
    pub controller: String,
    /// Undamped modes of the passive structure, ascending frequency.
    pub modes: Vec<Mode>,
    /// Eigenvalues of A, ascending |λ|.
    pub eigenvalues: Vec<Eigen>,
    /// max |λ|, 1/s.
    pub fastest_eigenvalue_per_s: f64,
    /// Explicit RK4 stability limit on the step, s (over the stable eigenvalues).
    pub rk4_dt_limit_s: f64,
    /// The eigenvalues with Re λ > 0 (empty for a stable model).
    pub unstable: Vec<Eigen>,
    /// Static deflections, link resonances and flags.
    pub sanity: SanityReport,
}

/// The undamped modes of M q̈ + K q = 0 with modal damping from C, ascending frequency.
pub fn undamped_modes(mech: &MechanicalMatrices) -> Vec<Mode> {
    let n = mech.m.len();
    let ks = mech.mass_normalised(&mech.k);
    let cs = mech.mass_normalised(&mech.c);
    let eig = ks.symmetric_eigen();
    let mut modes: Vec<Mode> = (0..n)
        .map(|r| {
            let psi = eig.eigenvectors.column(r).into_owned();
            let omega = eig.eigenvalues[r].max(0.0).sqrt();
            // ψ is unit length, so ψ_i² are the kinetic-energy shares and φᵀMφ = 1.
            let (dom, share) = (0..n)
                .map(|i| (i, psi[i] * psi[i]))
                .fold((0, -1.0), |a, b| if b.1 > a.1 { b } else { a });
            let c_modal = (psi.transpose() * &cs * &psi)[(0, 0)];
            Mode {
                freq_hz: omega / std::f64::consts::TAU,
                damping_ratio: c_modal / (2.0 * omega),
                dominant: dof_name(dom),
                dominant_share: share,
                shape: (0..n).map(|i| psi[i] / mech.m[i].sqrt()).collect(),
            }
        })
        .collect();
    modes.sort_by(|a, b| a.freq_hz.total_cmp(&b.freq_hz));
    modes
}

fn dof_name(i: usize) -> String {
    DOF_NAMES
        .get(i)
        .copied()
        .unwrap_or("controller")
        .to_string()
}

/// Eigenvector of A for the eigenvalue λ by two steps of inverse iteration on A − μI, μ a
/// hair off λ (nalgebra 0.33 gives the eigenvalues of a general matrix but not its vectors).
pub fn eigenvector(a: &DMatrix<f64>, lambda: Complex64) -> DVector<Complex64> {
    let n = a.nrows();
    let mu = lambda + Complex64::new(1e-9, 1e-9) * lambda.norm().max(1.0);
    let shifted = DMatrix::from_fn(n, n, |i, j| {
        Complex64::new(a[(i, j)], 0.0) - if i == j { mu } else { Complex64::new(0.0, 0.0) }
    });
    let lu = shifted.lu();
    let mut v = DVector::from_fn(n, |i, _| Complex64::new(1.0 + 0.1 * i as f64, 0.3));
    for _ in 0..3 {
        if let Some(w) = lu.solve(&v) {
            let norm = w.iter().map(|c| c.norm_sqr()).sum::<f64>().sqrt();
            if norm > 0.0 && norm.is_finite() {
                v = w / Complex64::new(norm, 0.0);
            }
        }
    }
    v
}

/// The eigenvalues of the state matrix with their dominant degree of freedom, conjugate
/// pairs reported once, ascending |λ|. `inertia` weights the position part of each
/// eigenvector (kinetic-energy-like share m_i |q_i|², as the velocity part is λ q).
pub fn state_eigen(lin: &LinearModel, inertia: &[f64; N_DOF]) -> Result<Vec<Eigen>> {
    let lambdas = crate::model::eigen::eigenvalues(&lin.a)?;
    let mut out: Vec<Eigen> = lambdas
        .iter()
        .filter(|l| l.im >= 0.0)
        .map(|&l| {
            let v = eigenvector(&lin.a, l);
            let dom = (0..N_DOF)
                .map(|i| (i, inertia[i] * v[i].norm_sqr()))
                .fold((0, -1.0), |a, b| if b.1 > a.1 { b } else { a })
                .0;
            let abs = l.norm();
            let step = max_stable_step(l);
            Eigen {
                re: l.re,
                im: l.im,
                abs,
                freq_hz: abs / std::f64::consts::TAU,
                damped_freq_hz: l.im / std::f64::consts::TAU,
                damping_ratio: if abs > 0.0 { -l.re / abs } else { 0.0 },
                dominant: dof_name(dom),
                unstable: l.re > 0.0,
                rk4_step_s: step.is_finite().then_some(step),
            }
        })
        .collect();
    out.sort_by(|a, b| a.abs.total_cmp(&b.abs));
    Ok(out)
}

/// The full report for controller `ctrl` (the undamped modes are always the passive
/// structure's: the controller is not a spring but a feedback law with its own states).
pub fn modal_report(desc: &ModelDescription, ctrl: &ControlParams) -> Result<ModalReport> {
    ctrl.check()?;
    let mech = mechanical_matrices(desc);
    let lin = linearise(desc, ctrl);
    let lambdas = crate::model::eigen::eigenvalues(&lin.a)?;
    let eigenvalues = state_eigen(&lin, &desc.inertia)?;
    let unstable = eigenvalues.iter().filter(|e| e.unstable).cloned().collect();
    Ok(ModalReport {
        controller: if ctrl.active {
            "sliding-mode"
        } else {
            "passive"
        }
        .into(),
        modes: undamped_modes(&mech),
        fastest_eigenvalue_per_s: lambdas.iter().map(|l| l.norm()).fold(0.0, f64::max),
        rk4_dt_limit_s: rk4_step_limit(&lambdas),
        eigenvalues,
        unstable,
        sanity: sanity_report(desc),
    })
}

impl Eigen {
    /// "+0.61 ± 55.7i 1/s, 8.87 Hz, dominant wheel_1".
    pub fn describe(&self) -> String {
        format!(
            "λ = {:+.3} ± {:.3}i 1/s, {:.3} Hz, dominant {}",
            self.re, self.im, self.freq_hz, self.dominant
        )
    }
}

impl ModalReport {
    /// The readable text report.
    pub fn to_text(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        if !self.unstable.is_empty() {
            let _ = writeln!(s, "!!! closed loop UNSTABLE ({} model):", self.controller);
            for e in &self.unstable {
                let _ = writeln!(s, "!!!   {}", e.describe());
            }
            let _ = writeln!(s);
        }
        let _ = writeln!(s, "Undamped modes of the passive structure (M⁻¹K):");
        let _ = writeln!(
            s,
            "  {:>3}  {:>9}  {:>8}  {:<16} {:>9}",
            "#", "f (Hz)", "ζ modal (-)", "dominant", "share (-)"
        );
        for (i, m) in self.modes.iter().enumerate() {
            let _ = writeln!(
                s,
                "  {:>3}  {:>9.4}  {:>8.4}  {:<16} {:>9.3}",
                i + 1,
                m.freq_hz,
                m.damping_ratio,
                m.dominant,
                m.dominant_share
            );
        }
        let _ = writeln!(
            s,
            "\nEigenvalues of A ({}), one of each conjugate pair:",
            self.controller
        );
        let _ = writeln!(
            s,
            "  {:>12}  {:>12}  {:>11}  {:>10}  {:>7}  {:<16}",
            "Re λ (1/s)", "Im λ (rad/s)", "|λ|/2π (Hz)", "Im/2π (Hz)", "ζ (-)", "dominant"
        );
        for e in &self.eigenvalues {
            let _ = writeln!(
                s,
                "  {:>12.4}  {:>12.4}  {:>11.4}  {:>10.4}  {:>7.4}  {:<16} {}",
                e.re,
                e.im,
                e.freq_hz,
                e.damped_freq_hz,
                e.damping_ratio,
                e.dominant,
                if e.unstable { "UNSTABLE" } else { "" }
            );
        }
        let _ = writeln!(
            s,
            "\nfastest eigenvalue |λ|max = {:.4e} 1/s",
            self.fastest_eigenvalue_per_s
        );
        let _ = writeln!(
            s,
            "RK4 step limit            = {:.4e} s",
            self.rk4_dt_limit_s
        );
        if !self.unstable.is_empty() {
            let _ = writeln!(
                s,
                "(no step makes RK4 track an unstable loop: the limit above covers the stable poles only)"
            );
        }
        s.push('\n');
        s.push_str(&self.sanity.to_text());
        s
    }
}
