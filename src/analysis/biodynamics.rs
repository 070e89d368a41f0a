//! Biodynamic responses of the occupant, the checks a seat or ergonomics engineer makes
//! before trusting an occupant model:
//!
//! * on a **rigid seat**, driven at the pelvis–seat interface (the seat degree of freedom
//!   prescribed, the 11 segments free): the vertical apparent mass M(f) = F/a (absolute, and
//!   normalised by its 0.5 Hz modulus), the driving-point impedance Z(f) = F/v = jω M(f) and
//!   the seat-to-head transmissibility (STHT) a_head / a_seat;
//! * **with the seat cushion**, driven at the floor (the body point under the seat: body
//!   bounce prescribed, pitch and roll held level), the floor-to-seat-surface
//!   transmissibility a_seat / a_floor;
//! * the static deflection of every link under gravity and the occupant's sag on a rigid seat.
//!
//! Everything comes from the second-order matrices M, C, K of the linearised model
//! ([`super::mechanics`]), so from the one model description: for prescribed motions X_d of
//! some degrees of freedom, the others follow from D_ff X_f = −D_fd X_d with the dynamic
//! stiffness D(ω) = K − ω²M + jωC. Displacement ratios equal acceleration ratios, and the
//! force the seat exerts on the occupant is the occupant's inertia Σ m_i a_i (gravity is the
//! static part), so M(f) = Σ m_i X_i / X_seat.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use serde::Serialize;

use super::biodynamics_refs::{fairley_griffin_am, iso5982_stht, third_octave_centres};
use super::freq_response::log_frequencies;
use super::mechanics::{mechanical_matrices, MechanicalMatrices};
use super::sanity::{occupant_resonance, sanity_report, OccupantMode, G};
use crate::model::description::{DOF_BOUNCE, DOF_PELVIS, DOF_SEAT};
use crate::model::{ModelDescription, DOF_NAMES, N_DOF};

/// Index of the head in q.
pub const DOF_HEAD: usize = DOF_PELVIS + 4;
/// Frequency range of the responses, Hz (the ISO 5982 fit's validity range).
pub const F_RANGE_HZ: (f64, f64) = (0.5, 20.0);
/// Log-spaced points of the response tables (≈ 250 per decade: adjacent points 0.9 % apart,
/// so a peak's frequency is located to well under 1 % before refinement).
pub const POINTS: usize = 400;
/// Frequency the apparent mass is normalised at, Hz (Fairley & Griffin's convention: the
/// mass the seat carries, before any resonance).
pub const NORMALISE_AT_HZ: f64 = 0.5;

/// Displacement (= acceleration) responses of the degrees of freedom `free` when those of
/// `driven` move with the given complex amplitudes at ω (rad/s): X_f = −D_ff⁻¹ D_fd X_d.
/// None if D_ff is singular (an undamped pole exactly at ω).
pub fn driven_response(
    mech: &MechanicalMatrices,
    free: &[usize],
    driven: &[(usize, f64)],
    omega: f64,
) -> Option<DVector<Complex64>> {
    let d = |i: usize, j: usize| {
        let m = if i == j { mech.m[i] } else { 0.0 };
        Complex64::new(mech.k[(i, j)] - omega * omega * m, omega * mech.c[(i, j)])
    };
    let n = free.len();
    let dff = DMatrix::from_fn(n, n, |a, b| d(free[a], free[b]));
    let rhs = DVector::from_fn(n, |a, _| {
        -driven
            .iter()
            .map(|&(j, x)| d(free[a], j) * x)
            .sum::<Complex64>()
    });
    dff.lu().solve(&rhs)
}

/// The occupant's degrees of freedom (pelvis … lower arm).
pub fn occupant_dofs() -> Vec<usize> {
    (DOF_PELVIS..N_DOF).collect()
}

