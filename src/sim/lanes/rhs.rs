//! The right-hand side of `model::rhs` for a group of instances at once, one instance per
//! lane: the same `ModelDescription` data walked link by link, with the scalar reference's
//! operations in the scalar reference's order, so every lane equals `model::rhs` of its
//! instance bit for bit (`tests/physics/lanes_kernels.rs`). Per-instance data (the controller
//! setting, the road inputs) is one vector per quantity (structure of arrays). A description
//! with the model's topology is walked in straight-line code (`lanes::straight`, the same
//! operations in the same order); any other by the generic walk over its links here.

use pulp::Simd;

use super::simd::{as_slice, as_slice_mut, mask_from_fn, MAX_LANES, V};
use super::straight::{StraightLinks, WalkInput};
use crate::model::description::{
    ModelDescription, Point, DOF_BOUNCE, DOF_PITCH, DOF_ROLL, N_DOF, N_STATE,
};
use crate::model::quotient::reciprocal_quotient;
use crate::model::small_angle::{
    body_sin_cos, midpoint_probe_factor, sin_cos_kernel, MIDPOINT_TIERS, SMALL_ANGLE, TINY_ANGLE,
};
use crate::model::ControlParams;

/// The controller settings of a group's lanes, one vector per parameter, with the products
/// the scalar code forms first (inertia·Γ) already formed: `a * b * c` is `(a * b) * c`.
/// On a cache-line boundary, its vectors first (`repr(C)`: declaration order), so that
/// every vector the right-hand side reads is one line (`lanes::simd::CacheAligned`).
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub struct LaneControl<S: Simd> {
    /// inertia[i]·Γ_i, i over bounce, pitch, roll.
    pub inertia_gamma: [V<S>; 3],
    /// α_i.
    pub alpha: [V<S>; 3],
    /// Position references.
    pub x_ref: [V<S>; 3],
    /// Velocity references.
    pub v_ref: [V<S>; 3],
    /// τ, s.
    pub tau: V<S>,
    /// Per-corner force limit, N.
    pub force_limit: V<S>,
    /// Inertia of every degree of freedom (the model's, in every lane), kg or kg m².
    pub inertia: [V<S>; N_DOF],
    /// RN(1 / inertia) of every degree of freedom, 1/kg or 1/(kg m²).
    pub inv_inertia: [V<S>; N_DOF],
    /// The description's links for the straight-line walk (`lanes::straight`), where the
    /// description has the model's topology; `None`: the generic walk over its links.
    pub straight: Option<StraightLinks<S>>,
    /// Lanes whose controller is active (the others get no actuator force, û stays 0).
    pub active: S::m64s,
    /// Whether any lane is active (an all-passive group skips the controller).
    pub any_active: bool,
}

impl<S: Simd> LaneControl<S> {
    /// From each lane's setting (`ctrl[l]`, one per lane).
    #[inline(always)]
    pub fn new(simd: S, desc: &ModelDescription, ctrl: &[ControlParams]) -> Self {
        let f = |g: &dyn Fn(&ControlParams) -> f64| V::from_fn(simd, |l| g(&ctrl[l]));
        LaneControl {
            active: mask_from_fn(simd, |l| ctrl[l].active),
            any_active: ctrl.iter().any(|c| c.active),
            inertia_gamma: std::array::from_fn(|i| f(&|c| desc.inertia[i] * c.gamma[i])),
            alpha: std::array::from_fn(|i| f(&|c| c.alpha[i])),
            x_ref: std::array::from_fn(|i| f(&|c| c.x_ref[i])),
            v_ref: std::array::from_fn(|i| f(&|c| c.v_ref[i])),
            tau: f(&|c| c.tau),
            force_limit: f(&|c| c.force_limit),
            inertia: std::array::from_fn(|i| V::splat(simd, desc.inertia[i])),
            inv_inertia: std::array::from_fn(|i| V::splat(simd, 1.0 / desc.inertia[i])),
            straight: StraightLinks::new(simd, desc),
        }
    }
}

/// What `model::RhsExtras` holds, per lane.
#[derive(Clone, Copy, Debug)]
pub struct LaneExtras<S: Simd> {
    /// Actuator force per corner, N.
    pub actuator: [V<S>; 4],
    /// Suspension travel per corner, m.
    pub travel: [V<S>; 4],
    /// Dynamic tyre force per corner, N.
    pub tyre_force: [V<S>; 4],
}

