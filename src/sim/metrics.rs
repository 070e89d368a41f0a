//! Which signals an instance is judged by, and the streaming accumulators of the
//! non-ISO quantities (suspension travel, tyre force, actuator force).

use super::regime::{regime_column_names, RegimeAccumulators};
use crate::model::description::{
    ModelDescription, DOF_BOUNCE, DOF_PELVIS, DOF_PITCH, DOF_ROLL, DOF_SEAT,
};

/// Where a channel's acceleration is taken.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ChannelAt {
    /// The vertical acceleration of one degree of freedom (seat, segment, body bounce).
    Dof(usize),
    /// The vehicle body at the seat's mounting point (the model's `seat_arm` lever arms):
    /// the "floor beneath the seat" of ISO 10326-1, the denominator of the SEAT value.
    SeatMount,
}

/// One acceleration channel evaluated per instance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Channel {
    /// Column prefix, e.g. `seat`, `floor`.
    pub name: &'static str,
    /// Where it is measured.
    pub at: ChannelAt,
}

const fn dof(name: &'static str, d: usize) -> Channel {
    Channel {
        name,
        at: ChannelAt::Dof(d),
    }
}

/// The acceleration channels evaluated per instance.
/// The seat (the occupant's support) is where ISO 2631-1 health and comfort apply; the
/// floor beneath it (the body at the seat mounting point) is the SEAT value's reference;
/// the 11 segments are judged band by band against the fatigue-decreased-proficiency
/// boundary (the paper's Fig. 4); the body bounce is reported for reference.
/// Order: body, floor, seat, then the segments (`segment_channels` relies on it).
pub const CHANNELS: [Channel; 14] = [
    dof("body_bounce", DOF_BOUNCE),
    Channel {
        name: "floor",
        at: ChannelAt::SeatMount,
    },
    dof("seat", DOF_SEAT),
    dof("pelvis", DOF_PELVIS),
    dof("lumbar_spine", DOF_PELVIS + 1),
    dof("thoracic_spine", DOF_PELVIS + 2),
    dof("neck", DOF_PELVIS + 3),
    dof("head", DOF_PELVIS + 4),
    dof("abdomen", DOF_PELVIS + 5),
    dof("diaphragm", DOF_PELVIS + 6),
    dof("thorax", DOF_PELVIS + 7),
    dof("torso", DOF_PELVIS + 8),
    dof("upper_arm", DOF_PELVIS + 9),
    dof("lower_arm", DOF_PELVIS + 10),
];

/// Index of the floor (seat mount) in [`CHANNELS`].
pub const FLOOR_CHANNEL: usize = 1;
/// Index of the seat in [`CHANNELS`].
pub const SEAT_CHANNEL: usize = 2;

impl Channel {
    /// The channel's acceleration as a linear combination Σ w·q̈_dof of the degrees of
    /// freedom's accelerations: (dof, weight) pairs, weights in m/m (m per rad for pitch
    /// and roll).
    ///
    /// The seat mount at lever arms (p, r) moves z = y5 + p sin θ + r sin α (model.md), so
    /// z̈ = ÿ5 + p (cos θ θ̈ − sin θ θ̇²) + r (cos α α̈ − sin α α̇²). The channel keeps the
    /// linear part ÿ5 + p θ̈ + r α̈: at the body's angles on a road (|θ|, |α| ≲ 1e-2 rad,
    /// rates ≲ 0.1 rad/s) the dropped terms are below 1e-4 of the signal, far under the
    /// f32 path's own agreement tolerance, and the linear form is what both backends can
    /// evaluate from the same accelerations.
    pub fn terms(&self, desc: &ModelDescription) -> Vec<(usize, f64)> {
        match self.at {
            ChannelAt::Dof(d) => vec![(d, 1.0)],
            ChannelAt::SeatMount => {
                let (p, r) = desc.seat_arm;
                vec![(DOF_BOUNCE, 1.0), (DOF_PITCH, p), (DOF_ROLL, r)]
            }
        }
    }

    /// The channel's acceleration from the DOF accelerations `acc` (q̈ in q order).
    #[inline]
    pub fn accel(&self, desc: &ModelDescription, acc: &[f64]) -> f64 {
        match self.at {
            ChannelAt::Dof(d) => acc[d],
            ChannelAt::SeatMount => {
                let (p, r) = desc.seat_arm;
                acc[DOF_BOUNCE] + p * acc[DOF_PITCH] + r * acc[DOF_ROLL]
            }
        }
    }
}

