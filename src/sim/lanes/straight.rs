//! The link walk of the lanes right-hand side in straight-line code. `ModelDescription::
//! from_config` fixes the model's topology (which points each link joins, which are body
//! points); only the numbers (k, c, lever arms) are data. [`TOPOLOGY`] is that topology as a
//! `const` table, and [`StraightLinks::new`] checks at run time that a description has it
//! (else `lanes::rhs` keeps its generic walk over `ModelDescription.links`, e.g. for a
//! modified description). Each link is then evaluated by a const-generic function whose
//! `match` on the table entry LLVM folds away: no branch per link end, the generalised forces
//! at constant indices (registers, not a stack array), the lever-arm products p·cos θ and
//! r·cos α formed once per body point and shared by its motion, its forces and the corner's
//! actuator. The scalar reference forms the same products (`model::rhs`: `p * cos_t * v` is
//! `(p * cos_t) * v`), so every operation and its order are the scalar's: bit for bit
//! (`tests/physics/lanes_kernels.rs`).

use pulp::Simd;

use super::contact::LaneLaw;
use super::simd::V;
use crate::model::description::{
    dof_wheel, ModelDescription, Point, DOF_BOUNCE, DOF_PELVIS, DOF_PITCH, DOF_ROLL, DOF_SEAT,
    N_DOF, SEGMENT_PARENT,
};
use crate::model::LinkLaw;

/// Where one end of a link sits, without the numbers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum End {
    /// A degree of freedom (index into q).
    Dof(usize),
    /// Body point number `b` (0..[`N_BODY`]): the four corners, then the seat.
    Body(usize),
    /// The road under a corner.
    Road(usize),
}

/// Links of the model (4 suspensions, 4 tyres, the seat, 11 segments, k159).
pub const N_LINKS: usize = 21;
/// Body points: the four suspension corners (also the actuators'), then the seat.
pub const N_BODY: usize = 5;
/// The seat's body point.
const BODY_SEAT: usize = 4;

/// (lower, upper) of every link, in `ModelDescription::from_config`'s order.
pub const TOPOLOGY: [(End, End); N_LINKS] = topology();

const fn topology() -> [(End, End); N_LINKS] {
    let mut t = [(End::Dof(0), End::Dof(0)); N_LINKS];
    let mut i = 0;
    while i < 4 {
        t[i] = (End::Dof(dof_wheel(i)), End::Body(i));
        t[4 + i] = (End::Road(i), End::Dof(dof_wheel(i)));
        i += 1;
    }
    t[8] = (End::Body(BODY_SEAT), End::Dof(DOF_SEAT));
    let mut j = 0;
    while j < SEGMENT_PARENT.len() {
        t[9 + j] = (End::Dof(SEGMENT_PARENT[j]), End::Dof(DOF_PELVIS + j));
        j += 1;
    }
    t[20] = (End::Dof(DOF_PELVIS + 2), End::Dof(DOF_PELVIS + 8));
    t
}

/// A description's numbers in the topology of [`TOPOLOGY`], as vectors (every lane the same).
/// On a cache-line boundary, so every vector is one line (`lanes::simd::CacheAligned`).
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub struct StraightLinks<S: Simd> {
    /// Stiffness of each link, N/m.
    k: [V<S>; N_LINKS],
    /// Damping of each link, N·s/m.
    c: [V<S>; N_LINKS],
    /// Longitudinal lever arm of each body point, m.
    p: [V<S>; N_BODY],
    /// Lateral lever arm of each body point, m.
    r: [V<S>; N_BODY],
    /// Each link's contact law (`model::contact`).
    law: [LaneLaw<S>; N_LINKS],
    /// Whether any link has a law: without, the walk is compiled without the laws' branches
    /// (the linear model's code as it was before them).
    any_law: bool,
}

/// One body point's motion and lever-arm products at the current state.
#[derive(Clone, Copy)]
struct BodyPoint<S: Simd> {
    z: V<S>,
    zd: V<S>,
    /// p·cos θ.
    pc: V<S>,
    /// r·cos α.
    rc: V<S>,
}

