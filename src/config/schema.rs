//! The configuration file's schema: one struct per TOML section, every field documented
//! with its unit, its default and the default's reason. Unknown keys are rejected
//! (`deny_unknown_fields`) so that a misspelt key can never be silently ignored.

use serde::{Deserialize, Serialize};

pub use super::controller_kind::ControllerKind;

/// A whole configuration file: the model, the road, the controller and the simulation.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// Vehicle, seat and occupant parameters.
    pub model: ModelConfig,
    /// Road profile.
    pub road: RoadConfig,
    /// Active suspension controller.
    #[serde(default)]
    pub controller: ControllerConfig,
    /// Time integration and scenario.
    pub simulation: SimulationConfig,
    /// ISO 2631 assessment: daily exposure and the thresholds (documented defaults).
    #[serde(default)]
    pub assessment: AssessmentConfig,
    /// Monte Carlo sweep (`ridesweep run`); absent for single-instance commands.
    #[serde(default)]
    pub sweep: Option<super::sweep_schema::SweepConfig>,
    /// Robust design over the sweep's road distribution (`ridesweep optimize`); absent otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub optimize: Option<super::optimize::OptimizeConfig>,
}

/// Vehicle body, wheels, seat and the 11-segment occupant (paper Appendix A; the
/// conventions and missing values of `shared/spec/model.md`).
///
/// Per-corner arrays are ordered front-left-driver (1), front (2), rear (3), rear (4):
/// corners 1 and 3 lie at lateral −c (the driver's side), 2 and 4 at +d.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ModelConfig {
    /// Sprung (body) mass m5, kg. Paper: 1108.64.
    pub m5: f64,
    /// Body pitch inertia Iθ, kg·m². Not printed in the paper; default m5·a·b = 4560.6
    /// (dynamic index 1), which gives the paper's 1.2 Hz body mode.
    pub i_theta: f64,
    /// Body roll inertia Iα, kg·m². Not printed; default m5·c·d = 745.9 (same reasoning).
    pub i_alpha: f64,
    /// Unsprung masses m1..m4, kg. Paper: 66.5, 66.5, 45.18, 45.18.
    pub m_wheel: [f64; 4],
    /// Suspension springs k51..k54, N/m. Paper: 27000, 27000, 20770, 20770.
    pub k_susp: [f64; 4],
    /// Suspension dampers b1..b4, N·s/m. Paper: 2015, 2015, 935, 935.
    pub b_susp: [f64; 4],
    /// Tyre springs k1..k4, N/m. Paper: 211180 each.
    pub k_tyre: [f64; 4],
    /// Tyre dampers, N·s/m. The paper has none; default 0.
    #[serde(default)]
    pub b_tyre: [f64; 4],
    /// Distance from the centre of mass to the front axle a, m. Paper: 1.945.
    pub a: f64,
    /// Distance from the centre of mass to the rear axle b, m. Paper: 2.115.
    pub b: f64,
    /// Lateral distance to the driver-side wheels c, m. Paper: 0.58.
    pub c: f64,
    /// Lateral distance to the other wheels d, m. Paper: 1.16.
    pub d: f64,
    /// Seat mass m6, kg. Paper: 28.
    pub m_seat: f64,
    /// Seat spring k6, N/m. Paper: 500 (doubtful, see the sanity report).
    pub k_seat: f64,
    /// Seat damper b6, N·s/m. Paper: 500 (doubtful).
    pub b_seat: f64,
    /// Longitudinal seat position s_y ahead of the centre of mass, m. Paper: 0.785.
    pub s_y: f64,
    /// Lateral seat offset s_a towards the driver side (the seat sits at −s_a), m. Paper: 0.295.
    pub s_a: f64,
    /// Occupant segment masses m7..m17, kg, in the order pelvis, lumbar, thoracic, neck,
    /// head, abdomen, diaphragm, thorax, torso, upper arm, lower arm (Qassem et al.).
    pub m_body: [f64; 11],
    /// Segment springs k7..k17 to each segment's parent, N/m.
    pub k_body: [f64; 11],
    /// Segment dampers b7..b17 to each segment's parent, N·s/m.
    pub b_body: [f64; 11],
    /// Torso–thoracic-spine spring k159, N/m. Paper: 877 (maybe swapped with k15).
    pub k159: f64,
    /// Torso–thoracic-spine damper b159, N·s/m. Paper: 3581.6.
    pub b159: f64,
    /// How the tyres meet the road: `"linear"` (default: the paper's model, a tyre that
    /// pulls as readily as it pushes) or `"unilateral"` (it never pulls; the wheel leaves
    /// the road and lands). `shared/spec/contact.md`.
    #[serde(
        default,
        skip_serializing_if = "super::contact_schema::TyreContact::is_linear"
    )]
    pub tyre_contact: super::contact_schema::TyreContact,
    /// Bump stops of the four suspensions; absent (default): none, the paper's unlimited
    /// travel.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bump_stops: Option<super::contact_schema::BumpStopsConfig>,
}