/// Responses at one frequency.
#[derive(Clone, Copy, Debug)]
pub struct PointResponse {
    /// Frequency, Hz.
    pub f_hz: f64,
    /// Apparent mass on a rigid seat, kg (complex).
    pub apparent_mass: Complex64,
    /// Driving-point impedance on a rigid seat, N·s/m (complex).
    pub impedance: Complex64,
    /// Seat-to-head transmissibility on a rigid seat (complex, dimensionless).
    pub stht: Complex64,
    /// Floor-to-seat-surface transmissibility with the cushion (complex, dimensionless).
    pub floor_to_seat: Complex64,
}

/// Apparent mass (kg) and seat-to-head transmissibility of the occupant on a rigid seat at
/// `f_hz` (NaN where the system is singular).
pub fn rigid_seat_response(mech: &MechanicalMatrices, f_hz: f64) -> (Complex64, Complex64) {
    let omega = std::f64::consts::TAU * f_hz;
    let occ = occupant_dofs();
    match driven_response(mech, &occ, &[(DOF_SEAT, 1.0)], omega) {
        Some(x) => {
            let am: Complex64 = occ.iter().zip(x.iter()).map(|(&i, v)| v * mech.m[i]).sum();
            (am, x[DOF_HEAD - DOF_PELVIS])
        }
        None => (Complex64::new(f64::NAN, 0.0), Complex64::new(f64::NAN, 0.0)),
    }
}

/// Floor-to-seat-surface transmissibility with the cushion at `f_hz`: the seat and the
/// occupant free, the body point under the seat driven (bounce 1, pitch and roll level).
pub fn floor_to_seat(mech: &MechanicalMatrices, f_hz: f64) -> Complex64 {
    let omega = std::f64::consts::TAU * f_hz;
    let mut free = vec![DOF_SEAT];
    free.extend(occupant_dofs());
    driven_response(mech, &free, &[(DOF_BOUNCE, 1.0)], omega)
        .map(|x| x[0])
        .unwrap_or(Complex64::new(f64::NAN, 0.0))
}

/// The responses of an occupant description at `f_hz`.
pub fn point_response(mech: &MechanicalMatrices, f_hz: f64) -> PointResponse {
    let omega = std::f64::consts::TAU * f_hz;
    let (am, stht) = rigid_seat_response(mech, f_hz);
    PointResponse {
        f_hz,
        apparent_mass: am,
        impedance: am * Complex64::new(0.0, omega),
        stht,
        floor_to_seat: floor_to_seat(mech, f_hz),
    }
}

/// A resonance peak: the largest value of a response's modulus strictly inside the
/// frequency range, located by a parabola through the three grid points around it (in ln f).
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct Peak {
    /// Peak frequency, Hz.
    pub freq_hz: f64,
    /// Peak modulus (unit of the response).
    pub value: f64,
}

/// The peak of `ys` over the log-spaced `fs`: None when the largest value lies at either
/// end of the range (the response rises beyond it or falls from its start: no resonance
/// inside 0.5–20 Hz).
pub fn find_peak(fs: &[f64], ys: &[f64]) -> Option<Peak> {
    let (i, _) = ys
        .iter()
        .enumerate()
        .filter(|(_, y)| y.is_finite())
        .max_by(|a, b| a.1.total_cmp(b.1))?;
    if i == 0 || i + 1 >= ys.len() {
        return None;
    }
    let (x0, x1, x2) = (fs[i - 1].ln(), fs[i].ln(), fs[i + 1].ln());
    let (y0, y1, y2) = (ys[i - 1], ys[i], ys[i + 1]);
    // Vertex of the parabola through three points (equal spacing h in ln f).
    let h = 0.5 * (x2 - x0);
    let den = y0 - 2.0 * y1 + y2;
    let (x, y) = if den < 0.0 {
        let t = 0.5 * (y0 - y2) / den;
        (x1 + t * h, y1 - 0.25 * (y0 - y2) * t)
    } else {
        (x1, y1)
    };
    Some(Peak {
        freq_hz: x.exp(),
        value: y,
    })
}

/// Deviation of a response from a reference at one 1/3-octave frequency.
#[derive(Clone, Debug, Serialize)]
pub struct DeviationPoint {
    /// Exact 1/3-octave centre, Hz.
    pub freq_hz: f64,
    /// Model modulus.
    pub model: f64,
    /// Reference modulus.
    pub reference: f64,
    /// Model phase, degrees.
    pub model_phase_deg: f64,
    /// Reference phase, degrees.
    pub reference_phase_deg: f64,
}

