//! The vehicle–occupant model as data: degrees of freedom, attachment points and the
//! spring–damper links between them. This is the ONE definition of the model: the CPU
//! right-hand side (`rhs.rs`) evaluates it, the linearisation (`linearise.rs`) differentiates
//! it, and the GPU code generator (`gpu/codegen/rhs.rs`) writes the WGSL right-hand side from it,
//! so the paths cannot drift apart.

use super::contact::{LinkLaw, Stops, TyreContact};
use super::passive_scales::LinkScale;
use crate::config::ModelConfig;

/// Number of mechanical degrees of freedom (body bounce, pitch, roll, 4 wheels, seat, 11 segments).
pub const N_DOF: usize = 19;
/// Number of controller states (the low-pass estimates û_y, û_θ, û_α of eq. 20).
pub const N_CTRL: usize = 3;
/// Full state length: positions, velocities, controller states.
pub const N_STATE: usize = 2 * N_DOF + N_CTRL;

/// Index of body bounce y5 in q.
pub const DOF_BOUNCE: usize = 0;
/// Index of body pitch θ in q.
pub const DOF_PITCH: usize = 1;
/// Index of body roll α in q.
pub const DOF_ROLL: usize = 2;
/// Index of wheel i (0-based corner) in q.
pub const fn dof_wheel(corner: usize) -> usize {
    3 + corner
}
/// Index of the seat y6 in q.
pub const DOF_SEAT: usize = 7;
/// Index of the first occupant segment (pelvis, y7) in q.
pub const DOF_PELVIS: usize = 8;

/// Names of the 19 degrees of freedom, in q order (used in reports and CSV headers).
pub const DOF_NAMES: [&str; N_DOF] = [
    "body_bounce",
    "body_pitch",
    "body_roll",
    "wheel_1",
    "wheel_2",
    "wheel_3",
    "wheel_4",
    "seat",
    "pelvis",
    "lumbar_spine",
    "thoracic_spine",
    "neck",
    "head",
    "abdomen",
    "diaphragm",
    "thorax",
    "torso",
    "upper_arm",
    "lower_arm",
];

/// Parent of each occupant segment, as an index into q (model.md's topology table).
/// Order: pelvis, lumbar, thoracic, neck, head, abdomen, diaphragm, thorax, torso,
/// upper arm, lower arm. The arms' attachments (upper arm on torso, lower arm on upper
/// arm) follow the pattern, not a surviving equation: a default, documented as such.
pub const SEGMENT_PARENT: [usize; 11] = [
    DOF_SEAT,       // pelvis on seat
    DOF_PELVIS,     // lumbar on pelvis
    DOF_PELVIS + 1, // thoracic on lumbar
    DOF_PELVIS + 2, // neck on thoracic
    DOF_PELVIS + 3, // head on neck
    DOF_PELVIS,     // abdomen on pelvis
    DOF_PELVIS + 5, // diaphragm on abdomen
    DOF_PELVIS + 6, // thorax on diaphragm
    DOF_PELVIS + 7, // torso on thorax
    DOF_PELVIS + 8, // upper arm on torso
    DOF_PELVIS + 9, // lower arm on upper arm
];

/// Longitudinal (p) and lateral (r) lever arms of the four suspension corners, from the
/// control matrix B of the paper: corner 1 (+a, −c), 2 (+a, +d), 3 (−b, −c), 4 (−b, +d).
pub fn corner_arms(a: f64, b: f64, c: f64, d: f64) -> [(f64, f64); 4] {
    [(a, -c), (a, d), (-b, -c), (-b, d)]
}

/// Where one end of a link sits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Point {
    /// A degree of freedom that moves vertically itself (wheel, seat, segment).
    Dof(usize),
    /// A point of the rigid body at lever arms p (longitudinal, m) and r (lateral, m):
    /// z = y5 + p sin θ + r sin α, ż = ẏ5 + p cos θ θ̇ + r cos α α̇ (model.md). A force F
    /// there acts on bounce with F, on pitch with p cos θ F and on roll with r cos α F
    /// (the virtual work of the same kinematics).
    Body { p: f64, r: f64 },
    /// The road under corner `corner` (0..4): a prescribed input.
    Road { corner: usize },
}

/// A linear spring–damper between two points. Its force on `upper` is
/// −k (z_upper − z_lower) − c (ż_upper − ż_lower) and the opposite on `lower`; positions are
/// deviations from static equilibrium, so gravity and preloads cancel (as in the paper).
#[derive(Clone, Debug, PartialEq)]
pub struct Link {
    /// Name used in reports, e.g. "suspension_1", "tyre_3", "seat", "k159".
    pub name: String,
    /// Lower end.
    pub lower: Point,
    /// Upper end.
    pub upper: Point,
    /// Stiffness, N/m.
    pub k: f64,
    /// Damping, N·s/m.
    pub c: f64,
    /// Which per-instance factors scale k and c (`[sweep.params]` `*_scale`).
    pub scale: LinkScale,
    /// What the link does beyond its linear force: a tyre that never pulls, bump stops
    /// (`model::contact`); `Linear` in the paper's model.
    pub law: LinkLaw,
}

/// The actuator of one corner: force u on the body point (+) and on the wheel (−).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Actuator {
    /// Body attachment (same lever arms as the suspension).
    pub body: Point,
    /// Wheel degree of freedom.
    pub wheel: usize,
}

/// The model as data.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelDescription {
    /// Mass or inertia of each degree of freedom (kg, or kg·m² for pitch and roll).
    pub inertia: [f64; N_DOF],
    /// All spring–damper links.
    pub links: Vec<Link>,
    /// The four actuators, corner order.
    pub actuators: [Actuator; 4],
    /// Corner lever arms (p, r), m.
    pub arms: [(f64, f64); 4],
    /// Seat attachment lever arms (s_y, −s_a), m.
    pub seat_arm: (f64, f64),
    /// Wheelbase a + b, m (the rear wheels' distance behind the front ones).
    pub wheelbase: f64,
    /// The contact choices the links' laws come from (`[model] tyre_contact`,
    /// `[model.bump_stops]`).
    pub contact: Contact,
}