/// The body's sines and cosines, per lane: `model::small_angle::body_sin_cos` of each lane,
/// its kernel (`sin_cos_kernel`, generic) on the vectors (the same operations, so bit for
/// bit), and the library's `f64::sin_cos` for the lanes whose angle is outside the
/// polynomials' range or whose sine or cosine lies near a rounding midpoint (the scalar
/// rule, lane by lane: the library only where it may differ from the kernel).
#[derive(Clone, Copy)]
struct LaneAngles<S: Simd> {
    sin_t: V<S>,
    cos_t: V<S>,
    sin_a: V<S>,
    cos_a: V<S>,
}

#[inline(always)]
fn sin_cos<S: Simd>(x: V<S>) -> (V<S>, V<S>) {
    let simd = x.simd;
    let ax = x.abs();
    // Every lane below SMALL_ANGLE (NaN lanes are not): one vector compare and a mask test,
    // not a store and a compare per lane.
    let small = simd.less_than_f64s(ax.v, V::splat(simd, SMALL_ANGLE).v);
    let w = super::simd::lanes::<S>();
    if simd.first_true_m64s(simd.not_m64s(small)) < w {
        let xs = as_slice::<S>(&x.v);
        let mut s = [0.0; MAX_LANES];
        let mut c = [0.0; MAX_LANES];
        for l in 0..xs.len() {
            (s[l], c[l]) = body_sin_cos(xs[l]);
        }
        return (V::load(simd, &s[..w]), V::load(simd, &c[..w]));
    }
    let k = sin_cos_kernel(x);
    let one = V::splat(simd, 1.0);
    // Below TINY_ANGLE: x and 1, as the scalar early return.
    let tiny = simd.less_than_f64s(ax.v, V::splat(simd, TINY_ANGLE).v);
    let (mut sin, mut cos) = (k.sin.select_where(tiny, x), k.cos.select_where(tiny, one));
    // Near a midpoint (and not tiny, where the probes are moot): the library, lane by lane.
    // The probe factor of `midpoint_probe_factor`, by the same tiers (its value at each
    // tier's lower end).
    let [(x0, _), (x1, _), _] = MIDPOINT_TIERS;
    let f = |a: f64| V::splat(simd, midpoint_probe_factor(a));
    let kf = f(x1)
        .select_where(simd.less_than_f64s(ax.v, V::splat(simd, x1).v), f(x0))
        .select_where(simd.less_than_f64s(ax.v, V::splat(simd, x0).v), f(0.0));
    let exact = simd.and_m64s(
        simd.equal_f64s(k.sin_lo.mul_add(kf, k.sin).v, k.sin.v),
        simd.equal_f64s(k.cos_lo.mul_add(kf, k.cos).v, k.cos.v),
    );
    let near = simd.and_m64s(simd.not_m64s(exact), simd.not_m64s(tiny));
    if simd.first_true_m64s(near) < w {
        let xs = as_slice::<S>(&x.v);
        let flag_v = V::splat(simd, 0.0).select_where(near, one);
        let flags = as_slice::<S>(&flag_v.v);
        let ss = as_slice_mut::<S>(&mut sin.v);
        let cs = as_slice_mut::<S>(&mut cos.v);
        for l in 0..w {
            if flags[l] != 0.0 {
                (ss[l], cs[l]) = xs[l].sin_cos();
            }
        }
    }
    (sin, cos)
}

#[inline(always)]
fn motion<S: Simd>(
    pt: Point,
    q: &[V<S>],
    v: &[V<S>],
    ang: &LaneAngles<S>,
    road_z: &[V<S>; 4],
    road_zd: &[V<S>; 4],
) -> (V<S>, V<S>) {
    let simd = q[0].simd;
    match pt {
        Point::Dof(i) => (q[i], v[i]),
        Point::Body { p, r } => {
            let (p, r) = (V::splat(simd, p), V::splat(simd, r));
            (
                q[DOF_BOUNCE] + p * ang.sin_t + r * ang.sin_a,
                v[DOF_BOUNCE] + p * ang.cos_t * v[DOF_PITCH] + r * ang.cos_a * v[DOF_ROLL],
            )
        }
        Point::Road { corner } => (road_z[corner], road_zd[corner]),
    }
}

#[inline(always)]
fn apply<S: Simd>(pt: Point, f: V<S>, ang: &LaneAngles<S>, gen: &mut [V<S>; N_DOF]) {
    let simd = f.simd;
    match pt {
        Point::Dof(i) => gen[i] = gen[i] + f,
        Point::Body { p, r } => {
            let (p, r) = (V::splat(simd, p), V::splat(simd, r));
            gen[DOF_BOUNCE] = gen[DOF_BOUNCE] + f;
            gen[DOF_PITCH] = gen[DOF_PITCH] + p * ang.cos_t * f;
            gen[DOF_ROLL] = gen[DOF_ROLL] + r * ang.cos_a * f;
        }
        Point::Road { .. } => {}
    }
}

