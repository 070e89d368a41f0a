//! The CPU (f64) right-hand side, evaluated directly from the [`ModelDescription`] data.

use super::controller::{control_forces, ControlParams};
use super::description::{
    ModelDescription, Point, DOF_BOUNCE, DOF_PITCH, DOF_ROLL, N_DOF, N_STATE,
};
use super::small_angle::body_sin_cos;

/// Kinematic context of one evaluation: the body's sines and cosines, computed once.
#[derive(Clone, Copy, Debug)]
pub struct BodyAngles {
    /// sin θ, cos θ, sin α, cos α.
    pub sin_t: f64,
    pub cos_t: f64,
    pub sin_a: f64,
    pub cos_a: f64,
}

impl BodyAngles {
    /// From the positions q (the small-angle polynomials the lane path shares).
    #[inline]
    pub fn new(q: &[f64]) -> Self {
        let (sin_t, cos_t) = body_sin_cos(q[DOF_PITCH]);
        let (sin_a, cos_a) = body_sin_cos(q[DOF_ROLL]);
        BodyAngles {
            sin_t,
            cos_t,
            sin_a,
            cos_a,
        }
    }
}

/// Position (m) and velocity (m/s) of a point.
#[inline]
pub fn point_motion(
    pt: Point,
    q: &[f64],
    v: &[f64],
    ang: &BodyAngles,
    road_z: &[f64; 4],
    road_zd: &[f64; 4],
) -> (f64, f64) {
    match pt {
        Point::Dof(i) => (q[i], v[i]),
        Point::Body { p, r } => (
            q[DOF_BOUNCE] + p * ang.sin_t + r * ang.sin_a,
            v[DOF_BOUNCE] + p * ang.cos_t * v[DOF_PITCH] + r * ang.cos_a * v[DOF_ROLL],
        ),
        Point::Road { corner } => (road_z[corner], road_zd[corner]),
    }
}

/// Adds a vertical force F (N) acting at `pt` to the generalised forces.
#[inline]
pub fn apply_force(pt: Point, f: f64, ang: &BodyAngles, gen: &mut [f64; N_DOF]) {
    match pt {
        Point::Dof(i) => gen[i] += f,
        Point::Body { p, r } => {
            gen[DOF_BOUNCE] += f;
            gen[DOF_PITCH] += p * ang.cos_t * f;
            gen[DOF_ROLL] += r * ang.cos_a * f;
        }
        Point::Road { .. } => {}
    }
}

/// Quantities of interest besides the derivative, from the same evaluation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RhsExtras {
    /// Applied actuator force per corner, N (+ pushes the body up).
    pub actuator: [f64; 4],
    /// Suspension travel per corner (body point minus wheel), m.
    pub travel: [f64; 4],
    /// Dynamic tyre force per corner (compression +), N.
    pub tyre_force: [f64; 4],
}

/// Evaluates dx/dt for state x = [q (19), v (19), û (3)] with road inputs at the four corners.
pub fn rhs(
    desc: &ModelDescription,
    ctrl: &ControlParams,
    x: &[f64; N_STATE],
    road_z: &[f64; 4],
    road_zd: &[f64; 4],
    dx: &mut [f64; N_STATE],
) -> RhsExtras {
    let (q, rest) = x.split_at(N_DOF);
    let (v, u_hat) = rest.split_at(N_DOF);
    let ang = BodyAngles::new(q);
    let mut gen = [0.0; N_DOF];
    let mut extras = RhsExtras::default();
    for (li, link) in desc.links.iter().enumerate() {
        let (zl, vl) = point_motion(link.lower, q, v, &ang, road_z, road_zd);
        let (zu, vu) = point_motion(link.upper, q, v, &ang, road_z, road_zd);
        let f = link
            .law
            .apply(link.k * (zu - zl) + link.c * (vu - vl), zu - zl, vu - vl);
        apply_force(link.upper, -f, &ang, &mut gen);
        apply_force(link.lower, f, &ang, &mut gen);
        // Links 0..4 are the suspensions, 4..8 the tyres (description order).
        if li < 4 {
            extras.travel[li] = zu - zl;
        } else if li < 8 {
            extras.tyre_force[li - 4] = -f;
        }
    }
    let (corner, du_hat) = control_forces(desc, ctrl, q, v, u_hat);
    for (act, &f) in desc.actuators.iter().zip(&corner) {
        apply_force(act.body, f, &ang, &mut gen);
        gen[act.wheel] -= f;
    }
    extras.actuator = corner;
    dx[..N_DOF].copy_from_slice(v);
    // A division (the old semantics); the lane path gets the same bits from the reciprocal
    // with an FMA correction (`model::quotient`).
    for i in 0..N_DOF {
        dx[N_DOF + i] = gen[i] / desc.inertia[i];
    }
    dx[2 * N_DOF..].copy_from_slice(&du_hat);
    extras
}
