//! What the calibration may change: one stiffness scale and one damping scale per group of
//! links, applied to the starting config's values. Masses are never touched (they stay
//! Qassem et al.'s segment masses).

use crate::config::ModelConfig;

/// A group of links that share one stiffness scale and one damping scale.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Group {
    /// k7, b7: pelvis on the seat.
    PelvisSeat,
    /// k8..k11, b8..b11: lumbar, thoracic, cervical spine and head.
    Spine,
    /// k12..k14, b12..b14: abdomen, diaphragm, thorax.
    Viscera,
    /// k15, b15 (torso on thorax) and k159, b159 (torso on the thoracic spine).
    Torso,
    /// k16, k17, b16, b17: upper and lower arm.
    Arms,
    /// k6, b6: the seat cushion (fitted second, to the floor-to-seat target).
    Cushion,
}

/// The occupant groups, in parameter order (stage 1 of the fit).
pub const OCCUPANT_GROUPS: [Group; 5] = [
    Group::PelvisSeat,
    Group::Spine,
    Group::Viscera,
    Group::Torso,
    Group::Arms,
];

impl Group {
    /// Name used in the overlay's comments and the printed residuals.
    pub fn name(self) -> &'static str {
        match self {
            Group::PelvisSeat => "pelvis_seat",
            Group::Spine => "spine",
            Group::Viscera => "viscera",
            Group::Torso => "torso",
            Group::Arms => "arms",
            Group::Cushion => "cushion",
        }
    }

    /// Indices into `k_body` / `b_body` (k7 is index 0).
    pub fn body_indices(self) -> &'static [usize] {
        match self {
            Group::PelvisSeat => &[0],
            Group::Spine => &[1, 2, 3, 4],
            Group::Viscera => &[5, 6, 7],
            Group::Torso => &[8],
            Group::Arms => &[9, 10],
            Group::Cushion => &[],
        }
    }
}

/// Scale factors (dimensionless, > 0) per group: (stiffness, damping).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scales {
    /// Per [`OCCUPANT_GROUPS`] entry, then the cushion: (k scale, c scale).
    pub factors: [(f64, f64); 6],
}

impl Default for Scales {
    fn default() -> Self {
        Scales {
            factors: [(1.0, 1.0); 6],
        }
    }
}

impl Scales {
    /// The (k, c) scale of `g`.
    pub fn of(&self, g: Group) -> (f64, f64) {
        match g {
            Group::Cushion => self.factors[5],
            _ => self.factors[OCCUPANT_GROUPS.iter().position(|&x| x == g).unwrap_or(0)],
        }
    }
}

/// The model with k15 and k159 exchanged (the suspected transcription swap of model.md:
/// (k15, b15) = (52621, 292.3) and (k159, b159) = (877, 3581.6) break the k/c pattern of
/// every other link, and exchanging the stiffnesses restores it).
pub fn swap_k15_k159(m: &ModelConfig) -> ModelConfig {
    let mut out = m.clone();
    out.k_body[8] = m.k159;
    out.k159 = m.k_body[8];
    out
}

/// `base` with every group's stiffnesses and dampings multiplied by its scales.
pub fn apply(base: &ModelConfig, s: &Scales) -> ModelConfig {
    let mut m = base.clone();
    for g in OCCUPANT_GROUPS {
        let (ks, cs) = s.of(g);
        for &i in g.body_indices() {
            m.k_body[i] = base.k_body[i] * ks;
            m.b_body[i] = base.b_body[i] * cs;
        }
        if g == Group::Torso {
            m.k159 = base.k159 * ks;
            m.b159 = base.b159 * cs;
        }
    }
    let (ks, cs) = s.of(Group::Cushion);
    m.k_seat = base.k_seat * ks;
    m.b_seat = base.b_seat * cs;
    m
}
