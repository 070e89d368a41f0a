//! The sliding-mode controller (paper section 3, eqs. 19–21, Appendix B) and the
//! distribution of its body-frame forces to the four corners.
//!
//! σ_y = α1 (x1r − y5) + (x20r − ẏ5), likewise σ_θ (α2) and σ_α (α3);
//! u_y = û_y + m5 Γ1 σ_y, u_θ = û_θ + Iθ Γ2 σ_θ, u_α = û_α + Iα Γ3 σ_α;
//! τ dû/dt = u − û (eq. 20), where u is the body-frame total of the corner forces actually
//! applied: without a force limit that is exactly eq. 20; with one, the estimate follows the
//! clipped force, which keeps the low-pass from winding up.

use super::description::{ModelDescription, DOF_BOUNCE, DOF_PITCH, DOF_ROLL, N_DOF};

/// One instance's controller setting (all sweepable).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlParams {
    /// false: passive suspension (no actuator force, controller states stay 0).
    pub active: bool,
    /// Γ1..Γ3, 1/s.
    pub gamma: [f64; 3],
    /// α1..α3, 1/s.
    pub alpha: [f64; 3],
    /// Low-pass time constant τ, s.
    pub tau: f64,
    /// Position references (m, rad, rad).
    pub x_ref: [f64; 3],
    /// Velocity references (m/s, rad/s, rad/s).
    pub v_ref: [f64; 3],
    /// Per-corner force limit, N (`f64::INFINITY` for none).
    pub force_limit: f64,
}

impl ControlParams {
    /// The passive suspension.
    pub fn passive() -> Self {
        ControlParams {
            active: false,
            gamma: [0.0; 3],
            alpha: [0.0; 3],
            tau: 1.0,
            x_ref: [0.0; 3],
            v_ref: [0.0; 3],
            force_limit: f64::INFINITY,
        }
    }

    /// Refuses a sliding-mode setting outside a controller's range (τ = 0 makes its
    /// low-pass pole infinite; the linearisation would hold inf and the eigen-solver spin).
    /// The config is checked when it loads; this catches settings made elsewhere (a CLI
    /// `--controller sliding-mode` on a passive config, a swept τ or Γ).
    pub fn check(&self) -> crate::error::Result<()> {
        use crate::config::bounds::{each_within, within, GAIN_PER_S, TAU_S};
        if !self.active {
            return Ok(());
        }
        within("controller.tau", self.tau, TAU_S, "s")?;
        each_within("controller.gamma", &self.gamma, GAIN_PER_S, "1/s")?;
        each_within("controller.alpha", &self.alpha, GAIN_PER_S, "1/s")
    }
}

/// The sliding variables σ_y, σ_θ, σ_α from positions q and velocities v.
#[inline]
pub fn sliding_surfaces(p: &ControlParams, q: &[f64], v: &[f64]) -> [f64; 3] {
    let dofs = [DOF_BOUNCE, DOF_PITCH, DOF_ROLL];
    std::array::from_fn(|i| p.alpha[i] * (p.x_ref[i] - q[dofs[i]]) + (p.v_ref[i] - v[dofs[i]]))
}

/// Distributes body-frame forces (u_y N, u_θ N·m, u_α N·m) to the corners (Appendix B):
/// the unique split with Σu_i = u_y, Σp_i u_i = u_θ, Σr_i u_i = u_α and u3/u4 = d/c.
#[inline]
pub fn distribute(a: f64, b: f64, c: f64, d: f64, u: [f64; 3]) -> [f64; 4] {
    let den = (a + b) * (c + d);
    let [uy, ut, ua] = u;
    [
        (b * d * uy + d * ut - (a + b) * ua) / den,
        (b * c * uy + c * ut + (a + b) * ua) / den,
        d * (a * uy - ut) / den,
        c * (a * uy - ut) / den,
    ]
}

/// Body-frame totals (Σu_i, Σp_i u_i, Σr_i u_i) of corner forces, with lever arms (p, r).
#[inline]
pub fn collect(arms: &[(f64, f64); 4], u: &[f64; 4]) -> [f64; 3] {
    let mut out = [0.0; 3];
    for (ui, &(p, r)) in u.iter().zip(arms) {
        out[0] += ui;
        out[1] += p * ui;
        out[2] += r * ui;
    }
    out
}

/// Corner forces (N) commanded by the controller for state (q, v, û), after clipping to
/// the force limit, and the time derivative of û.
#[inline]
pub fn control_forces(
    desc: &ModelDescription,
    p: &ControlParams,
    q: &[f64],
    v: &[f64],
    u_hat: &[f64],
) -> ([f64; 4], [f64; 3]) {
    if !p.active {
        return ([0.0; 4], [0.0; 3]);
    }
    let sigma = sliding_surfaces(p, q, v);
    let inertia = [desc.inertia[0], desc.inertia[1], desc.inertia[2]];
    let u_body: [f64; 3] = std::array::from_fn(|i| u_hat[i] + inertia[i] * p.gamma[i] * sigma[i]);
    let (a, b) = (desc.arms[0].0, -desc.arms[2].0);
    let (c, d) = (-desc.arms[0].1, desc.arms[1].1);
    let mut corner = distribute(a, b, c, d, u_body);
    for f in corner.iter_mut() {
        *f = f.clamp(-p.force_limit, p.force_limit);
    }
    let applied = collect(&desc.arms, &corner);
    let du_hat = std::array::from_fn(|i| (applied[i] - u_hat[i]) / p.tau);
    (corner, du_hat)
}

/// Compile-time check that the controller uses the first three DOFs as the body.
const _: () = assert!(DOF_BOUNCE == 0 && DOF_PITCH == 1 && DOF_ROLL == 2 && N_DOF == 19);
