//! `ridesweep biodynamics`: the printed occupant as issue 8 describes it, every item-3
//! criterion on the shipped calibrated occupant, and the responses against closed-form
//! single-degree-of-freedom occupants built into the model description itself.

use crate::common;
use crate::common::biodynamics_criteria;

use num_complex::Complex64;
use ridesweep::analysis::biodynamics::{
    biodynamics, floor_to_seat, rigid_seat_response, rigid_seat_static, DOF_HEAD,
};
use ridesweep::analysis::biodynamics_refs::sdof_normalised;
use ridesweep::analysis::mechanical_matrices;
use ridesweep::config::load_config;
use ridesweep::model::description::{DOF_PELVIS, DOF_SEAT};
use ridesweep::model::{ModelDescription, Point};

#[test]
fn printed_occupant_has_no_stht_resonance_and_sags_2_4_m() {
    let out = common::ridesweep(&["biodynamics", "configs/paper.toml", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    // Either no peak inside 0.5–20 Hz (null) or one below 1 Hz.
    let peak = &v["stht_peak"];
    assert!(
        peak.is_null() || peak["freq_hz"].as_f64().unwrap() < 1.0,
        "STHT peak {peak}"
    );
    let pelvis = v["links"]
        .as_array()
        .unwrap()
        .iter()
        .find(|l| l["name"] == "pelvis")
        .expect("pelvis link");
    let sag = pelvis["static_deflection_m"].as_f64().unwrap();
    // 91.75 kg × 9.80665 m/s² / 370.8 N/m = 2.4265 m.
    assert!((sag - 2.4265).abs() < 1e-3, "pelvis link sag {sag} m");
    let seat = v["links"]
        .as_array()
        .unwrap()
        .iter()
        .find(|l| l["name"] == "seat")
        .unwrap();
    assert!((seat["static_deflection_m"].as_f64().unwrap() - 2.3487).abs() < 1e-3);
    // The worst STHT deviation from ISO 5982 is large (the printed occupant is a 0.3 Hz hammock).
    let dev = v["deviations"]
        .as_array()
        .unwrap()
        .iter()
        .find(|d| d["response"] == "stht")
        .unwrap();
    assert!(dev["worst_modulus"].as_f64().unwrap() > 1.0);
}

#[test]
fn calibrated_occupant_meets_every_item3_criterion() {
    let cfg = load_config(&common::repo().join("configs/occupant_calibrated.toml")).unwrap();
    let fails = biodynamics_criteria::item3_failures(&cfg.model);
    assert!(fails.is_empty(), "{fails:#?}");
    // And the printed set fails them (so the check can fail).
    assert!(biodynamics_criteria::item3_failures(&common::paper_config().model).len() > 5);
}

#[test]
fn calibrated_config_keeps_the_rk4_step_inside_its_limit() {
    let cfg = load_config(&common::repo().join("configs/occupant_calibrated.toml")).unwrap();
    let scn = ridesweep::sim::Scenario::new(cfg).unwrap();
    let mut ctrl = scn.base_control();
    for active in [false, true] {
        ctrl.active = active;
        let limit = scn.step_limit(&ctrl).unwrap();
        assert!(
            scn.dt < limit,
            "dt {} vs limit {limit} (active {active})",
            scn.dt
        );
    }
}

/// The paper's model with every segment hung directly on the seat (no chain) and k159 cut:
/// each segment is then a single degree of freedom on a rigid seat, whose transmissibility
/// (k + jωc)/(k − ω²m + jωc) and apparent mass are known in closed form.
fn sdof_occupant() -> (ModelDescription, Vec<(f64, f64, f64)>) {
    let mut desc = ModelDescription::from_config(&common::paper_config().model);
    let mut seg = Vec::new();
    for (j, l) in desc.links.iter_mut().enumerate() {
        if let Point::Dof(u) = l.upper {
            if u >= DOF_PELVIS && l.name != "torso_thoracic_k159" {
                l.lower = Point::Dof(DOF_SEAT);
                // Distinct natural frequencies 3–13 Hz and damping ratios 0.1–0.4.
                let m = desc.inertia[u];
                let i = (u - DOF_PELVIS) as f64;
                let wn = std::f64::consts::TAU * (3.0 + i);
                l.k = m * wn * wn;
                l.c = 2.0 * (0.1 + 0.03 * i) * m * wn;
                seg.push((m, l.k, l.c));
                let _ = j;
            }
        }
        if l.name == "torso_thoracic_k159" {
            l.k = 0.0;
            l.c = 0.0;
        }
    }
    (desc, seg)
}

fn sdof_t(m: f64, k: f64, c: f64, w: f64) -> Complex64 {
    let kc = Complex64::new(k, w * c);
    kc / (kc - m * w * w)
}

#[test]
fn responses_match_closed_form_single_degree_of_freedom_occupants() {
    let (desc, seg) = sdof_occupant();
    let mech = mechanical_matrices(&desc);
    let m6 = desc.inertia[DOF_SEAT];
    let seat = &desc.links[desc.link_index("seat").unwrap()];
    let (k6, c6) = (seat.k, seat.c);
    for f in [0.5, 1.0, 2.7, 4.4, 5.0, 8.0, 13.0, 20.0] {
        let w = std::f64::consts::TAU * f;
        let (am, stht) = rigid_seat_response(&mech, f);
        let am_exact: Complex64 = seg.iter().map(|&(m, k, c)| sdof_t(m, k, c, w) * m).sum();
        let (mh, kh, ch) = seg[DOF_HEAD - DOF_PELVIS];
        let stht_exact = sdof_t(mh, kh, ch, w);
        assert!(
            (am - am_exact).norm() < 1e-6 * am_exact.norm(),
            "{f} Hz: {am} vs {am_exact}"
        );
        assert!(
            (stht - stht_exact).norm() < 1e-6,
            "{f} Hz: {stht} vs {stht_exact}"
        );
        // Seat mass on the cushion, loaded by the occupant's apparent mass.
        let kc = Complex64::new(k6, w * c6);
        let fts_exact = kc / (kc - w * w * m6 - w * w * am_exact);
        let fts = floor_to_seat(&mech, f);
        assert!(
            (fts - fts_exact).norm() < 1e-6 * fts_exact.norm(),
            "{f} Hz: {fts} vs {fts_exact}"
        );
    }
    // The same SDOF expression is the references' normalised form.
    let (m, k, c) = seg[0];
    let wn = (k / m).sqrt();
    let zeta = c / (2.0 * m * wn);
    let f = 3.7;
    let t = sdof_t(m, k, c, std::f64::consts::TAU * f);
    assert!((t - sdof_normalised(f, wn / std::f64::consts::TAU, zeta)).norm() < 1e-12);
    // Static sag of each SDOF segment on a rigid seat: m g / k.
    let q = rigid_seat_static(&mech);
    for (i, &(m, k, _)) in seg.iter().enumerate() {
        let exact = -m * 9.80665 / k;
        assert!(
            (q[i] - exact).abs() < 1e-9 + 1e-6 * exact.abs(),
            "segment {i}: {} vs {exact}",
            q[i]
        );
    }
}

#[test]
fn a_pure_sdof_occupant_shows_the_fairley_griffin_peak() {
    // Fairley & Griffin's fit is an SDOF with f_n = 5 Hz, ζ = 0.475: an occupant whose only
    // mass is the pelvis (others made negligible) must reproduce its peak 1.50 near 4.4 Hz.
    let (mut desc, _) = sdof_occupant();
    let mp = desc.inertia[DOF_PELVIS];
    let wn = std::f64::consts::TAU * 5.0;
    for l in desc.links.iter_mut() {
        if l.name == "pelvis" {
            l.k = mp * wn * wn;
            l.c = 2.0 * 0.475 * mp * wn;
        }
    }
    for i in DOF_PELVIS + 1..ridesweep::model::N_DOF {
        desc.inertia[i] *= 1e-6;
    }
    let s = biodynamics(&desc).summary;
    let p = s.normalised_apparent_mass_peak.expect("a peak");
    assert!((p.freq_hz - 4.4).abs() < 0.15, "{p:?}");
    assert!((p.value - 1.50).abs() < 0.02, "{p:?}");
    let d = s.deviation("normalised_apparent_mass").unwrap();
    // Not zero: the model is normalised by its 0.5 Hz modulus (|T(0.5 Hz)| = 1.011 for this
    // SDOF), the fit by its static value, so the curves differ by about 1 % of the modulus.
    assert!(d.worst_modulus < 0.02, "{}", d.worst_modulus);
    assert!(d.worst_modulus > 0.005, "{}", d.worst_modulus);
}

#[test]
fn a_non_empty_out_folder_is_refused_and_force_overwrites_only_its_files() {
    let dir = tempfile::tempdir().unwrap();
    let other = dir.path().join("notes.txt");
    std::fs::write(&other, "mine").unwrap();
    let d = dir.path().to_str().unwrap();
    let out = common::ridesweep(&["biodynamics", "configs/paper.toml", "--out", d]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--force"));
    assert!(!dir.path().join("responses.csv").exists());
    let out = common::ridesweep(&["biodynamics", "configs/paper.toml", "--out", d, "--force"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(std::fs::read_to_string(&other).unwrap(), "mine");
    for f in [
        "responses.csv",
        "biodynamics.json",
        "stht.svg",
        "floor_to_seat.svg",
    ] {
        assert!(dir.path().join(f).exists(), "{f}");
    }
    let csv = std::fs::read_to_string(dir.path().join("responses.csv")).unwrap();
    assert_eq!(csv.lines().count(), 401, "header + 400 frequencies");
}
