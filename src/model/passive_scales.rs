//! Per-instance factors on the passive suspension and the seat (`[sweep.params]`
//! `k_susp_scale`, `b_susp_scale`, `k_seat_scale`, `b_seat_scale`): dimensionless
//! multipliers of the `[model]` values, 1 = the file's own model. The description marks
//! which links each factor scales ([`LinkScale`]), and every path applies them from there:
//! the CPU through `ModelDescription::scaled`, the shaders through the generated
//! right-hand side (`gpu/codegen/rhs.rs` multiplies those links' k and c literals by the
//! instance's factors).

use serde::{Deserialize, Serialize};

/// Which instance factors scale a link's stiffness and damping.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LinkScale {
    /// Not scaled (tyres, occupant).
    #[default]
    None,
    /// A corner's suspension: `k_susp_scale`, `b_susp_scale`.
    Suspension,
    /// The seat cushion: `k_seat_scale`, `b_seat_scale`.
    Seat,
}

/// The four factors of one instance (each 1 by default: the file's own model).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PassiveScales {
    /// Factor on `model.k_susp` of all four corners (-).
    pub k_susp: f64,
    /// Factor on `model.b_susp` of all four corners (-).
    pub b_susp: f64,
    /// Factor on `model.k_seat` (-).
    pub k_seat: f64,
    /// Factor on `model.b_seat` (-).
    pub b_seat: f64,
}

impl Default for PassiveScales {
    fn default() -> Self {
        PassiveScales::UNIT
    }
}

impl PassiveScales {
    /// Every factor 1: the file's own model.
    pub const UNIT: PassiveScales = PassiveScales {
        k_susp: 1.0,
        b_susp: 1.0,
        k_seat: 1.0,
        b_seat: 1.0,
    };

    /// The `[sweep.params]` names of the factors, in [`Self::values`] order.
    pub const NAMES: [&'static str; 4] = [
        "k_susp_scale",
        "b_susp_scale",
        "k_seat_scale",
        "b_seat_scale",
    ];

    /// The factors in [`Self::NAMES`] order.
    pub fn values(&self) -> [f64; 4] {
        [self.k_susp, self.b_susp, self.k_seat, self.b_seat]
    }

    /// The factor named `name` (one of [`Self::NAMES`]), if it is one.
    pub fn get(&self, name: &str) -> Option<f64> {
        Self::NAMES
            .iter()
            .position(|n| *n == name)
            .map(|i| self.values()[i])
    }

    /// Sets the factor named `name`; false if `name` is not one.
    pub fn set(&mut self, name: &str, x: f64) -> bool {
        match name {
            "k_susp_scale" => self.k_susp = x,
            "b_susp_scale" => self.b_susp = x,
            "k_seat_scale" => self.k_seat = x,
            "b_seat_scale" => self.b_seat = x,
            _ => return false,
        }
        true
    }

    /// Whether every factor is exactly 1.
    pub fn is_unit(&self) -> bool {
        *self == Self::UNIT
    }

    /// The factors' bits: a key that groups instances of one description.
    pub fn key(&self) -> [u64; 4] {
        self.values().map(f64::to_bits)
    }

    /// (stiffness factor, damping factor) of a link marked `s`.
    pub fn of(&self, s: LinkScale) -> (f64, f64) {
        match s {
            LinkScale::None => (1.0, 1.0),
            LinkScale::Suspension => (self.k_susp, self.b_susp),
            LinkScale::Seat => (self.k_seat, self.b_seat),
        }
    }
}