/// How far one response lies from one reference over its 1/3-octave frequencies.
#[derive(Clone, Debug, Serialize)]
pub struct Deviation {
    /// Response compared, e.g. "stht".
    pub response: String,
    /// Reference, e.g. "ISO 5982:2001 mean (Annex C fit)".
    pub reference: String,
    /// Largest |model − reference| of the moduli.
    pub worst_modulus: f64,
    /// Where it occurs, Hz.
    pub worst_modulus_at_hz: f64,
    /// Largest |phase difference| (wrapped to ±180°), degrees.
    pub worst_phase_deg: f64,
    /// Where it occurs, Hz.
    pub worst_phase_at_hz: f64,
    /// Every frequency.
    pub points: Vec<DeviationPoint>,
}

impl Deviation {
    /// Compares `model` with `reference` (complex functions of f in Hz) at the exact
    /// 1/3-octave centres of `lo_hz`–`hi_hz`.
    pub fn over_third_octaves(
        response: &str,
        reference_name: &str,
        lo_hz: f64,
        hi_hz: f64,
        model: impl Fn(f64) -> Complex64,
        reference: impl Fn(f64) -> Complex64,
    ) -> Self {
        let points: Vec<DeviationPoint> = third_octave_centres(lo_hz, hi_hz)
            .into_iter()
            .map(|f| {
                let (m, r) = (model(f), reference(f));
                DeviationPoint {
                    freq_hz: f,
                    model: m.norm(),
                    reference: r.norm(),
                    model_phase_deg: m.arg().to_degrees(),
                    reference_phase_deg: r.arg().to_degrees(),
                }
            })
            .collect();
        let worst = |g: &dyn Fn(&DeviationPoint) -> f64| {
            points
                .iter()
                .map(|p| (g(p), p.freq_hz))
                .fold((0.0, f64::NAN), |a, b| if b.0 > a.0 { b } else { a })
        };
        let (wm, wm_at) = worst(&|p| (p.model - p.reference).abs());
        let (wp, wp_at) = worst(&|p| wrap_deg(p.model_phase_deg - p.reference_phase_deg).abs());
        Deviation {
            response: response.into(),
            reference: reference_name.into(),
            worst_modulus: wm,
            worst_modulus_at_hz: wm_at,
            worst_phase_deg: wp,
            worst_phase_at_hz: wp_at,
            points,
        }
    }
}

/// An angle wrapped to (−180°, 180°].
pub fn wrap_deg(x: f64) -> f64 {
    let y = (x + 180.0).rem_euclid(360.0) - 180.0;
    if y == -180.0 {
        180.0
    } else {
        y
    }
}

/// Static deflection of one link under gravity (the whole vehicle on its tyres).
#[derive(Clone, Debug, Serialize)]
pub struct LinkDeflection {
    /// Link name.
    pub name: String,
    /// Stiffness, N/m.
    pub k: f64,
    /// Mass it carries, kg.
    pub carried_mass_kg: f64,
    /// Compression, m.
    pub static_deflection_m: f64,
    /// Whether the link belongs to the occupant or the seat (the links item 3's 3 cm limit
    /// is about; the suspension and tyres are the car's and keep their printed values).
    pub occupant_or_seat: bool,
}

