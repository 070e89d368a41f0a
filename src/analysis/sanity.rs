//! The parameter sanity report: what the printed parameters imply under gravity.
//!
//! The paper's values are the default "as printed" (model.md), and several are doubtful
//! (k6 = b6 = 500, k7 = b7 = 370.8, a possible k15 ↔ k159 swap). This report makes the
//! doubts measurable: the static deflection of every spring, the load it carries, each
//! link's own resonance sqrt(k/m_carried)/2π and damping ratio c/(2 sqrt(k m_carried)), the
//! seated-occupant resonance on a rigid seat, and flags for implausible values.
//!
//! Loads come from solving K q = −M g for the whole structure, so each mass's weight
//! travels down its actual load path, including the statically indeterminate split between
//! the torso's two supports (thorax via k15 and thoracic spine via k159) and between the
//! four suspension corners.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::mechanics::{mechanical_matrices, MechanicalMatrices};
use crate::model::description::{Link, Point, DOF_BOUNCE, DOF_PELVIS, DOF_PITCH, DOF_ROLL};
use crate::model::{ModelDescription, DOF_NAMES, N_DOF};

/// Standard gravity, m/s².
pub const G: f64 = 9.80665;
/// Static deflection above which a spring is flagged, m.
pub const MAX_DEFLECTION_M: f64 = 0.2;
/// Band of seated-human vertical resonance (apparent-mass peak) in the literature, Hz.
pub const HUMAN_RESONANCE_HZ: (f64, f64) = (4.0, 6.0);
/// The occupant resonance is flagged outside this wider band ("far from 4–6 Hz"), Hz.
pub const HUMAN_RESONANCE_FLAG_HZ: (f64, f64) = (3.0, 8.0);

/// One link under gravity.
#[derive(Clone, Debug, Serialize)]
pub struct LinkSanity {
    /// Link name from the model description.
    pub name: String,
    /// Stiffness, N/m.
    pub k: f64,
    /// Damping, N·s/m.
    pub c: f64,
    /// Static compressive load, N (negative: the link is in tension).
    pub load_n: f64,
    /// Load / g: the mass the link carries, kg.
    pub carried_mass_kg: f64,
    /// Static compression, m (load / k).
    pub static_deflection_m: f64,
    /// sqrt(k / m_carried) / 2π = sqrt(g / δ) / 2π, Hz (null when not in compression).
    pub resonance_hz: Option<f64>,
    /// c / (2 sqrt(k m_carried)) (null when not in compression).
    pub damping_ratio: Option<f64>,
    /// What looks implausible about this link.
    pub flags: Vec<String>,
}

/// One mode of the occupant on a rigid (clamped) seat.
#[derive(Clone, Debug, Serialize)]
pub struct OccupantMode {
    /// Undamped frequency, Hz.
    pub freq_hz: f64,
    /// Effective mass for vertical seat motion over the occupant mass, 0..1.
    pub effective_mass_fraction: f64,
}

/// The occupant on a rigid seat: where a seated-human apparent-mass peak would sit.
#[derive(Clone, Debug, Serialize)]
pub struct OccupantResonance {
    /// Total occupant mass, kg.
    pub mass_kg: f64,
    /// Frequency of the mode with the largest effective mass, Hz.
    pub principal_hz: f64,
    /// Its effective-mass fraction.
    pub principal_fraction: f64,
    /// Every mode, ascending frequency.
    pub modes: Vec<OccupantMode>,
}

/// Links that share one (k, c) pair.
#[derive(Clone, Debug, Serialize)]
pub struct PairGroup {
    /// Stiffness, N/m.
    pub k: f64,
    /// Damping, N·s/m.
    pub c: f64,
    /// Names of the links using it.
    pub links: Vec<String>,
}