/// The lane state a link walk reads: positions, velocities, the body's sines and cosines,
/// the road inputs.
pub struct WalkInput<'a, S: Simd> {
    /// Positions q (N_DOF vectors), m or rad.
    pub q: &'a [V<S>],
    /// Velocities (N_DOF vectors), m/s or rad/s.
    pub v: &'a [V<S>],
    /// sin θ of the body's pitch.
    pub sin_t: V<S>,
    /// cos θ.
    pub cos_t: V<S>,
    /// sin α of the body's roll.
    pub sin_a: V<S>,
    /// cos α.
    pub cos_a: V<S>,
    /// Road height under each corner, m.
    pub road_z: &'a [V<S>; 4],
    /// Its time derivative, m/s.
    pub road_zd: &'a [V<S>; 4],
}

/// What a link walk gives: generalised forces of the links and actuators, suspension
/// travels and tyre forces.
pub struct WalkOutput<S: Simd> {
    /// Generalised force of every degree of freedom, N or N m.
    pub gen: [V<S>; N_DOF],
    /// Suspension travel per corner (body point minus wheel), m.
    pub travel: [V<S>; 4],
    /// Dynamic tyre force per corner (compression +), N.
    pub tyre_force: [V<S>; 4],
}

/// The table entry of `pt`, were it body point `body`.
fn end_of(pt: Point, body: usize) -> End {
    match pt {
        Point::Dof(i) => End::Dof(i),
        Point::Body { .. } => End::Body(body),
        Point::Road { corner } => End::Road(corner),
    }
}

/// Whether `desc` has [`TOPOLOGY`]'s topology, each actuator at its corner's wheel and at the
/// lever arms of its corner's suspension (bit for bit: the two share their products): the
/// descriptions [`StraightLinks::new`] takes.
pub fn has_topology(desc: &ModelDescription) -> bool {
    if desc.links.len() != N_LINKS {
        return false;
    }
    let mut arms = [(f64::NAN, f64::NAN); N_BODY];
    for (link, &(lo, up)) in desc.links.iter().zip(&TOPOLOGY) {
        for (pt, want) in [(link.lower, lo), (link.upper, up)] {
            let body = if let End::Body(b) = want { b } else { 0 };
            if end_of(pt, body) != want {
                return false;
            }
            if let Point::Body { p, r } = pt {
                arms[body] = (p, r);
            }
        }
    }
    desc.actuators.iter().enumerate().all(|(i, act)| {
        let same = |a: f64, b: f64| a.to_bits() == b.to_bits();
        matches!(act.body, Point::Body { p, r } if same(p, arms[i].0) && same(r, arms[i].1))
            && act.wheel == dof_wheel(i)
    })
}

impl<S: Simd> StraightLinks<S> {
    /// The description's numbers where its links and actuators have [`TOPOLOGY`]'s
    /// topology (and each actuator the lever arms of its corner's suspension, so the two
    /// share their products bit for bit); `None` otherwise.
    pub fn new(simd: S, desc: &ModelDescription) -> Option<Self> {
        // Laws beyond the suspensions and tyres go to the generic walk (the straight one
        // matches on the first eight links' laws only).
        let laws_beyond = desc.links[8..].iter().any(|l| l.law != LinkLaw::Linear);
        if !has_topology(desc) || laws_beyond {
            return None;
        }
        let zero = V::splat(simd, 0.0);
        let (mut p, mut r) = ([zero; N_BODY], [zero; N_BODY]);
        for (link, &(lo, up)) in desc.links.iter().zip(&TOPOLOGY) {
            for (pt, e) in [(link.lower, lo), (link.upper, up)] {
                if let (Point::Body { p: pb, r: rb }, End::Body(b)) = (pt, e) {
                    p[b] = V::splat(simd, pb);
                    r[b] = V::splat(simd, rb);
                }
            }
        }
        Some(StraightLinks {
            k: std::array::from_fn(|l| V::splat(simd, desc.links[l].k)),
            c: std::array::from_fn(|l| V::splat(simd, desc.links[l].c)),
            p,
            r,
            law: std::array::from_fn(|l| LaneLaw::new(simd, &desc.links[l].law)),
            any_law: desc.has_contact_laws(),
        })
    }

    /// The links' and the actuators' (`corner`) generalised forces, in `model::rhs`'s order.
    #[inline(always)]
    pub fn walk(&self, inp: &WalkInput<S>, corner: &[V<S>; 4]) -> WalkOutput<S> {
        if self.any_law {
            self.walk_with::<true>(inp, corner)
        } else {
            self.walk_with::<false>(inp, corner)
        }
    }

