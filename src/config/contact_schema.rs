//! The contact choices of `[model]` (`tyre_contact`, `[model.bump_stops]`): the schema,
//! every field with unit, default and the default's reason. The laws themselves are the
//! model's (`model::contact`).

use serde::{Deserialize, Serialize};

/// How the tyres meet the road (`[model] tyre_contact`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TyreContact {
    /// The paper's model: a linear spring (and damper) that pulls the wheel onto the road as
    /// readily as it pushes. Default: the paper's reproduction keeps it.
    #[default]
    Linear,
    /// The tyre pushes and never pulls: total load F_s + f_dyn ≥ 0, so the wheel leaves the
    /// road when the linear force would pull, flies, and lands.
    Unilateral,
}

impl TyreContact {
    /// Whether this is the paper's linear tyre (left out of a written config).
    pub fn is_linear(&self) -> bool {
        *self == TyreContact::Linear
    }
}

/// Bump stops of the four suspensions (`[model.bump_stops]`): beyond a clearance from the
/// static position, a progressive elastomer force F = k1·e + k3·e³ (e the penetration, m)
/// and a damping c·ẋ while engaged. Defaults from `contact.md`'s passenger-car ranges.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BumpStopsConfig {
    /// Jounce (compression) clearance per corner from the static position, m. Default 0.08:
    /// the middle of the passenger-car range 0.06–0.10 m.
    #[serde(default = "default_jounce")]
    pub jounce_clearance_m: [f64; 4],
    /// Rebound (extension) clearance per corner, m. Default 0.10: the middle of 0.08–0.12 m.
    #[serde(default = "default_rebound")]
    pub rebound_clearance_m: [f64; 4],
    /// Linear rate of the stop, N/m. Default 30 000: about the paper's front spring rate,
    /// where an elastomer stop's rate starts.
    #[serde(default = "default_k1")]
    pub k1_n_per_m: f64,
    /// Cubic rate, N/m³. Default 2.24e8: the tangent rate k1 + 3·k3·e² reaches 15 × k1 (the
    /// middle of the literature's 10–20 ×) at e = 0.025 m, within its first 20–30 mm.
    #[serde(default = "default_k3")]
    pub k3_n_per_m3: f64,
    /// Damping while engaged, N·s/m. Default 500: "a little hysteresis", a quarter of the
    /// paper's front damper.
    #[serde(default = "default_c")]
    pub c_n_s_per_m: f64,
}

fn default_jounce() -> [f64; 4] {
    [0.08; 4]
}
fn default_rebound() -> [f64; 4] {
    [0.10; 4]
}
fn default_k1() -> f64 {
    30_000.0
}
fn default_k3() -> f64 {
    2.24e8
}
fn default_c() -> f64 {
    500.0
}

impl Default for BumpStopsConfig {
    fn default() -> Self {
        BumpStopsConfig {
            jounce_clearance_m: default_jounce(),
            rebound_clearance_m: default_rebound(),
            k1_n_per_m: default_k1(),
            k3_n_per_m3: default_k3(),
            c_n_s_per_m: default_c(),
        }
    }
}