/// Which tracks the left and right wheels run on.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum TrackRelation {
    /// Independent random parts, the same harmonic undulation (default of model.md).
    #[default]
    Independent,
    /// Both tracks identical: no roll excitation.
    Identical,
}

/// The phase φ of the harmonic part H1 = A_d cos(2π l / l1 + φ).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum HarmonicPhase {
    /// A fixed phase in radians (0 reproduces the paper's printed form).
    Fixed(f64),
    /// `"random"`: drawn per road seed (the Monte Carlo default).
    Named(String),
}

impl Default for HarmonicPhase {
    fn default() -> Self {
        HarmonicPhase::Named("random".into())
    }
}

/// Road profile H(l) = (1 − q) H0(l) + q H1(l) (paper section 4, Appendix C).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RoadConfig {
    /// Unevenness index C, m³ (PSD S(Ω) = C·Ω^−w at Ω0 = 1 rad/m). Paper: 0.9527e-6.
    /// Give either `c` or `class`.
    #[serde(default)]
    pub c: Option<f64>,
    /// ISO 8608 class letter A–H: C is set from the class's geometric-mean Gd(n0).
    #[serde(default)]
    pub class: Option<String>,
    /// Waviness w (PSD exponent), dimensionless. Paper: 2 (typical range 1.5–3).
    pub w: f64,
    /// Harmonic proportion q, 0 ≤ q < 1. Paper: 0.1.
    pub q: f64,
    /// Shortest effective wavelength L_m, m. Paper: 2π/80 (Ω up to 80 rad/m).
    pub l_min: f64,
    /// Longest effective wavelength L_M, m. Paper: 2π/0.1 (Ω down to 0.1 rad/m).
    pub l_max: f64,
    /// Wavelength l1 of the harmonic undulation, m. Paper: 2.21.
    pub l1: f64,
    /// Phase of the harmonic undulation: a number (rad) or "random". Default "random"
    /// (model.md: Monte Carlo over the phase; 0 reproduces the printed cos(2πl/l1)).
    #[serde(default)]
    pub harmonic_phase: HarmonicPhase,
    /// Left/right track relation. Default independent (model.md).
    #[serde(default)]
    pub tracks: TrackRelation,
    /// Number of harmonics of the random part, log-spaced over [2π/L_M, 2π/L_m].
    /// Default 200: about 67 per decade, so the PSD is resolved to well under the 1/3-octave
    /// bandwidth used for the assessment, at a cost the road synthesis can afford.
    #[serde(default = "default_harmonics")]
    pub harmonics: u32,
    /// Road samples per shortest wavelength on the synthesis grid (the integrators
    /// interpolate it with cubic Catmull–Rom). Default 8: interpolation error below 1 % in
    /// amplitude at L_m and far below that where the road carries its energy.
    #[serde(default = "default_samples_per_wavelength")]
    pub samples_per_min_wavelength: u32,
    /// A measured road profile to drive instead of the synthetic road: a CSV file of
    /// `distance_m, left_m[, right_m]` rows (path relative to the config file that names
    /// it; see `road::measured`). Default none (the synthetic road above). With a profile,
    /// C, the spectrum and the harmonic no longer shape the road (C only labels the
    /// instance); the grid spacing still comes from `l_min / samples_per_min_wavelength`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub profile: Option<std::path::PathBuf>,
}

