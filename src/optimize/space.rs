//! The design space: each variable's range and scale, the optimiser's unit cube, and how a
//! point of it sets a controller and the passive factors of the car.

use crate::config::optimize::{OptimizeConfig, Scale, Variable};
use crate::model::{ControlParams, PassiveScales};

/// What a design sets: the controller and the factors on the passive suspension and seat.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Design {
    /// The controller.
    pub control: ControlParams,
    /// The factors on `[model]` k_susp, b_susp, k_seat, b_seat (1: the file's).
    pub passive: PassiveScales,
}

impl Design {
    /// The passive car with factors `passive` (no controller).
    pub fn passive_car(passive: PassiveScales) -> Design {
        Design {
            control: ControlParams::passive(),
            passive,
        }
    }
}

/// The design variables in the table's (alphabetical) order.
#[derive(Clone, Debug, PartialEq)]
pub struct Space {
    /// Parameter names (`gamma`, `tau`, …).
    pub names: Vec<String>,
    /// Their ranges and scales.
    pub vars: Vec<Variable>,
}

/// Folds any real number into [0, 1] by mirroring at the bounds (CMA-ES samples the whole
/// line; a mirrored point keeps the distribution's shape near a bound, unlike clamping).
pub fn mirror(x: f64) -> f64 {
    let m = x.rem_euclid(2.0);
    if m > 1.0 {
        2.0 - m
    } else {
        m
    }
}

impl Space {
    /// The space of an `[optimize]` table.
    pub fn new(opt: &OptimizeConfig) -> Space {
        Space {
            names: opt.variables.keys().cloned().collect(),
            vars: opt.variables.values().cloned().collect(),
        }
    }

    /// Number of variables.
    pub fn dim(&self) -> usize {
        self.names.len()
    }

    /// The value of variable j at unit coordinate u ∈ [0, 1].
    pub fn value(&self, j: usize, u: f64) -> f64 {
        let v = &self.vars[j];
        let u = u.clamp(0.0, 1.0);
        match v.scale {
            Scale::Linear => v.lo + u * (v.hi - v.lo),
            Scale::Log => (v.lo.ln() + u * (v.hi.ln() - v.lo.ln())).exp(),
        }
    }

    /// The unit coordinate of value x of variable j (clamped into the range).
    pub fn unit(&self, j: usize, x: f64) -> f64 {
        let v = &self.vars[j];
        let x = x.clamp(v.lo, v.hi);
        match v.scale {
            Scale::Linear => (x - v.lo) / (v.hi - v.lo),
            Scale::Log => (x.ln() - v.lo.ln()) / (v.hi.ln() - v.lo.ln()),
        }
    }

    /// The values of an optimiser point (any reals: mirrored into the unit cube first).
    pub fn values(&self, x: &[f64]) -> Vec<f64> {
        x.iter()
            .enumerate()
            .map(|(j, &xj)| self.value(j, mirror(xj)))
            .collect()
    }

    /// The starting values: each variable's `start`, else the base design's own value
    /// (clamped into the range).
    pub fn start_values(&self, base: &Design) -> Vec<f64> {
        self.names
            .iter()
            .zip(&self.vars)
            .map(|(n, v)| {
                v.start
                    .unwrap_or_else(|| current(base, n))
                    .clamp(v.lo, v.hi)
            })
            .collect()
    }

    /// `base` with the values set.
    pub fn design(&self, base: &Design, values: &[f64]) -> Design {
        let mut d = *base;
        for (n, &x) in self.names.iter().zip(values) {
            set(&mut d, n, x);
        }
        d
    }
}

/// The design's value of parameter `name` (the first corner's for a controller family).
pub fn current(d: &Design, name: &str) -> f64 {
    let c = &d.control;
    if let Some(x) = d.passive.get(name) {
        return x;
    }
    match name {
        "tau" => c.tau,
        "force_limit" => c.force_limit,
        n => {
            let i = index_of(n).unwrap_or(0);
            if n.starts_with("gamma") {
                c.gamma[i]
            } else {
                c.alpha[i]
            }
        }
    }
}

fn index_of(name: &str) -> Option<usize> {
    name.strip_suffix(']')
        .and_then(|s| s.rsplit('[').next())
        .and_then(|i| i.parse().ok())
}

/// Sets parameter `name` of `d` to x (`gamma` all three corners' sliding gains, `gamma[i]`
/// one; a `*_scale` name its passive factor).
pub fn set(d: &mut Design, name: &str, x: f64) {
    if d.passive.set(name, x) {
        return;
    }
    let c = &mut d.control;
    match name {
        "tau" => c.tau = x,
        "force_limit" => c.force_limit = x,
        "gamma" => c.gamma = [x; 3],
        "alpha" => c.alpha = [x; 3],
        n => {
            if let Some(i) = index_of(n) {
                if n.starts_with("gamma") {
                    c.gamma[i] = x;
                } else {
                    c.alpha[i] = x;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mirror_folds_into_the_unit_interval() {
        for (x, m) in [
            (0.3, 0.3),
            (1.2, 0.8),
            (-0.25, 0.25),
            (2.1, 0.1),
            (-1.5, 0.5),
        ] {
            assert!((mirror(x) - m).abs() < 1e-12, "{x}");
        }
    }

    #[test]
    fn log_scale_round_trips() {
        let s = Space {
            names: vec!["gamma".into()],
            vars: vec![Variable {
                lo: 10.0,
                hi: 1000.0,
                scale: Scale::Log,
                start: None,
            }],
        };
        assert!((s.value(0, 0.5) - 100.0).abs() < 1e-9);
        assert!((s.unit(0, 100.0) - 0.5).abs() < 1e-12);
        let mut c = Design::passive_car(PassiveScales::UNIT);
        set(&mut c, "gamma[1]", 7.0);
        assert_eq!(c.control.gamma[1], 7.0);
        assert_eq!(current(&c, "gamma[1]"), 7.0);
        set(&mut c, "b_susp_scale", 1.5);
        assert_eq!(c.passive.b_susp, 1.5);
        assert_eq!(c.control.alpha, ControlParams::passive().alpha);
        assert_eq!(current(&c, "b_susp_scale"), 1.5);
    }
}