/// Everything `ridesweep biodynamics` reports.
#[derive(Clone, Debug, Serialize)]
pub struct BiodynamicsSummary {
    /// Occupant mass, kg.
    pub occupant_mass_kg: f64,
    /// Apparent mass modulus at 0.5 Hz, kg (the normalisation).
    pub apparent_mass_at_0_5hz_kg: f64,
    /// Peak of the apparent mass modulus, kg.
    pub apparent_mass_peak: Option<Peak>,
    /// Peak of the normalised apparent mass.
    pub normalised_apparent_mass_peak: Option<Peak>,
    /// Peak of the driving-point impedance modulus, N·s/m.
    pub impedance_peak: Option<Peak>,
    /// Peak of the seat-to-head transmissibility.
    pub stht_peak: Option<Peak>,
    /// Peak of the floor-to-seat transmissibility (with the cushion).
    pub floor_to_seat_peak: Option<Peak>,
    /// Undamped modes of the occupant on a rigid seat, with effective-mass fractions.
    pub rigid_seat_modes: Vec<OccupantMode>,
    /// Largest downward static displacement of a segment relative to a rigid seat, m.
    pub rigid_seat_sag_m: f64,
    /// The segment that sags most.
    pub rigid_seat_sag_segment: String,
    /// Downward static displacement of the occupant's centre of mass on a rigid seat, m.
    pub rigid_seat_mass_centre_sag_m: f64,
    /// Static deflection of every link of the full model.
    pub links: Vec<LinkDeflection>,
    /// Largest static deflection of an occupant or seat link, m.
    pub max_occupant_seat_deflection_m: f64,
    /// Deviations from the references over their 1/3-octave frequencies.
    pub deviations: Vec<Deviation>,
}

/// Responses over the frequency grid plus the summary.
#[derive(Clone, Debug)]
pub struct Biodynamics {
    /// Per frequency.
    pub points: Vec<PointResponse>,
    /// Peaks, deflections, deviations.
    pub summary: BiodynamicsSummary,
}

/// Names of the reference curves as reports print them.
pub const ISO5982_NAME: &str = "ISO 5982:2001 mean STHT (Annex C fit)";
/// Name of the Fairley & Griffin reference.
pub const FG_NAME: &str = "Fairley & Griffin 1989 mean normalised apparent mass";

/// Static displacement of the occupant's segments relative to a rigid seat under gravity:
/// K_oo q = −M g (m, negative down).
pub fn rigid_seat_static(mech: &MechanicalMatrices) -> Vec<f64> {
    let occ = occupant_dofs();
    let n = occ.len();
    let k = DMatrix::from_fn(n, n, |a, b| mech.k[(occ[a], occ[b])]);
    let f = DVector::from_fn(n, |a, _| -mech.m[occ[a]] * G);
    k.lu()
        .solve(&f)
        .map(|q| q.iter().copied().collect())
        .unwrap_or_else(|| vec![f64::NAN; n])
}

