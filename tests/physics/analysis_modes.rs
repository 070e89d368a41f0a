//! Modes, eigenvalues, the RK4 limit and the sanity report on configs/paper.toml, against
//! the figures of shared/spec/model.md and hand calculations.

use nalgebra::{DMatrix, DVector};
use ridesweep::analysis::mechanics::MechanicalMatrices;
use ridesweep::analysis::modal_report;
use ridesweep::analysis::modes::undamped_modes;
use ridesweep::config::load_config;
use ridesweep::sim::Scenario;

fn paper() -> Scenario {
    let cfg = load_config(std::path::Path::new("configs/paper.toml")).expect("paper config");
    Scenario::new(cfg).expect("scenario")
}

#[test]
fn body_and_front_wheel_modes_match_model_md() {
    let s = paper();
    let r = modal_report(&s.model, &s.base_control()).unwrap();
    for m in &r.modes {
        println!(
            "{:>8.4} Hz  ζ {:>7.4}  {}",
            m.freq_hz, m.damping_ratio, m.dominant
        );
    }
    // model.md: undamped 1.21–1.24 Hz (body) and 9.53–9.54 Hz (front wheels).
    let find = |dof: &str| {
        r.modes
            .iter()
            .find(|m| m.dominant == dof)
            .unwrap_or_else(|| panic!("no mode dominated by {dof}"))
            .freq_hz
    };
    let bounce = find("body_bounce");
    assert!(
        (1.20..=1.25).contains(&bounce),
        "body bounce mode {bounce} Hz"
    );
    let in_body_band = r
        .modes
        .iter()
        .filter(|m| (1.20..=1.25).contains(&m.freq_hz))
        .count();
    assert!(
        in_body_band >= 2,
        "model.md lists 1.21 and 1.24 Hz: found {in_body_band}"
    );
    for w in ["wheel_1", "wheel_2"] {
        let f = find(w);
        assert!((9.52..=9.55).contains(&f), "{w} mode {f} Hz");
    }
    // The front-wheel modes are lightly damped (suspension damper only, no tyre damping).
    let wheel1 = r.modes.iter().find(|m| m.dominant == "wheel_1").unwrap();
    assert!(
        (0.15..0.4).contains(&wheel1.damping_ratio),
        "{}",
        wheel1.damping_ratio
    );
}

#[test]
fn fastest_eigenvalue_and_rk4_limit() {
    let s = paper();
    let r = modal_report(&s.model, &s.base_control()).unwrap();
    // model.md: fastest eigenvalue about 7.4e3 1/s, RK4 limit about 0.37 ms.
    assert!(
        (7.3e3..7.5e3).contains(&r.fastest_eigenvalue_per_s),
        "{}",
        r.fastest_eigenvalue_per_s
    );
    assert!(
        (3.6e-4..3.8e-4).contains(&r.rk4_dt_limit_s),
        "{}",
        r.rk4_dt_limit_s
    );
    // The fastest pole is real (an overdamped spine link), so the limit is the textbook
    // 2.7853/|λ| on the negative real axis.
    let fastest = r.eigenvalues.last().unwrap();
    assert!(
        fastest.im.abs() < 1e-6 * fastest.abs,
        "fastest pole {fastest:?}"
    );
    let textbook = 2.785_293_563 / r.fastest_eigenvalue_per_s;
    assert!((r.rk4_dt_limit_s / textbook - 1.0).abs() < 1e-6);
    // The paper config's step 2.5e-4 s is below it; the scenario agrees with us.
    assert!((s.step_limit(&s.base_control()).unwrap() - r.rk4_dt_limit_s).abs() < 1e-12);
    assert!(r.unstable.is_empty(), "passive model must be stable");
    assert!(r.eigenvalues.iter().all(|e| e.re < 0.0));
}

#[test]
fn sliding_mode_loop_at_tau_0_01_is_flagged_unstable() {
    let s = paper();
    let mut c = s.base_control();
    c.active = true;
    assert_eq!(c.tau, 0.01);
    let r = modal_report(&s.model, &c).unwrap();
    assert!(!r.unstable.is_empty(), "expected an unstable pole");
    let worst = r
        .unstable
        .iter()
        .max_by(|a, b| a.re.total_cmp(&b.re))
        .unwrap();
    println!("{}", worst.describe());
    assert!((0.5..0.75).contains(&worst.re), "{worst:?}");
    assert!((8.8..8.95).contains(&worst.freq_hz), "{worst:?}");
    assert_eq!(worst.dominant, "wheel_1");
    assert!(r.to_text().contains("UNSTABLE"));
}

