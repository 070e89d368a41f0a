//! WGSL expressions of the model's points (a degree of freedom, a point on the body, a road
//! contact) and the generalised-force terms a link's force adds to each degree of freedom.

use super::chains::Chains;
use super::emit::{lit, paren, ROAD_COMPONENTS};
use crate::model::description::{Point, DOF_BOUNCE, DOF_PITCH, DOF_ROLL};
use crate::model::N_DOF;

/// Position expression of a point.
pub(super) fn position(pt: Point, ch: &Chains) -> String {
    match pt {
        Point::Dof(i) => ch.absolute(i, 0),
        Point::Body { p, r } => {
            let mut terms = vec![format!("x[{DOF_BOUNCE}]")];
            if p != 0.0 {
                terms.push(format!("{} * st", lit(p)));
            }
            if r != 0.0 {
                terms.push(format!("{} * sa", lit(r)));
            }
            terms.join(" + ")
        }
        Point::Road { corner } => format!("z.{}", ROAD_COMPONENTS[corner]),
    }
}

/// Velocity expression of a point (`ctv` = cos θ·θ̇, `cav` = cos α·α̇).
pub(super) fn velocity(pt: Point, ch: &Chains) -> String {
    match pt {
        Point::Dof(i) => ch.absolute(i, N_DOF),
        Point::Body { p, r } => {
            let mut terms = vec![format!("x[{}]", N_DOF + DOF_BOUNCE)];
            if p != 0.0 {
                terms.push(format!("{} * ctv", lit(p)));
            }
            if r != 0.0 {
                terms.push(format!("{} * cav", lit(r)));
            }
            terms.join(" + ")
        }
        Point::Road { corner } => format!("zd.{}", ROAD_COMPONENTS[corner]),
    }
}

/// Generalised-force terms per degree of freedom: (coefficient, variable). For pitch and
/// roll the coefficient is the lever arm; the cos θ / cos α factor is applied once per sum.
pub(super) type Terms = Vec<Vec<(f64, String)>>;

/// Adds force `var` (with `sign`) acting at point `pt` to the generalised forces `gen`; a
/// road contact takes no force (the road is prescribed).
pub(super) fn apply_force(pt: Point, sign: f64, var: &str, gen: &mut Terms) {
    match pt {
        Point::Dof(i) => gen[i].push((sign, var.to_string())),
        Point::Body { p, r } => {
            gen[DOF_BOUNCE].push((sign, var.to_string()));
            if p != 0.0 {
                gen[DOF_PITCH].push((sign * p, var.to_string()));
            }
            if r != 0.0 {
                gen[DOF_ROLL].push((sign * r, var.to_string()));
            }
        }
        Point::Road { .. } => {}
    }
}

/// The sum of `terms` as one expression (unit coefficients written as the bare variable,
/// signs folded into the operators), "0.0f" when empty.
pub(super) fn sum_expr(terms: &[(f64, String)]) -> String {
    if terms.is_empty() {
        return "0.0f".into();
    }
    let mut s = String::new();
    for (k, (coef, var)) in terms.iter().enumerate() {
        let neg = *coef < 0.0;
        let mag = coef.abs();
        let term = if mag == 1.0 {
            var.clone()
        } else {
            format!("{} * {var}", lit(mag))
        };
        match (k, neg) {
            (0, false) => s.push_str(&term),
            (0, true) => s.push_str(&format!("-{}", paren(&term))),
            (_, false) => s.push_str(&format!(" + {term}")),
            (_, true) => s.push_str(&format!(" - {term}")),
        }
    }
    s
}