/// Computes every biodynamic response of `desc` over [`F_RANGE_HZ`].
pub fn biodynamics(desc: &ModelDescription) -> Biodynamics {
    let mech = mechanical_matrices(desc);
    let fs = log_frequencies(F_RANGE_HZ.0, F_RANGE_HZ.1, POINTS);
    let points: Vec<PointResponse> = fs.iter().map(|&f| point_response(&mech, f)).collect();
    let m0 = point_response(&mech, NORMALISE_AT_HZ).apparent_mass.norm();
    let col = |g: &dyn Fn(&PointResponse) -> f64| points.iter().map(g).collect::<Vec<f64>>();
    let am = col(&|p| p.apparent_mass.norm());
    let nam: Vec<f64> = am.iter().map(|v| v / m0).collect();

    let sanity = sanity_report(desc);
    let occupant_links = |name: &str| {
        name == "seat" || name == "torso_thoracic_k159" || DOF_NAMES[DOF_PELVIS..].contains(&name)
    };
    let links: Vec<LinkDeflection> = sanity
        .links
        .iter()
        .map(|l| LinkDeflection {
            name: l.name.clone(),
            k: l.k,
            carried_mass_kg: l.carried_mass_kg,
            static_deflection_m: l.static_deflection_m,
            occupant_or_seat: occupant_links(&l.name),
        })
        .collect();
    let max_occ = links
        .iter()
        .filter(|l| l.occupant_or_seat)
        .map(|l| l.static_deflection_m.abs())
        .fold(0.0, f64::max);
    let sag = rigid_seat_static(&mech);
    let (si, s) = sag
        .iter()
        .enumerate()
        .map(|(i, &q)| (i, -q))
        .fold((0, f64::NEG_INFINITY), |a, b| if b.1 > a.1 { b } else { a });

    let stht_at = |f: f64| point_response(&mech, f).stht;
    let nam_at = |f: f64| point_response(&mech, f).apparent_mass / m0;
    let deviations = vec![
        Deviation::over_third_octaves(
            "stht",
            ISO5982_NAME,
            F_RANGE_HZ.0,
            F_RANGE_HZ.1,
            stht_at,
            iso5982_stht,
        ),
        Deviation::over_third_octaves(
            "normalised_apparent_mass",
            FG_NAME,
            F_RANGE_HZ.0,
            F_RANGE_HZ.1,
            nam_at,
            fairley_griffin_am,
        ),
    ];
    let summary = BiodynamicsSummary {
        occupant_mass_kg: occupant_dofs().iter().map(|&i| mech.m[i]).sum(),
        apparent_mass_at_0_5hz_kg: m0,
        apparent_mass_peak: find_peak(&fs, &am),
        normalised_apparent_mass_peak: find_peak(&fs, &nam),
        impedance_peak: find_peak(&fs, &col(&|p| p.impedance.norm())),
        stht_peak: find_peak(&fs, &col(&|p| p.stht.norm())),
        floor_to_seat_peak: find_peak(&fs, &col(&|p| p.floor_to_seat.norm())),
        rigid_seat_modes: occupant_resonance(&mech).modes,
        rigid_seat_sag_m: s,
        rigid_seat_sag_segment: DOF_NAMES[DOF_PELVIS + si].to_string(),
        rigid_seat_mass_centre_sag_m: -occupant_dofs()
            .iter()
            .zip(&sag)
            .map(|(&i, q)| mech.m[i] * q)
            .sum::<f64>()
            / occupant_dofs().iter().map(|&i| mech.m[i]).sum::<f64>(),
        links,
        max_occupant_seat_deflection_m: max_occ,
        deviations,
    };
    Biodynamics { points, summary }
}

impl BiodynamicsSummary {
    /// The deviation record of `response` ("stht" or "normalised_apparent_mass").
    pub fn deviation(&self, response: &str) -> Option<&Deviation> {
        self.deviations.iter().find(|d| d.response == response)
    }