/// The whole sanity report.
#[derive(Clone, Debug, Serialize)]
pub struct SanityReport {
    /// Gravity used, m/s².
    pub gravity: f64,
    /// Static displacement of each degree of freedom under gravity (m, rad), q order.
    pub static_displacement: Vec<(String, f64)>,
    /// Every link.
    pub links: Vec<LinkSanity>,
    /// The occupant on a rigid seat, as printed.
    pub occupant: OccupantResonance,
    /// The same with k15 and k159 exchanged (the suspected swap), for comparison.
    pub occupant_with_k15_k159_swapped: Option<OccupantResonance>,
    /// (k, c) pairs used by more than one link.
    pub shared_pairs: Vec<PairGroup>,
    /// Static wheel load of each corner's tyre from the static solve of the description, N
    /// (`model::static_load`: what lift-off is judged against).
    pub static_wheel_loads_n: [f64; 4],
    /// The lever-arm estimate of the same (body split by a/b, c/d, plus each wheel; seat
    /// and occupant left out), N: a check on the solve.
    pub lever_arm_wheel_loads_n: [f64; 4],
    /// Every flag raised, one line each.
    pub flags: Vec<String>,
}

/// Linearised position of a link end for positions q (road at 0).
fn point_z(p: Point, q: &DVector<f64>) -> f64 {
    match p {
        Point::Dof(i) => q[i],
        Point::Body { p, r } => q[DOF_BOUNCE] + p * q[DOF_PITCH] + r * q[DOF_ROLL],
        Point::Road { .. } => 0.0,
    }
}

/// Static displacements under gravity: K q = f with f = −m g on every vertical degree of
/// freedom (the body's weight acts at its centre of mass, so no pitch or roll moment).
pub fn static_displacement(desc: &ModelDescription, mech: &MechanicalMatrices) -> DVector<f64> {
    let f = DVector::from_fn(N_DOF, |i, _| {
        if i == DOF_PITCH || i == DOF_ROLL {
            0.0
        } else {
            -desc.inertia[i] * G
        }
    });
    mech.k
        .clone()
        .lu()
        .solve(&f)
        .unwrap_or_else(|| DVector::from_element(N_DOF, f64::NAN))
}

/// Modes of the occupant with the seat clamped, with effective masses for seat motion.
pub fn occupant_resonance(mech: &MechanicalMatrices) -> OccupantResonance {
    let idx: Vec<usize> = (DOF_PELVIS..N_DOF).collect();
    let n = idx.len();
    let m: Vec<f64> = idx.iter().map(|&i| mech.m[i]).collect();
    let total: f64 = m.iter().sum();
    let ks = DMatrix::from_fn(n, n, |a, b| mech.k[(idx[a], idx[b])] / (m[a] * m[b]).sqrt());
    let eig = ks.symmetric_eigen();
    let mut modes: Vec<OccupantMode> = (0..n)
        .map(|r| {
            let psi = eig.eigenvectors.column(r);
            // Participation Γ = φᵀ M 1 with φ = M^−½ψ, i.e. Σ ψ_i sqrt(m_i); m_eff = Γ².
            let gamma: f64 = (0..n).map(|i| psi[i] * m[i].sqrt()).sum();
            OccupantMode {
                freq_hz: eig.eigenvalues[r].max(0.0).sqrt() / std::f64::consts::TAU,
                effective_mass_fraction: gamma * gamma / total,
            }
        })
        .collect();
    modes.sort_by(|a, b| a.freq_hz.total_cmp(&b.freq_hz));
    let principal = modes
        .iter()
        .max_by(|a, b| {
            a.effective_mass_fraction
                .total_cmp(&b.effective_mass_fraction)
        })
        .cloned()
        .expect("the occupant has modes");
    OccupantResonance {
        mass_kg: total,
        principal_hz: principal.freq_hz,
        principal_fraction: principal.effective_mass_fraction,
        modes,
    }
}

/// Pairs of links whose (k, c) pairs are each used once but become common pairs when their
/// stiffnesses are exchanged: the signature of a transcription swap (k15 ↔ k159).
pub fn suspected_swaps(desc: &ModelDescription) -> Vec<(usize, usize)> {
    let links = &desc.links;
    let count = |k: f64, c: f64| links.iter().filter(|l| l.k == k && l.c == c).count();
    let unique: Vec<usize> = (0..links.len())
        .filter(|&i| count(links[i].k, links[i].c) == 1)
        .collect();
    let mut out = Vec::new();
    for (a, &i) in unique.iter().enumerate() {
        for &j in &unique[a + 1..] {
            let (li, lj) = (&links[i], &links[j]);
            if count(lj.k, li.c) > 0 && count(li.k, lj.c) > 0 {
                out.push((i, j));
            }
        }
    }
    out
}