/// The model's contact choices.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Contact {
    /// How the tyres meet the road.
    pub tyres: TyreContact,
    /// Bump stops of the four suspensions (corner order), or none.
    pub stops: Option<[Stops; 4]>,
}

impl ModelDescription {
    /// Builds the model of `shared/spec/model.md` from validated parameters, every link
    /// linear (its contact choices recorded in `contact`; `ModelDescription::from_config`
    /// in `static_load.rs` sets the laws they imply from the static solve).
    pub(super) fn from_config_linear(m: &ModelConfig) -> Self {
        let arms = corner_arms(m.a, m.b, m.c, m.d);
        let seat_arm = (m.s_y, -m.s_a);
        let actuators = std::array::from_fn(|i| Actuator {
            body: Point::Body {
                p: arms[i].0,
                r: arms[i].1,
            },
            wheel: dof_wheel(i),
        });
        ModelDescription {
            inertia: inertia_of(m),
            links: linear_links(m, &arms, seat_arm),
            actuators,
            arms,
            seat_arm,
            wheelbase: m.a + m.b,
            contact: contact_of(m),
        }
    }

    /// Index of the link named `name`, if any.
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }
}

/// The diagonal mass matrix: body, pitch and roll inertia, wheels, seat, occupant segments.
fn inertia_of(m: &ModelConfig) -> [f64; N_DOF] {
    let mut inertia = [0.0; N_DOF];
    inertia[DOF_BOUNCE] = m.m5;
    inertia[DOF_PITCH] = m.i_theta;
    inertia[DOF_ROLL] = m.i_alpha;
    for i in 0..4 {
        inertia[dof_wheel(i)] = m.m_wheel[i];
    }
    inertia[DOF_SEAT] = m.m_seat;
    inertia[DOF_PELVIS..].copy_from_slice(&m.m_body);
    inertia
}

/// Every link, linear, in the model's order: suspensions, tyres, seat, the occupant's
/// segments, the torso–thoracic spine link.
fn linear_links(m: &ModelConfig, arms: &[(f64, f64); 4], seat_arm: (f64, f64)) -> Vec<Link> {
    let mut links = Vec::with_capacity(21);
    for (i, &(p, r)) in arms.iter().enumerate() {
        links.push(Link {
            name: format!("suspension_{}", i + 1),
            lower: Point::Dof(dof_wheel(i)),
            upper: Point::Body { p, r },
            k: m.k_susp[i],
            c: m.b_susp[i],
            scale: LinkScale::Suspension,
            law: LinkLaw::Linear,
        });
    }
    for i in 0..4 {
        links.push(Link {
            name: format!("tyre_{}", i + 1),
            lower: Point::Road { corner: i },
            upper: Point::Dof(dof_wheel(i)),
            k: m.k_tyre[i],
            c: m.b_tyre[i],
            scale: LinkScale::None,
            law: LinkLaw::Linear,
        });
    }
    links.push(Link {
        name: "seat".into(),
        lower: Point::Body {
            p: seat_arm.0,
            r: seat_arm.1,
        },
        upper: Point::Dof(DOF_SEAT),
        k: m.k_seat,
        c: m.b_seat,
        scale: LinkScale::Seat,
        law: LinkLaw::Linear,
    });
    for (j, &parent) in SEGMENT_PARENT.iter().enumerate() {
        links.push(Link {
            name: DOF_NAMES[DOF_PELVIS + j].to_string(),
            lower: Point::Dof(parent),
            upper: Point::Dof(DOF_PELVIS + j),
            k: m.k_body[j],
            c: m.b_body[j],
            scale: LinkScale::None,
            law: LinkLaw::Linear,
        });
    }
    links.push(Link {
        name: "torso_thoracic_k159".into(),
        lower: Point::Dof(DOF_PELVIS + 2),
        upper: Point::Dof(DOF_PELVIS + 8),
        k: m.k159,
        c: m.b159,
        scale: LinkScale::None,
        law: LinkLaw::Linear,
    });
    links
}

/// The contact choices: the tyres' law and the bump stops, per corner.
fn contact_of(m: &ModelConfig) -> Contact {
    Contact {
        tyres: m.tyre_contact,
        stops: m.bump_stops.as_ref().map(|b| {
            std::array::from_fn(|i| Stops {
                jounce: b.jounce_clearance_m[i],
                rebound: b.rebound_clearance_m[i],
                k1: b.k1_n_per_m,
                k3: b.k3_n_per_m3,
                c: b.c_n_s_per_m,
            })
        }),
    }
}

impl ModelDescription {
    /// The description with every link linear (the static solve's model).
    pub fn without_contact_laws(&self) -> ModelDescription {
        let mut d = self.clone();
        for l in &mut d.links {
            l.law = LinkLaw::Linear;
        }
        d
    }

    /// The unilateral tyres' preloads (their static wheel loads, N), where the tyres are
    /// unilateral.
    pub fn tyre_preloads(&self) -> Option<[f64; 4]> {
        let mut out = [0.0; 4];
        for (i, o) in out.iter_mut().enumerate() {
            let LinkLaw::Unilateral { preload } = self.links[4 + i].law else {
                return None;
            };
            *o = preload;
        }
        Some(out)
    }

    /// Whether any link has a law beyond its linear force.
    pub fn has_contact_laws(&self) -> bool {
        self.links.iter().any(|l| l.law != LinkLaw::Linear)
    }
}