    /// The readable text form.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        self.peaks_text(&mut s);
        self.deviations_text(&mut s);
        self.static_sag_text(&mut s);
        self.modes_text(&mut s);
        s
    }

    /// The occupant's mass and the responses' peaks, rigid seat and with the cushion.
    fn peaks_text(&self, s: &mut String) {
        use std::fmt::Write;
        let pk = |p: &Option<Peak>, unit: &str| match p {
            Some(p) => format!("{:.3} {unit} at {:.2} Hz", p.value, p.freq_hz),
            None => "no peak inside 0.5–20 Hz (largest value at an end of the range)".into(),
        };
        let _ = writeln!(
            s,
            "Occupant {:.2} kg; apparent mass at 0.5 Hz {:.2} kg",
            self.occupant_mass_kg, self.apparent_mass_at_0_5hz_kg
        );
        let _ = writeln!(s, "Rigid seat, driven at the pelvis–seat interface:");
        let _ = writeln!(
            s,
            "  apparent mass peak            {}",
            pk(&self.apparent_mass_peak, "kg")
        );
        let _ = writeln!(
            s,
            "  normalised apparent mass peak {}",
            pk(&self.normalised_apparent_mass_peak, "(-)")
        );
        let _ = writeln!(
            s,
            "  driving-point impedance peak  {}",
            pk(&self.impedance_peak, "N·s/m")
        );
        let _ = writeln!(
            s,
            "  seat-to-head transmissibility {}",
            pk(&self.stht_peak, "(-)")
        );
        let _ = writeln!(s, "With the seat cushion, driven at the floor:");
        let _ = writeln!(
            s,
            "  floor-to-seat transmissibility {}",
            pk(&self.floor_to_seat_peak, "(-)")
        );
    }

    /// The worst deviations from each reference.
    fn deviations_text(&self, s: &mut String) {
        use std::fmt::Write;
        for d in &self.deviations {
            let _ = writeln!(
                s,
                "{} vs {}: worst |Δmodulus| {:.3} at {:.2} Hz, worst |Δphase| {:.1}° at {:.2} Hz",
                d.response,
                d.reference,
                d.worst_modulus,
                d.worst_modulus_at_hz,
                d.worst_phase_deg,
                d.worst_phase_at_hz
            );
        }
    }

    /// The static sag on a rigid seat and each link's load and deflection.
    fn static_sag_text(&self, s: &mut String) {
        use std::fmt::Write;
        let _ = writeln!(
            s,
            "Static sag on a rigid seat: {:.4} m at most ({}), {:.4} m of the centre of mass; \
             largest occupant/seat link deflection {:.4} m",
            self.rigid_seat_sag_m,
            self.rigid_seat_sag_segment,
            self.rigid_seat_mass_centre_sag_m,
            self.max_occupant_seat_deflection_m
        );
        let _ = writeln!(
            s,
            "  {:<20} {:>11} {:>13} {:>10}",
            "link", "k (N/m)", "carries (kg)", "δ (m)"
        );
        for l in &self.links {
            let _ = writeln!(
                s,
                "  {:<20} {:>11.1} {:>13.2} {:>10.4}{}",
                l.name,
                l.k,
                l.carried_mass_kg,
                l.static_deflection_m,
                if l.occupant_or_seat { "" } else { "  (car)" }
            );
        }
    }

    /// The occupant modes on a rigid seat.
    fn modes_text(&self, s: &mut String) {
        use std::fmt::Write;
        let _ = writeln!(
            s,
            "Occupant modes on a rigid seat (Hz, effective-mass share):"
        );
        for m in &self.rigid_seat_modes {
            let _ = writeln!(
                s,
                "  {:>8.3} Hz  {:>6.3}",
                m.freq_hz, m.effective_mass_fraction
            );
        }
    }
}

/// Compression (m, positive when compressed) of every occupant link (the 11 segment links and
/// k159) under gravity with the seat held still: the same as in the whole vehicle, because
/// the occupant's only support is the seat.
pub fn rigid_seat_link_deflections(
    desc: &ModelDescription,
    mech: &MechanicalMatrices,
) -> Vec<(String, f64)> {
    use crate::model::Point;
    let q = rigid_seat_static(mech);
    let z = |p: Point| match p {
        Point::Dof(i) if i >= DOF_PELVIS => q[i - DOF_PELVIS],
        _ => 0.0,
    };
    desc.links
        .iter()
        .filter(|l| matches!(l.upper, Point::Dof(i) if i >= DOF_PELVIS))
        .map(|l| (l.name.clone(), z(l.lower) - z(l.upper)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_peak_at_either_end_is_no_peak_and_an_inner_one_is_refined() {
        let fs = log_frequencies(0.5, 20.0, 200);
        let falling: Vec<f64> = fs.iter().map(|f| 1.0 / f).collect();
        assert_eq!(find_peak(&fs, &falling), None);
        let rising: Vec<f64> = fs.to_vec();
        assert_eq!(find_peak(&fs, &rising), None);
        // A parabola in ln f with its vertex between grid points: found exactly.
        let (x0, top) = (4.37f64.ln(), 1.5);
        let ys: Vec<f64> = fs.iter().map(|f| top - (f.ln() - x0).powi(2)).collect();
        let p = find_peak(&fs, &ys).unwrap();
        assert!((p.freq_hz - 4.37).abs() < 1e-9, "{p:?}");
        assert!((p.value - top).abs() < 1e-12, "{p:?}");
    }

    #[test]
    fn phases_wrap_to_plus_minus_180_degrees() {
        assert_eq!(wrap_deg(190.0), -170.0);
        assert_eq!(wrap_deg(-190.0), 170.0);
        assert_eq!(wrap_deg(180.0), 180.0);
        assert_eq!(wrap_deg(-180.0), 180.0);
        assert!((wrap_deg(-35.5) + 35.5).abs() < 1e-12);
    }
}
