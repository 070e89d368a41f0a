//! The links' contact laws (`model::contact::LinkLaw`) per lane: the scalar law's operations
//! in its order, selected lane by lane, so every lane equals `LinkLaw::apply` bit for bit
//! (`tests/physics/lanes_contact.rs`). A link without a law costs one predicted branch.

use pulp::Simd;

use super::simd::V;
use crate::model::plausibility::{dof_bounds, DofBound, MAX_TRAVEL_M};
use crate::model::{LinkLaw, ModelDescription, Stops, N_DOF};

/// One link's law with its numbers as vectors (every lane the same).
#[derive(Clone, Copy, Debug)]
pub enum LaneLaw<S: Simd> {
    /// The linear force, unchanged.
    Linear,
    /// f = preload where f > preload (a tyre that never pulls).
    Unilateral(V<S>),
    /// Bump stops: jounce and rebound clearances, k1, k3, c.
    Stops([V<S>; 5]),
}

impl<S: Simd> LaneLaw<S> {
    /// The lane form of `law`.
    #[inline(always)]
    pub fn new(simd: S, law: &LinkLaw) -> Self {
        match *law {
            LinkLaw::Linear => LaneLaw::Linear,
            LinkLaw::Unilateral { preload } => LaneLaw::Unilateral(V::splat(simd, preload)),
            LinkLaw::Stops(Stops {
                jounce,
                rebound,
                k1,
                k3,
                c,
            }) => LaneLaw::Stops([jounce, rebound, k1, k3, c].map(|v| V::splat(simd, v))),
        }
    }

    /// `LinkLaw::apply` lane by lane: the force after the law from the linear force `f`,
    /// the deflection `x` and its rate `xd`.
    #[inline(always)]
    pub fn apply(&self, f: V<S>, x: V<S>, xd: V<S>) -> V<S> {
        let simd = f.simd;
        match self {
            LaneLaw::Linear => f,
            LaneLaw::Unilateral(p) => f.select_where(simd.less_than_f64s(p.v, f.v), *p),
            LaneLaw::Stops([j, r, k1, k3, c]) => {
                // Jounce: x < −j; rebound: x > r (never both, j and r > 0).
                let neg_j = -*j;
                let in_j = simd.less_than_f64s(x.v, neg_j.v);
                let in_r = simd.less_than_f64s(r.v, x.v);
                if !super::simd::any_lane::<S>(simd.or_m64s(in_j, in_r)) {
                    return f;
                }
                let ej = -x - *j;
                let fj = -(*k1 * ej + *k3 * (ej * ej * ej)) + *c * xd;
                let er = x - *r;
                let fr = (*k1 * er + *k3 * (er * er * er)) + *c * xd;
                f.select_where(in_j, f + fj).select_where(in_r, f + fr)
            }
        }
    }
}

/// The bounds of plausibility (`model::plausibility`) as vectors: the lanes whose state
/// crosses one, by the scalar check's comparisons (`!(|x| <= limit)` on finite values).
pub struct LaneBounds<S: Simd> {
    bounds: [DofBound; N_DOF],
    limit: [V<S>; N_DOF],
    travel: V<S>,
}

impl<S: Simd> LaneBounds<S> {
    /// The bounds of `desc`.
    pub fn new(simd: S, desc: &ModelDescription) -> Self {
        let bounds = dof_bounds(desc);
        LaneBounds {
            limit: bounds.map(|b| V::splat(simd, b.limit)),
            bounds,
            travel: V::splat(simd, MAX_TRAVEL_M),
        }
    }

    /// The lanes whose positions `q` or travels cross a bound.
    #[inline(always)]
    pub fn crossed(&self, q: &[V<S>], travel: &[V<S>; 4]) -> S::m64s {
        let simd = self.travel.simd;
        let mut out = simd.less_than_f64s(self.travel.v, travel[0].abs().v);
        for t in &travel[1..] {
            out = simd.or_m64s(out, simd.less_than_f64s(self.travel.v, t.abs().v));
        }
        for (i, b) in self.bounds.iter().enumerate() {
            let x = match b.rests_on {
                Some(p) => q[i] - q[p],
                None => q[i],
            };
            out = simd.or_m64s(out, simd.less_than_f64s(self.limit[i].v, x.abs().v));
        }
        out
    }
}