    /// [`StraightLinks::walk`], with the links' laws where `LAWS`.
    #[inline(always)]
    fn walk_with<const LAWS: bool>(&self, inp: &WalkInput<S>, corner: &[V<S>; 4]) -> WalkOutput<S> {
        let simd = inp.q[0].simd;
        let zero = V::splat(simd, 0.0);
        let (q, v) = (inp.q, inp.v);
        // Explicit loops, no closures (see `simd.rs`).
        let mut body = [BodyPoint {
            z: zero,
            zd: zero,
            pc: zero,
            rc: zero,
        }; N_BODY];
        for b in 0..N_BODY {
            let (p, r) = (self.p[b], self.r[b]);
            let pc = p * inp.cos_t;
            let rc = r * inp.cos_a;
            body[b] = BodyPoint {
                z: q[DOF_BOUNCE] + p * inp.sin_t + r * inp.sin_a,
                zd: v[DOF_BOUNCE] + pc * v[DOF_PITCH] + rc * v[DOF_ROLL],
                pc,
                rc,
            };
        }
        let mut out = WalkOutput {
            gen: [zero; N_DOF],
            travel: [zero; 4],
            tyre_force: [zero; 4],
        };
        macro_rules! links {
            ($($l:literal)*) => { $( self.link::<$l, LAWS>(inp, &body, &mut out); )* };
        }
        links!(0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20);
        // The actuators: +u on the corner's body point, −u on its wheel (`model::rhs`).
        for i in 0..4 {
            let f = corner[i];
            let g = &mut out.gen;
            g[DOF_BOUNCE] = g[DOF_BOUNCE] + f;
            g[DOF_PITCH] = g[DOF_PITCH] + body[i].pc * f;
            g[DOF_ROLL] = g[DOF_ROLL] + body[i].rc * f;
            g[dof_wheel(i)] = g[dof_wheel(i)] - f;
        }
        out
    }

    /// Link `L`: its force from the ends' motions, applied to upper (−f) then lower (+f).
    #[inline(always)]
    fn link<const L: usize, const LAWS: bool>(
        &self,
        inp: &WalkInput<S>,
        body: &[BodyPoint<S>; N_BODY],
        out: &mut WalkOutput<S>,
    ) {
        let (lo, up) = TOPOLOGY[L];
        let (zl, vl) = motion(lo, inp, body);
        let (zu, vu) = motion(up, inp, body);
        let (x, xd) = (zu - zl, vu - vl);
        let f = self.k[L] * x + self.c[L] * xd;
        // Only the suspensions (stops) and the tyres (unilateral) carry laws in this topology
        // (`ModelDescription::set_contact_laws`): the others are never matched on.
        let f = if LAWS && L < 8 {
            self.law[L].apply(f, x, xd)
        } else {
            f
        };
        apply(up, -f, body, &mut out.gen);
        apply(lo, f, body, &mut out.gen);
        if L < 4 {
            out.travel[L] = x;
        } else if L < 8 {
            out.tyre_force[L - 4] = -f;
        }
    }
}

#[inline(always)]
fn motion<S: Simd>(e: End, inp: &WalkInput<S>, body: &[BodyPoint<S>; N_BODY]) -> (V<S>, V<S>) {
    match e {
        End::Dof(i) => (inp.q[i], inp.v[i]),
        End::Body(b) => (body[b].z, body[b].zd),
        End::Road(c) => (inp.road_z[c], inp.road_zd[c]),
    }
}

#[inline(always)]
fn apply<S: Simd>(e: End, f: V<S>, body: &[BodyPoint<S>; N_BODY], gen: &mut [V<S>; N_DOF]) {
    match e {
        End::Dof(i) => gen[i] = gen[i] + f,
        End::Body(b) => {
            gen[DOF_BOUNCE] = gen[DOF_BOUNCE] + f;
            gen[DOF_PITCH] = gen[DOF_PITCH] + body[b].pc * f;
            gen[DOF_ROLL] = gen[DOF_ROLL] + body[b].rc * f;
        }
        End::Road(_) => {}
    }
}