#[test]
fn undamped_modes_of_a_two_mass_chain() {
    // ground –k1– m1 –k2– m2: det(K − ω²M) = 0 gives ω² in closed form; a wrong M^½
    // scaling or a transposed shape would not reproduce it.
    let (m1, m2, k1, k2) = (1.0, 2.0, 100.0, 50.0);
    let mech = MechanicalMatrices {
        m: DVector::from_vec(vec![m1, m2]),
        k: DMatrix::from_row_slice(2, 2, &[k1 + k2, -k2, -k2, k2]),
        c: DMatrix::from_row_slice(2, 2, &[0.2 * (k1 + k2), -0.2 * k2, -0.2 * k2, 0.2 * k2]),
    };
    let modes = undamped_modes(&mech);
    let (a, b, c) = (m1 * m2, -((k1 + k2) * m2 + k2 * m1), k1 * k2);
    let disc = (b * b - 4.0 * a * c).sqrt();
    let w2 = [(-b - disc) / (2.0 * a), (-b + disc) / (2.0 * a)];
    for (m, w2) in modes.iter().zip(w2) {
        let f = w2.sqrt() / std::f64::consts::TAU;
        assert!((m.freq_hz / f - 1.0).abs() < 1e-12, "{} vs {f}", m.freq_hz);
        // Stiffness-proportional damping C = 0.2 K: ζ = 0.2 ω / 2 exactly.
        assert!((m.damping_ratio - 0.1 * w2.sqrt()).abs() < 1e-9);
        // φᵀMφ = 1.
        let mass = m1 * m.shape[0].powi(2) + m2 * m.shape[1].powi(2);
        assert!((mass - 1.0).abs() < 1e-12);
    }
}

#[test]
fn sanity_report_matches_hand_load_paths() {
    let s = paper();
    let r = modal_report(&s.model, &s.base_control()).unwrap().sanity;
    let g = ridesweep::analysis::sanity::G;
    let cfg = &s.config.model;
    let occupant: f64 = cfg.m_body.iter().sum();
    let link = |name: &str| r.links.iter().find(|l| l.name == name).unwrap();
    // The seat spring carries the seat and the whole occupant; the pelvis link the occupant.
    let seat = link("seat");
    assert!((seat.carried_mass_kg - (cfg.m_seat + occupant)).abs() < 1e-6);
    let expect = (cfg.m_seat + occupant) * g / cfg.k_seat;
    assert!(
        (seat.static_deflection_m - expect).abs() < 1e-6 * expect,
        "{}",
        seat.static_deflection_m
    );
    assert!((2.3..2.4).contains(&seat.static_deflection_m));
    let pelvis = link("pelvis");
    assert!((pelvis.static_deflection_m - occupant * g / cfg.k_body[0]).abs() < 1e-5);
    // Link resonance sqrt(k/m)/2π and damping ratio c/(2 sqrt(k m)).
    let f = (cfg.k_seat / (cfg.m_seat + occupant)).sqrt() / std::f64::consts::TAU;
    assert!((seat.resonance_hz.unwrap() - f).abs() < 1e-9);
    // The head link carries the head only; the neck carries neck + head.
    assert!((link("head").carried_mass_kg - cfg.m_body[4]).abs() < 1e-6);
    assert!((link("neck").carried_mass_kg - cfg.m_body[3] - cfg.m_body[4]).abs() < 1e-6);
    // All four tyres together carry the whole car.
    let total: f64 = s
        .model
        .inertia
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != 1 && *i != 2)
        .map(|(_, m)| m)
        .sum();
    let tyres: f64 = (1..=4)
        .map(|i| link(&format!("tyre_{i}")).carried_mass_kg)
        .sum();
    assert!((tyres - total).abs() < 1e-6 * total, "{tyres} vs {total}");
    // The torso hangs on two links: k15 and k159 together carry torso + arms.
    let arms_torso = cfg.m_body[8] + cfg.m_body[9] + cfg.m_body[10];
    let both = link("torso").carried_mass_kg + link("torso_thoracic_k159").carried_mass_kg;
    assert!((both - arms_torso).abs() < 1e-6, "{both}");

    let flags = r.flags.join("\n");
    assert!(flags.contains("seat: static deflection"), "{flags}");
    assert!(flags.contains("seat: k = c = 500"), "{flags}");
    assert!(flags.contains("pelvis: k = c = 370.8"), "{flags}");
    assert!(
        flags.contains("torso (k = 52621") && flags.contains("possible swap"),
        "{flags}"
    );
    assert!(
        flags.contains("occupant on a rigid seat resonates at 0.3"),
        "{flags}"
    );
    assert!(r.occupant.principal_hz < 0.5 && r.occupant.principal_fraction > 0.9);
    // No false swap: the suspension/tyre pairs are shared and never flagged.
    assert!(!flags.contains("suspension_1 (k"));
}

#[test]
fn json_has_the_documented_keys() {
    let s = paper();
    let r = modal_report(&s.model, &s.base_control()).unwrap();
    let v = serde_json::to_value(&r).unwrap();
    for key in [
        "rk4_dt_limit_s",
        "fastest_eigenvalue_per_s",
        "unstable",
        "sanity",
        "modes",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    let m0 = &v["modes"][0];
    for key in ["freq_hz", "damping_ratio", "dominant"] {
        assert!(m0.get(key).is_some(), "missing modes[].{key}");
    }
    assert_eq!(v["modes"].as_array().unwrap().len(), 19);
}
