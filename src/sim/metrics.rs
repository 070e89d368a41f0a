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

/// Nominal labels of the 1/3-octave bands reported per channel (1 to 80 Hz).
pub const BAND_LABELS: [&str; 20] = [
    "1", "1.25", "1.6", "2", "2.5", "3.15", "4", "5", "6.3", "8", "10", "12.5", "16", "20", "25",
    "31.5", "40", "50", "63", "80",
];

/// Per-channel scalar metrics, in column order (before the bands).
pub const CHANNEL_SCALARS: [&str; 9] = [
    "rms",           // unweighted rms, m/s²
    "a_w",           // Wk-weighted rms, m/s²
    "vdv",           // vibration dose value (Wk), m/s^1.75
    "mtvv",          // maximum transient vibration value (τ = 1 s running rms, Wk), m/s²
    "msdv",          // motion sickness dose value (Wf), m/s^1.5
    "peak",          // peak |a_w|, m/s²
    "crest_factor",  // peak / a_w
    "fdp_hours",     // allowed exposure, h, by the fatigue-decreased-proficiency boundary
    "fdp_ratio_24h", // max over bands of band rms / 24 h FDP boundary (≥ 1: 24 h not allowed)
];

/// Seat-only assessment columns.
pub const SEAT_ASSESSMENTS: [&str; 3] = [
    "seat.health_zone",   // 0 below, 1 inside, 2 above the ISO 2631-1 caution zone
    "seat.comfort_index", // 0 not uncomfortable … 5 extremely uncomfortable
    "seat.motion_sickness_pct", // K_m · MSDV_z, % who may vomit
];

/// Every metric column of an instance, in the order backends return them:
/// per channel `{channel}.{scalar}` then `{channel}.band_{label}`; the seat assessments;
/// per corner `{quantity}_{corner}.rms` and `.peak`.
pub fn metric_names() -> Vec<String> {
    let mut names = Vec::new();
    for (ch, _) in CHANNELS {
        for s in CHANNEL_SCALARS {
            names.push(format!("{ch}.{s}"));
        }
        for b in BAND_LABELS {
            names.push(format!("{ch}.band_{b}"));
        }
    }
    names.extend(SEAT_ASSESSMENTS.iter().map(|s| s.to_string()));
    for q in CORNER_QUANTITIES {
        for c in 1..=4 {
            names.push(format!("{q}_{c}.rms"));
            names.push(format!("{q}_{c}.peak"));
        }
    }
    names
}