fn default_harmonics() -> u32 {
    200
}
fn default_samples_per_wavelength() -> u32 {
    8
}

/// Sliding-mode controller (paper section 3 and Appendix B).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerConfig {
    /// Passive or sliding-mode. Default passive.
    pub kind: ControllerKind,
    /// Reaching gains Γ1, Γ2, Γ3 (bounce, pitch, roll), 1/s. Paper: 500 each.
    pub gamma: [f64; 3],
    /// Sliding-surface slopes α1, α2, α3, 1/s. Paper: 0.8 each.
    pub alpha: [f64; 3],
    /// Time constant τ of the low-pass estimate of the equivalent control (eq. 20), s.
    /// Not printed in the paper; default 0.01 s (model.md; a choice, sweepable).
    pub tau: f64,
    /// References x1r, x2r, x3r (bounce m, pitch rad, roll rad). Default 0: level body.
    pub x_ref: [f64; 3],
    /// Velocity references x20r, x21r, x22r (m/s, rad/s, rad/s). Default 0.
    pub v_ref: [f64; 3],
    /// Per-corner actuator force limit, N; corner forces are clipped to ±limit.
    /// Default none (the paper assumes an ideal actuator).
    pub force_limit: Option<f64>,
}

impl Default for ControllerConfig {
    fn default() -> Self {
        ControllerConfig {
            kind: ControllerKind::Passive,
            gamma: [500.0; 3],
            alpha: [0.8; 3],
            tau: 0.01,
            x_ref: [0.0; 3],
            v_ref: [0.0; 3],
            force_limit: None,
        }
    }
}

/// Time integration and driving scenario.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SimulationConfig {
    /// Simulated time, s. Paper: 5 s (100 m at 20 m/s).
    pub duration_s: f64,
    /// Fixed RK4 step, s. Default 2.5e-4 (4 kHz): below the passive model's RK4 limit of
    /// about 3.7e-4 s with margin for the controller, and 50× the 80 Hz top band.
    pub dt_s: f64,
    /// Forward speed V, m/s. Paper: 20.
    pub speed_mps: f64,
    /// Length of the smooth (raised-cosine) ramp-in of the road at its start, s of travel.
    /// Default 0.5 s: long against the 1.2 Hz body period's half, so the start transient
    /// stays small. 0 disables it.
    #[serde(default = "default_ramp")]
    pub ramp_s: f64,
    /// Start of the metrics window, s. Default: the ramp's end plus the axle delay (a+b)/V,
    /// when the rear wheels, too, see the full road.
    #[serde(default)]
    pub metrics_start_s: Option<f64>,
}

fn default_ramp() -> f64 {
    0.5
}

/// How instances are judged.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct AssessmentConfig {
    /// Daily exposure time T, h: for the ISO 2631-1 health guidance caution zone and for
    /// the EU Directive 2002/44/EC daily exposure A(8) = a_w·√(T/8 h), VDV_exp and the
    /// hours to its action and limit values. Default 8 (a working day, the reference
    /// duration of both).
    pub daily_exposure_h: f64,
    /// Thresholds; every value the standard gives only as a figure reading or from memory
    /// is a documented default here (see `iso2631::AssessmentLimits`).
    pub limits: crate::iso2631::AssessmentLimits,
}

impl Default for AssessmentConfig {
    fn default() -> Self {
        AssessmentConfig {
            daily_exposure_h: 8.0,
            limits: crate::iso2631::AssessmentLimits::default(),
        }
    }
}