/// `model::controller::control_forces` per lane: the corner forces and dû/dt, zero in the
/// passive lanes (as the scalar passive branch returns).
#[inline(always)]
fn control<S: Simd>(
    desc: &ModelDescription,
    ctl: &LaneControl<S>,
    q: &[V<S>],
    v: &[V<S>],
    u_hat: &[V<S>],
) -> ([V<S>; 4], [V<S>; 3]) {
    let simd = q[0].simd;
    let zero = V::splat(simd, 0.0);
    if !ctl.any_active {
        return ([zero; 4], [zero; 3]);
    }
    // Explicit loops, no closures: a closure is not inlined into the dispatch's target
    // features, and the vector instructions inside it would become calls.
    let dofs = [DOF_BOUNCE, DOF_PITCH, DOF_ROLL];
    let mut u = [zero; 3];
    for i in 0..3 {
        let sigma = ctl.alpha[i] * (ctl.x_ref[i] - q[dofs[i]]) + (ctl.v_ref[i] - v[dofs[i]]);
        u[i] = u_hat[i] + ctl.inertia_gamma[i] * sigma;
    }
    // `controller::distribute` with the lever arms of the description.
    let (a, b) = (desc.arms[0].0, -desc.arms[2].0);
    let (c, d) = (-desc.arms[0].1, desc.arms[1].1);
    let den = V::splat(simd, (a + b) * (c + d));
    let [uy, ut, ua] = u;
    let (sa, sc, sd) = (V::splat(simd, a), V::splat(simd, c), V::splat(simd, d));
    let (sbd, sbc, sab) = (
        V::splat(simd, b * d),
        V::splat(simd, b * c),
        V::splat(simd, a + b),
    );
    let mut corner = [
        (sbd * uy + sd * ut - sab * ua) / den,
        (sbc * uy + sc * ut + sab * ua) / den,
        sd * (sa * uy - ut) / den,
        sc * (sa * uy - ut) / den,
    ];
    let lim = ctl.force_limit;
    let neg_lim = -lim;
    for f in corner.iter_mut() {
        *f = zero.select_where(ctl.active, f.clamp(neg_lim, lim));
    }
    // `controller::collect`: totals from 0.0, corner by corner.
    let mut applied = [zero; 3];
    for (ui, &(p, r)) in corner.iter().zip(&desc.arms) {
        applied[0] = applied[0] + *ui;
        applied[1] = applied[1] + V::splat(simd, p) * *ui;
        applied[2] = applied[2] + V::splat(simd, r) * *ui;
    }
    let mut du = [zero; 3];
    for i in 0..3 {
        du[i] = zero.select_where(ctl.active, (applied[i] - u_hat[i]) / ctl.tau);
    }
    (corner, du)
}

/// The generalised forces of `desc`'s links and actuators (`corner`), walking its links as
/// `model::rhs` does: any description.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn generic_walk<S: Simd>(
    desc: &ModelDescription,
    q: &[V<S>],
    v: &[V<S>],
    ang: &LaneAngles<S>,
    road_z: &[V<S>; 4],
    road_zd: &[V<S>; 4],
    corner: &[V<S>; 4],
    extras: &mut LaneExtras<S>,
) -> [V<S>; N_DOF] {
    let mut gen = [V::splat(q[0].simd, 0.0); N_DOF];
    for (li, link) in desc.links.iter().enumerate() {
        let (zl, vl) = motion(link.lower, q, v, ang, road_z, road_zd);
        let (zu, vu) = motion(link.upper, q, v, ang, road_z, road_zd);
        let (x, xd) = (zu - zl, vu - vl);
        let simd = q[0].simd;
        let f = super::contact::LaneLaw::new(simd, &link.law).apply(
            V::splat(simd, link.k) * x + V::splat(simd, link.c) * xd,
            x,
            xd,
        );
        apply(link.upper, -f, ang, &mut gen);
        apply(link.lower, f, ang, &mut gen);
        // Links 0..4 are the suspensions, 4..8 the tyres (description order).
        if li < 4 {
            extras.travel[li] = zu - zl;
        } else if li < 8 {
            extras.tyre_force[li - 4] = -f;
        }
    }
    for (act, &f) in desc.actuators.iter().zip(corner) {
        apply(act.body, f, ang, &mut gen);
        gen[act.wheel] = gen[act.wheel] - f;
    }
    gen
}

