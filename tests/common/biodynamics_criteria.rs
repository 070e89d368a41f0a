//! Issue 8 item 3, each criterion checked on its own value (shared by
//! `tests/physics/biodynamics.rs` and `tests/physics/calibrate.rs`). The numbers are the issue's.
#![allow(dead_code)]

use ridesweep::analysis::biodynamics::biodynamics;
use ridesweep::analysis::modal_report;
use ridesweep::config::ModelConfig;
use ridesweep::model::{ControlParams, ModelDescription};

/// Every violated criterion, one line each (empty: all hold).
pub fn item3_failures(m: &ModelConfig) -> Vec<String> {
    let desc = ModelDescription::from_config(m);
    let s = biodynamics(&desc).summary;
    let mut fails = Vec::new();
    let stht = s.deviation("stht").expect("stht deviation");
    for p in stht.points.iter().filter(|p| p.freq_hz <= 16.5) {
        if (p.model - p.reference).abs() > 0.15 {
            fails.push(format!(
                "STHT {:.3} vs ISO 5982 {:.3} at {:.2} Hz (beyond ±0.15)",
                p.model, p.reference, p.freq_hz
            ));
        }
    }
    match s.stht_peak {
        Some(p) if (4.0..=5.5).contains(&p.freq_hz) => {}
        other => fails.push(format!("STHT peak {other:?} not within 4–5.5 Hz")),
    }
    match s.normalised_apparent_mass_peak {
        Some(p) if (4.0..=6.0).contains(&p.freq_hz) && (1.3..=1.8).contains(&p.value) => {}
        other => fails.push(format!(
            "normalised apparent mass peak {other:?} not 1.3–1.8 within 4–6 Hz"
        )),
    }
    for l in s.links.iter().filter(|l| l.occupant_or_seat) {
        if l.static_deflection_m.abs() >= 0.03 {
            fails.push(format!(
                "{}: static deflection {:.4} m ≥ 3 cm",
                l.name, l.static_deflection_m
            ));
        }
    }
    match s.floor_to_seat_peak {
        Some(p) if (3.5..=5.0).contains(&p.freq_hz) && (1.5..=2.5).contains(&p.value) => {}
        other => fails.push(format!(
            "floor-to-seat peak {other:?} not 1.5–2.5 within 3.5–5 Hz"
        )),
    }
    // Vehicle modes: body bounce ≈ 1.2 Hz (it drops to ≈ 1.14 Hz because the occupant now
    // rides with the body below the seat's resonance: ±0.1 Hz), wheels ≈ 9.5 Hz.
    let r = modal_report(&desc, &ControlParams::passive()).unwrap();
    let bounce = r
        .modes
        .iter()
        .find(|m| m.dominant == "body_bounce")
        .map(|m| m.freq_hz);
    if !bounce.is_some_and(|f| (1.1..=1.3).contains(&f)) {
        fails.push(format!(
            "body bounce mode {bounce:?} Hz not ≈ 1.2 Hz (1.1–1.3)"
        ));
    }
    for w in ["wheel_1", "wheel_2"] {
        let f = r.modes.iter().find(|m| m.dominant == w).map(|m| m.freq_hz);
        if !f.is_some_and(|f| (9.4..=9.7).contains(&f)) {
            fails.push(format!("{w} mode {f:?} Hz not ≈ 9.5 Hz"));
        }
    }
    fails
}