/// The 11 occupant segments' channel names (the channels on segment DOFs).
pub fn segment_channels() -> Vec<&'static str> {
    CHANNELS
        .iter()
        .filter(|c| matches!(c.at, ChannelAt::Dof(d) if d >= DOF_PELVIS))
        .map(|c| c.name)
        .collect()
}

/// Names of the per-corner quantities, in [`CornerAccumulators`] order.
pub const CORNER_QUANTITIES: [&str; 3] = ["travel", "tyre_force", "actuator_force"];

/// Sum of squares and peak |value| of the per-corner quantities over the metrics window:
/// `sum_sq[q][corner]`, `peak[q][corner]`, q in [`CORNER_QUANTITIES`] order.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CornerAccumulators {
    /// Σ value² over the window.
    pub sum_sq: [[f64; 4]; 3],
    /// max |value| over the window.
    pub peak: [[f64; 4]; 3],
    /// Number of samples accumulated.
    pub count: u64,
    /// Lift-offs and stop contact (`sim::regime`).
    pub regime: RegimeAccumulators,
}

impl CornerAccumulators {
    /// Empty accumulators for a car with these regime references.
    pub fn new(regime: RegimeAccumulators) -> Self {
        CornerAccumulators {
            sum_sq: [[0.0; 4]; 3],
            peak: [[0.0; 4]; 3],
            count: 0,
            regime,
        }
    }

    /// Adds one sample of (travel m, tyre force N, actuator force N) per corner.
    #[inline]
    pub fn push(&mut self, values: [&[f64; 4]; 3]) {
        for (q, v) in values.iter().enumerate() {
            for c in 0..4 {
                self.sum_sq[q][c] += v[c] * v[c];
                self.peak[q][c] = self.peak[q][c].max(v[c].abs());
            }
        }
        self.regime.push(values[1], values[0]);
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
pub const SEAT_ASSESSMENTS: [&str; 11] = [
    "seat.health_zone",   // 0 below, 1 inside, 2 above the ISO 2631-1 caution zone
    "seat.comfort_index", // 0 not uncomfortable … 5 extremely uncomfortable
    "seat.motion_sickness_pct", // K_m · MSDV_z, % who may vomit
    "seat.seat_pct",      // SEAT value, a_w form: 100 · a_w(seat) / a_w(floor), %
    "seat.seat_vdv_pct",  // SEAT value, VDV form: 100 · VDV(seat) / VDV(floor), %
    "seat.a8",            // EU 2002/44/EC daily exposure A(8) for the daily exposure time, m/s²
    "seat.vdv_exp",       // VDV scaled to the daily exposure time, m/s^1.75
    "seat.hours_to_eav",  // h until the exposure action value (shorter of a_w, VDV forms)
    "seat.hours_to_elv",  // h until the exposure limit value (shorter of the two forms)
    "seat.eav_form",      // which form governs hours_to_eav: 0 A(8) (a_w), 1 VDV
    "seat.elv_form",      // which form governs hours_to_elv: 0 A(8) (a_w), 1 VDV
];

/// Road columns: properties of the road an instance drives, computed on the host in f64
/// from its profile (the same for every backend).
pub const ROAD_COLUMNS: [&str; 2] = [
    "road.iri_left",  // International Roughness Index of the left track, m/km
    "road.iri_right", // IRI of the right track, m/km
];

/// Every metric column of an instance, in the order backends return them:
/// per channel `{channel}.{scalar}` then `{channel}.band_{label}`; the seat assessments;
/// per corner `{quantity}_{corner}.rms` and `.peak`; the regime columns (`sim::regime`); the
/// road columns.
pub fn metric_names() -> Vec<String> {
    metric_names_cached().to_vec()
}

/// The number of metric columns (without building their names: the hot paths call it per
/// instance).
pub fn metric_count() -> usize {
    metric_names_cached().len()
}

/// [`metric_names`], built once.
pub fn metric_names_cached() -> &'static [String] {
    static NAMES: std::sync::OnceLock<Vec<String>> = std::sync::OnceLock::new();
    NAMES.get_or_init(build_metric_names)
}

fn build_metric_names() -> Vec<String> {
    let mut names = Vec::new();
    for ch in CHANNELS.iter().map(|c| c.name) {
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
    names.extend(regime_column_names());
    names.extend(ROAD_COLUMNS.iter().map(|s| s.to_string()));
    names
}
