//! The static equilibrium under gravity and the preload every link carries there
//! (`shared/spec/contact.md`): the model's states are deviations from it, so gravity and the
//! preloads cancel in the equations of motion, but a tyre can only lose as much load as it
//! carries at rest. Four tyres under one rigid body make the split statically
//! indeterminate, so it comes from the stiffness matrix of the same description
//! (K·q_s = −M·g·e), not from lever arms.

use nalgebra::{DMatrix, DVector};

use super::contact::{LinkLaw, TyreContact};
use super::controller::ControlParams;
use super::description::{ModelDescription, Point, DOF_PITCH, DOF_ROLL, N_DOF};
use super::linearise::linearise;
use super::passive_scales::{LinkScale, PassiveScales};
use super::rhs::{point_motion, BodyAngles};
use crate::config::ModelConfig;
use crate::error::{Error, Result};

/// Standard gravity, m/s² (ISO 80000-3).
pub const GRAVITY: f64 = 9.806_65;

/// The static solution of a description.
#[derive(Clone, Debug, PartialEq)]
pub struct StaticLoads {
    /// Static deflection of every degree of freedom under gravity, m (rad for pitch, roll).
    pub q: [f64; N_DOF],
    /// Static compression force of every link, N (compression +), description order.
    pub link_force: Vec<f64>,
    /// Static wheel load of each corner's tyre, N (the tyre links' compression forces).
    pub tyre: [f64; 4],
    /// Total weight g·Σm of the translational degrees of freedom, N.
    pub weight: f64,
}

/// Whether degree of freedom `i` moves vertically (gravity acts on it); pitch and roll
/// turn about the body's centre of mass, where its weight acts.
fn translational(i: usize) -> bool {
    i != DOF_PITCH && i != DOF_ROLL
}

/// Solves K·q_s = −M·g·e for the description's linear links (any contact laws ignored:
/// at rest no tyre lifts and no stop is engaged) and reads each link's static force.
pub fn static_loads(desc: &ModelDescription) -> Result<StaticLoads> {
    let linear = desc.without_contact_laws();
    let lin = linearise(&linear, &ControlParams::passive());
    // Accelerations = A_qv·q, so K = −M·A_qv (the rows of the accelerations, the columns
    // of the positions).
    let k = DMatrix::from_fn(N_DOF, N_DOF, |i, j| {
        -linear.inertia[i] * lin.a[(N_DOF + i, j)]
    });
    let gravity = DVector::from_fn(N_DOF, |i, _| {
        if translational(i) {
            -linear.inertia[i] * GRAVITY
        } else {
            0.0
        }
    });
    let qs = k
        .lu()
        .solve(&gravity)
        .ok_or_else(|| Error::InvalidParameter {
            key: "model".into(),
            message: "the stiffness matrix is singular, so the car has no static equilibrium \
                      (a degree of freedom held by no spring)"
                .into(),
        })?;
    let q: [f64; N_DOF] = std::array::from_fn(|i| qs[i]);
    let link_force = link_forces(&linear, &q);
    let tyre = std::array::from_fn(|c| {
        linear
            .link_index(&format!("tyre_{}", c + 1))
            .map_or(f64::NAN, |li| link_force[li])
    });
    let weight = (0..N_DOF)
        .filter(|&i| translational(i))
        .map(|i| linear.inertia[i] * GRAVITY)
        .sum();
    Ok(StaticLoads {
        q,
        link_force,
        tyre,
        weight,
    })
}

/// Each link's compression force −k·(z_upper − z_lower) at the static positions `q`.
fn link_forces(desc: &ModelDescription, q: &[f64; N_DOF]) -> Vec<f64> {
    let v = [0.0; N_DOF];
    let ang = BodyAngles::new(q);
    let (z, zd) = ([0.0; 4], [0.0; 4]);
    desc.links
        .iter()
        .map(|l| {
            let (zu, _) = point_motion(l.upper, q, &v, &ang, &z, &zd);
            let (zl, _) = point_motion(l.lower, q, &v, &ang, &z, &zd);
            -l.k * (zu - zl)
        })
        .collect()
}

/// The lever-arm estimate of the corner loads (contact.md's check): the body's weight split
/// by a/b and c/d, plus each wheel's own weight; the seat and occupant are left out.
pub fn lever_arm_loads(desc: &ModelDescription) -> [f64; 4] {
    let (a, b) = (desc.arms[0].0, -desc.arms[2].0);
    let (c, d) = (-desc.arms[0].1, desc.arms[1].1);
    let body = desc.inertia[0] * GRAVITY;
    let (front, rear) = (body * b / (a + b), body * a / (a + b));
    let side = |axle: f64| [axle * d / (c + d), axle * c / (c + d)];
    let [f1, f2] = side(front);
    let [f3, f4] = side(rear);
    let wheel = |i: usize| {
        let Point::Dof(dof) = desc.links[4 + i].upper else {
            return 0.0;
        };
        desc.inertia[dof] * GRAVITY
    };
    [f1 + wheel(0), f2 + wheel(1), f3 + wheel(2), f4 + wheel(3)]
}

/// The constructors whose links carry the contact laws: here, beside the static solve the
/// tyres' preloads come from (`description.rs` builds the linear links and imports nothing
/// that evaluates them).
impl ModelDescription {
    /// Builds the model of `shared/spec/model.md` from validated parameters, with the
    /// contact laws of `[model] tyre_contact` and `[model.bump_stops]`.
    pub fn from_config(m: &ModelConfig) -> Self {
        let mut d = ModelDescription::from_config_linear(m);
        d.set_contact_laws();
        d
    }

    /// The description with the scaled links' k and c multiplied by the factors (k · s
    /// in f64, as a config whose `[model]` value were k · s would give: `k_susp_scale = 2`
    /// equals `k_susp` doubled bit for bit), and its tyres' preloads solved again (the
    /// static split of the wheel loads depends on the suspensions' rates).
    pub fn scaled(&self, s: &PassiveScales) -> ModelDescription {
        let mut d = self.clone();
        if s.is_unit() {
            return d;
        }
        for l in &mut d.links {
            let (fk, fc) = s.of(l.scale);
            if l.scale != LinkScale::None {
                l.k *= fk;
                l.c *= fc;
            }
        }
        d.set_contact_laws();
        d
    }

    /// Sets the links' laws from `contact`: the tyres' preloads from the static solve of
    /// this description, the suspensions' stops. A car with no static equilibrium keeps
    /// its tyres linear (`modes`' sanity report says why).
    fn set_contact_laws(&mut self) {
        let preload = match self.contact.tyres {
            TyreContact::Unilateral => static_loads(self).ok().map(|s| s.tyre),
            TyreContact::Linear => None,
        };
        for i in 0..4 {
            self.links[i].law = match &self.contact.stops {
                Some(stops) => LinkLaw::Stops(stops[i]),
                None => LinkLaw::Linear,
            };
            self.links[4 + i].law = match preload {
                Some(p) => LinkLaw::Unilateral { preload: p[i] },
                None => LinkLaw::Linear,
            };
        }
    }
}
