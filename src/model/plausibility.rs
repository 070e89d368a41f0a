//! Bounds of plausibility (`shared/spec/contact.md`): a state no road vehicle with a seated
//! driver can reach. A linearly unstable closed loop can run for minutes to "finite" values
//! (travel of kilometres, forces of giganewtons); every backend marks an instance that
//! crosses one of these bounds as diverged, naming the bound, the step and the time, and
//! keeps it out of every statistic, exactly as a non-finite one.
//!
//! The bounds, all from the static position:
//! - suspension travel (body point minus wheel) within ±[`MAX_TRAVEL_M`] = 1 m: a road car
//!   has about 0.2 m between its bump and rebound stops;
//! - body bounce, wheels and seat within ±[`MAX_EXCURSION_M`] = 1 m;
//! - body pitch and roll within ±[`MAX_ANGLE_RAD`] = 0.5 rad (29°: a car rolls over near
//!   0.6–0.8 rad and pitches far less);
//! - each occupant segment within ±[`MAX_SEGMENT_M`] = 0.5 m of the degree of freedom it
//!   rests on (the pelvis on the seat, each segment on its parent): no segment of a seated
//!   body moves half a metre against its neighbour.
//!
//! "Rests on" is the degree of freedom at the lower end of a segment's first link from
//! below, the relation the shaders also store their occupant coordinates in.

use super::description::{ModelDescription, Point, DOF_NAMES, DOF_PITCH, DOF_ROLL, N_DOF};
use super::rhs::{point_motion, BodyAngles};

/// Largest suspension travel, m.
pub const MAX_TRAVEL_M: f64 = 1.0;
/// Largest excursion of the body, a wheel or the seat, m.
pub const MAX_EXCURSION_M: f64 = 1.0;
/// Largest body pitch or roll, rad.
pub const MAX_ANGLE_RAD: f64 = 0.5;
/// Largest excursion of an occupant segment against what it rests on, m.
pub const MAX_SEGMENT_M: f64 = 0.5;

/// What each degree of freedom is bounded against.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DofBound {
    /// The degree of freedom it is measured against (None: its own static position).
    pub rests_on: Option<usize>,
    /// The bound on |q_i − q_rests_on| (m, or rad for pitch and roll).
    pub limit: f64,
}

/// The bound of every degree of freedom of `desc`.
pub fn dof_bounds(desc: &ModelDescription) -> [DofBound; N_DOF] {
    std::array::from_fn(|i| {
        if i == DOF_PITCH || i == DOF_ROLL {
            return DofBound {
                rests_on: None,
                limit: MAX_ANGLE_RAD,
            };
        }
        let rests_on = desc
            .links
            .iter()
            .find(|l| l.upper == Point::Dof(i))
            .and_then(|l| match l.lower {
                Point::Dof(p) => Some(p),
                _ => None,
            });
        DofBound {
            rests_on,
            limit: if rests_on.is_some() {
                MAX_SEGMENT_M
            } else {
                MAX_EXCURSION_M
            },
        }
    })
}

/// The first bound that positions `q` (absolute, from static) or the suspension travels
/// `travel` (m) cross, as a sentence; None when the state is plausible.
pub fn violation(desc: &ModelDescription, q: &[f64], travel: &[f64; 4]) -> Option<String> {
    let bounds = dof_bounds(desc);
    let rel: Vec<f64> = (0..N_DOF)
        .map(|i| match bounds[i].rests_on {
            Some(p) => q[i] - q[p],
            None => q[i],
        })
        .collect();
    violation_relative(desc, &rel, travel)
}

/// [`violation`] of positions given relative to what each degree of freedom rests on
/// (`rel[i]` = q_i − q_rests_on, absolute where it rests on nothing: the coordinates the
/// shaders keep their state in).
pub fn violation_relative(
    desc: &ModelDescription,
    rel: &[f64],
    travel: &[f64; 4],
) -> Option<String> {
    for (c, &t) in travel.iter().enumerate() {
        if !(t.abs() <= MAX_TRAVEL_M) {
            return Some(format!(
                "implausible state: suspension travel at corner {} is {t:.4} m, beyond the \
                 bound of plausibility ±{MAX_TRAVEL_M} m",
                c + 1
            ));
        }
    }
    for (i, b) in dof_bounds(desc).iter().enumerate() {
        if rel[i].abs() <= b.limit {
            continue;
        }
        let against = b
            .rests_on
            .map_or(String::new(), |p| format!(" against {}", DOF_NAMES[p]));
        let unit = if b.limit == MAX_ANGLE_RAD { "rad" } else { "m" };
        return Some(format!(
            "implausible state: {}{against} is {:.4} {unit}, beyond the bound of \
             plausibility ±{} {unit}",
            DOF_NAMES[i], rel[i], b.limit
        ));
    }
    None
}

/// The suspension travels (m) of positions whose body and wheel entries are absolute (as
/// in [`violation_relative`]'s coordinates: neither rests on another degree of freedom).
pub fn travels(desc: &ModelDescription, rel: &[f64]) -> [f64; 4] {
    let v = [0.0; N_DOF];
    let ang = BodyAngles::new(rel);
    let (z, zd) = ([0.0; 4], [0.0; 4]);
    std::array::from_fn(|c| {
        let l = &desc.links[c];
        let (zu, _) = point_motion(l.upper, rel, &v, &ang, &z, &zd);
        let (zl, _) = point_motion(l.lower, rel, &v, &ang, &z, &zd);
        zu - zl
    })
}
