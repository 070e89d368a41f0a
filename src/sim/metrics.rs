//! Which signals an instance is judged by, and the streaming accumulators of the
//! non-ISO quantities (suspension travel, tyre force, actuator force).

use crate::model::description::{DOF_BOUNCE, DOF_PELVIS, DOF_SEAT};

/// The acceleration channels evaluated per instance: (name, degree of freedom).
/// The seat (the occupant's support) is where ISO 2631-1 health and comfort apply; the 11
/// segments are judged band by band against the fatigue-decreased-proficiency boundary
/// (the paper's Fig. 4); the body bounce is reported for reference.
pub const CHANNELS: [(&str, usize); 13] = [
    ("body_bounce", DOF_BOUNCE),
    ("seat", DOF_SEAT),
    ("pelvis", DOF_PELVIS),
    ("lumbar_spine", DOF_PELVIS + 1),
    ("thoracic_spine", DOF_PELVIS + 2),
    ("neck", DOF_PELVIS + 3),
    ("head", DOF_PELVIS + 4),
    ("abdomen", DOF_PELVIS + 5),
    ("diaphragm", DOF_PELVIS + 6),
    ("thorax", DOF_PELVIS + 7),
    ("torso", DOF_PELVIS + 8),
    ("upper_arm", DOF_PELVIS + 9),
    ("lower_arm", DOF_PELVIS + 10),
];

/// Names of the per-corner quantities, in [`CornerAccumulators`] order.
pub const CORNER_QUANTITIES: [&str; 3] = ["travel", "tyre_force", "actuator_force"];

/// Sum of squares and peak |value| of the per-corner quantities over the metrics window:
/// `sum_sq[q][corner]`, `peak[q][corner]`, q in [`CORNER_QUANTITIES`] order.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CornerAccumulators {
    /// Σ value² over the window.
    pub sum_sq: [[f64; 4]; 3],
    /// max |value| over the window.
    pub peak: [[f64; 4]; 3],
    /// Number of samples accumulated.
    pub count: u64,
}

impl CornerAccumulators {
    /// Adds one sample of (travel m, tyre force N, actuator force N) per corner.
    #[inline]
    pub fn push(&mut self, values: [&[f64; 4]; 3]) {
        for (q, v) in values.iter().enumerate() {
            for c in 0..4 {
                self.sum_sq[q][c] += v[c] * v[c];
                self.peak[q][c] = self.peak[q][c].max(v[c].abs());
            }
        }
        self.count += 1;
    }

    /// rms of quantity q at corner c.
    pub fn rms(&self, q: usize, c: usize) -> f64 {
        if self.count == 0 {
            0.0
        } else {
            (self.sum_sq[q][c] / self.count as f64).sqrt()
        }
    }
}
