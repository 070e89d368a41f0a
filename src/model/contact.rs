//! Where the linear model stops being true (`shared/spec/contact.md`): a tyre that pushes
//! and never pulls, and bump stops at the ends of the suspension's travel. Both are laws a
//! [`Link`](super::description::Link) may carry on top of its linear spring–damper force;
//! every backend applies them after the linear force of the link (the scalar reference
//! here, the lanes in `sim::lanes`, the generated WGSL in `gpu::codegen::rhs`).
//!
//! Sign convention (as `model::rhs`): a link's force f = k·(z_upper − z_lower) + c·(ż_upper −
//! ż_lower) acts on its upper end with −f and on its lower end with +f; f < 0 is compression.

pub use crate::config::contact_schema::{BumpStopsConfig, TyreContact};

/// One link's bump stops (the numbers of [`BumpStopsConfig`] for its corner).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stops {
    /// Jounce clearance, m (> 0): engaged while z_upper − z_lower < −jounce.
    pub jounce: f64,
    /// Rebound clearance, m (> 0): engaged while z_upper − z_lower > rebound.
    pub rebound: f64,
    /// Linear rate, N/m.
    pub k1: f64,
    /// Cubic rate, N/m³.
    pub k3: f64,
    /// Damping while engaged, N·s/m.
    pub c: f64,
}

/// What a link does beyond its linear spring–damper force.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum LinkLaw {
    /// Nothing: the linear force.
    #[default]
    Linear,
    /// A tyre that never pulls: f = min(f_lin, preload), `preload` the link's static
    /// compression force F_s (N, > 0), so the total load F_s − f stays ≥ 0.
    Unilateral {
        /// Static load the link carries at rest, N.
        preload: f64,
    },
    /// Bump stops at both ends of the link's travel.
    Stops(Stops),
}

impl Stops {
    /// The stop force added to the link's f at deflection x = z_upper − z_lower (m) and its
    /// rate xd (m/s), or None where neither stop is engaged (then f is left as it is, bit
    /// for bit). Jounce pushes the ends apart (f < 0), rebound pulls them together.
    #[inline]
    pub fn force(&self, x: f64, xd: f64) -> Option<f64> {
        if x < -self.jounce {
            let e = -x - self.jounce;
            Some(-(self.k1 * e + self.k3 * (e * e * e)) + self.c * xd)
        } else if x > self.rebound {
            let e = x - self.rebound;
            Some((self.k1 * e + self.k3 * (e * e * e)) + self.c * xd)
        } else {
            None
        }
    }

    /// The elastic stop force (N) at penetration e ≥ 0 beyond a clearance.
    pub fn elastic(&self, e: f64) -> f64 {
        if e > 0.0 {
            self.k1 * e + self.k3 * (e * e * e)
        } else {
            0.0
        }
    }
}

impl LinkLaw {
    /// The link's force after its law, from the linear force `f` (N), the deflection x (m)
    /// and its rate xd (m/s).
    #[inline]
    pub fn apply(&self, f: f64, x: f64, xd: f64) -> f64 {
        match self {
            LinkLaw::Linear => f,
            // Not `f64::min`, which would turn a NaN force into the preload and hide it; every
            // backend writes the same select.
            LinkLaw::Unilateral { preload } => {
                if f > *preload {
                    *preload
                } else {
                    f
                }
            }
            LinkLaw::Stops(s) => match s.force(x, xd) {
                Some(fs) => f + fs,
                None => f,
            },
        }
    }
}