/// The tyres' static wheel loads (N) from the static solve, with a flag for each corner
/// that carries none (NaN without a static equilibrium, flagged too).
fn static_wheel_loads(desc: &ModelDescription, flags: &mut Vec<String>) -> [f64; 4] {
    let loads = crate::model::static_loads(desc).map_or([f64::NAN; 4], |l| l.tyre);
    for (c, &f) in loads.iter().enumerate() {
        if !(f > 0.0) {
            flags.push(format!(
                "tyre_{}: static wheel load {f:.1} N ≤ 0: the car does not stand on four wheels \
                 (check the lever arms a, b, c, d and the seat position)",
                c + 1
            ));
        }
    }
    loads
}

/// One link's static load, carried mass, deflection, resonance and damping ratio at the
/// static displacement `q`, with its flags (a large deflection, k = c, overdamping).
fn link_sanity(l: &Link, q: &DVector<f64>) -> LinkSanity {
    let delta = point_z(l.lower, q) - point_z(l.upper, q);
    let load = l.k * delta;
    let carried = load / G;
    let compressed = carried > 0.0;
    let mut lf = Vec::new();
    if delta.abs() > MAX_DEFLECTION_M {
        lf.push(format!(
            "static deflection {:.3} m > {MAX_DEFLECTION_M} m (carries {:.1} kg on {} N/m)",
            delta, carried, l.k
        ));
    }
    if l.k == l.c {
        lf.push(format!(
            "k = c = {} (same number in N/m and N·s/m): likely a transcription or unit error",
            l.k
        ));
    }
    let zeta = compressed.then(|| l.c / (2.0 * (l.k * carried).sqrt()));
    if let Some(z) = zeta.filter(|&z| z > 1.0) {
        lf.push(format!("overdamped on its carried mass (ζ = {z:.2})"));
    }
    LinkSanity {
        name: l.name.clone(),
        k: l.k,
        c: l.c,
        load_n: load,
        carried_mass_kg: carried,
        static_deflection_m: delta,
        resonance_hz: compressed.then(|| (l.k / carried).sqrt() / std::f64::consts::TAU),
        damping_ratio: zeta,
        flags: lf,
    }
}

/// The occupant's rigid-seat resonance with the torso and torso–thoracic spine stiffnesses
/// exchanged (the suspected k15 ↔ k159 swap), where the model has both links.
fn occupant_with_k15_k159_swapped(desc: &ModelDescription) -> Option<OccupantResonance> {
    match (
        desc.link_index("torso"),
        desc.link_index("torso_thoracic_k159"),
    ) {
        (Some(i), Some(j)) => {
            let mut d = desc.clone();
            let ki = d.links[i].k;
            d.links[i].k = d.links[j].k;
            d.links[j].k = ki;
            Some(occupant_resonance(&mechanical_matrices(&d)))
        }
        _ => None,
    }
}

/// Groups of links that share one (k, c) pair (two or more links each).
fn shared_pairs(desc: &ModelDescription) -> Vec<PairGroup> {
    let mut shared_pairs: Vec<PairGroup> = Vec::new();
    for l in &desc.links {
        match shared_pairs.iter_mut().find(|g| g.k == l.k && g.c == l.c) {
            Some(g) => g.links.push(l.name.clone()),
            None => shared_pairs.push(PairGroup {
                k: l.k,
                c: l.c,
                links: vec![l.name.clone()],
            }),
        }
    }
    shared_pairs.retain(|g| g.links.len() > 1);
    shared_pairs
}