/// Where a lane right-hand side hands its derivative entries, one vector per state entry,
/// each once and while still in a register: an array ([`lane_rhs`]) or an RK4 stage update
/// that consumes it at once (`lanes::rk4_stages`, no derivative array in between).
pub trait DerivativeSink<S: Simd> {
    /// Entry `i` (0..N_STATE) of dx/dt.
    fn put(&mut self, i: usize, d: V<S>);
}

/// The array form: entry i of dx/dt into element i.
impl<S: Simd> DerivativeSink<S> for [V<S>; N_STATE] {
    #[inline(always)]
    fn put(&mut self, i: usize, d: V<S>) {
        self[i] = d;
    }
}

/// dx/dt of every lane for states `x` (one vector per state entry) and the corner road
/// inputs; the lanes' `model::rhs`.
#[inline(always)]
pub fn lane_rhs<S: Simd>(
    desc: &ModelDescription,
    ctl: &LaneControl<S>,
    x: &[V<S>; N_STATE],
    road_z: &[V<S>; 4],
    road_zd: &[V<S>; 4],
    dx: &mut [V<S>; N_STATE],
) -> LaneExtras<S> {
    lane_rhs_into(desc, ctl, x, road_z, road_zd, dx)
}

/// [`lane_rhs`] with each entry of dx/dt handed to `sink` instead of stored: the same
/// values, bit for bit (`tests/physics/lanes_rk4_stages.rs`). Entries come accelerations
/// first (as they leave the quotients), then dû/dt, then the velocities (copies of x).
#[inline(always)]
pub fn lane_rhs_into<S: Simd, K: DerivativeSink<S>>(
    desc: &ModelDescription,
    ctl: &LaneControl<S>,
    x: &[V<S>; N_STATE],
    road_z: &[V<S>; 4],
    road_zd: &[V<S>; 4],
    sink: &mut K,
) -> LaneExtras<S> {
    let simd = x[0].simd;
    let zero = V::splat(simd, 0.0);
    let (q, rest) = x.split_at(N_DOF);
    let (v, u_hat) = rest.split_at(N_DOF);
    let (sin_t, cos_t) = sin_cos(q[DOF_PITCH]);
    let (sin_a, cos_a) = sin_cos(q[DOF_ROLL]);
    let ang = LaneAngles {
        sin_t,
        cos_t,
        sin_a,
        cos_a,
    };
    let (corner, du_hat) = control(desc, ctl, q, v, u_hat);
    let mut extras = LaneExtras {
        actuator: corner,
        travel: [zero; 4],
        tyre_force: [zero; 4],
    };
    // The derivatives handed over inside each branch: the straight walk's generalised forces
    // go to the sink from registers, not through an array both branches would share.
    if let Some(st) = &ctl.straight {
        let inp = WalkInput {
            q,
            v,
            sin_t,
            cos_t,
            sin_a,
            cos_a,
            road_z,
            road_zd,
        };
        let out = st.walk(&inp, &corner);
        extras.travel = out.travel;
        extras.tyre_force = out.tyre_force;
        put_derivatives(ctl, &out.gen, v, &du_hat, sink);
    } else {
        let gen = generic_walk(desc, q, v, &ang, road_z, road_zd, &corner, &mut extras);
        put_derivatives(ctl, &gen, v, &du_hat, sink);
    }
    extras
}

// `put_derivatives` names every degree of freedom.
const _: () = assert!(N_DOF == 19);

/// Hands dx/dt to `sink`: the accelerations gen / inertia, then dû/dt, then the velocities.
/// Written out entry by entry (a macro, not a loop): with every index a constant the
/// generalised forces and whatever the sink keeps stay in registers (a loop over them was
/// not unrolled, and its run-time indices kept them in stack arrays).
#[inline(always)]
fn put_derivatives<S: Simd, K: DerivativeSink<S>>(
    ctl: &LaneControl<S>,
    gen: &[V<S>; N_DOF],
    v: &[V<S>],
    du_hat: &[V<S>; 3],
    sink: &mut K,
) {
    // gen / inertia bit for bit without a vector division: `model::quotient`'s
    // FMA-corrected reciprocal quotient (Markstein), the FMAs exact by construction.
    macro_rules! entries {
        ($($i:literal)*) => {
            $( sink.put(
                N_DOF + $i,
                reciprocal_quotient(gen[$i], ctl.inertia[$i], ctl.inv_inertia[$i]),
            ); )*
            sink.put(2 * N_DOF, du_hat[0]);
            sink.put(2 * N_DOF + 1, du_hat[1]);
            sink.put(2 * N_DOF + 2, du_hat[2]);
            $( sink.put($i, v[$i]); )*
        };
    }
    entries!(0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18);
}