/// Builds the sanity report.
pub fn sanity_report(desc: &ModelDescription) -> SanityReport {
    let mech = mechanical_matrices(desc);
    let q = static_displacement(desc, &mech);
    let mut flags = Vec::new();
    let links: Vec<LinkSanity> = desc
        .links
        .iter()
        .map(|l| {
            let link = link_sanity(l, &q);
            flags.extend(link.flags.iter().map(|f| format!("{}: {f}", l.name)));
            link
        })
        .collect();

    let occupant = occupant_resonance(&mech);
    let (lo, hi) = HUMAN_RESONANCE_FLAG_HZ;
    if !(lo..=hi).contains(&occupant.principal_hz) {
        flags.push(format!(
            "occupant on a rigid seat resonates at {:.2} Hz ({:.0} % of its mass), far from the \
             {}–{} Hz of measured seated humans",
            occupant.principal_hz,
            100.0 * occupant.principal_fraction,
            HUMAN_RESONANCE_HZ.0,
            HUMAN_RESONANCE_HZ.1
        ));
    }

    let wheel_loads = static_wheel_loads(desc, &mut flags);

    let swaps = suspected_swaps(desc);
    for &(i, j) in &swaps {
        let (a, b) = (&desc.links[i], &desc.links[j]);
        flags.push(format!(
            "{} (k = {}, c = {}) and {} (k = {}, c = {}) break the k/c pattern of the other \
             links; exchanging their k restores it: possible swap",
            a.name, a.k, a.c, b.name, b.k, b.c
        ));
    }
    let occupant_with_k15_k159_swapped = occupant_with_k15_k159_swapped(desc);

    let shared_pairs = shared_pairs(desc);

    SanityReport {
        gravity: G,
        static_displacement: (0..N_DOF)
            .map(|i| (DOF_NAMES[i].to_string(), q[i]))
            .collect(),
        links,
        occupant,
        occupant_with_k15_k159_swapped,
        shared_pairs,
        static_wheel_loads_n: wheel_loads,
        lever_arm_wheel_loads_n: crate::model::static_load::lever_arm_loads(desc),
        flags,
    }
}

impl SanityReport {
    /// The readable text form.
    pub fn to_text(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let _ = writeln!(
            s,
            "Parameter sanity under gravity (g = {} m/s²):",
            self.gravity
        );
        let _ = writeln!(
            s,
            "  {:<20} {:>10} {:>9} {:>12} {:>10} {:>9} {:>7}",
            "link", "k (N/m)", "c (Ns/m)", "carries (kg)", "δ (m)", "f (Hz)", "ζ (-)"
        );
        let opt = |v: Option<f64>, p: usize| v.map_or("-".to_string(), |x| format!("{x:.p$}"));
        for l in &self.links {
            let _ = writeln!(
                s,
                "  {:<20} {:>10.1} {:>9.1} {:>12.2} {:>10.4} {:>9} {:>7}{}",
                l.name,
                l.k,
                l.c,
                l.carried_mass_kg,
                l.static_deflection_m,
                opt(l.resonance_hz, 3),
                opt(l.damping_ratio, 3),
                if l.flags.is_empty() { "" } else { "  ⚠" }
            );
        }
        let o = &self.occupant;
        let _ = writeln!(
            s,
            "\n  occupant ({:.2} kg) on a rigid seat: principal mode {:.3} Hz carrying {:.0} % of its mass",
            o.mass_kg,
            o.principal_hz,
            100.0 * o.principal_fraction
        );
        if let Some(w) = &self.occupant_with_k15_k159_swapped {
            let _ = writeln!(
                s,
                "  with k15 ↔ k159 exchanged:           principal mode {:.3} Hz carrying {:.0} %",
                w.principal_hz,
                100.0 * w.principal_fraction
            );
        }
        let _ = writeln!(
            s,
            "\n  static wheel loads (N), corners 1–4: {} (lever arms alone, without seat and \
             occupant: {})",
            join_loads(&self.static_wheel_loads_n),
            join_loads(&self.lever_arm_wheel_loads_n)
        );
        if !self.shared_pairs.is_empty() {
            let _ = writeln!(s, "\n  (k, c) pairs shared by several links:");
            for g in &self.shared_pairs {
                let _ = writeln!(s, "    ({}, {}): {}", g.k, g.c, g.links.join(", "));
            }
        }
        let _ = writeln!(s, "\n  Flags ({}):", self.flags.len());
        for f in &self.flags {
            let _ = writeln!(s, "  ⚠ {f}");
        }
        s
    }
}

/// "4431.2, 2540.7, …" for four loads in N.
fn join_loads(f: &[f64; 4]) -> String {
    f.iter()
        .map(|v| format!("{v:.1}"))
        .collect::<Vec<_>>()
        .join(", ")
}
