//! `ridesweep calibrate`: from the printed set to one that meets issue 8 item 3, the shipped
//! overlay is what the command produces, and the overlay loads.
//!
//! Cost: the whole calibration (coarse grid, three Levenberg–Marquardt starts for each
//! k15/k159 assignment, then the cushion) takes about 2.5 s in the debug test profile
//! (≈ 8600 residual evaluations).

use crate::common;
use crate::common::biodynamics_criteria;

use ridesweep::calibrate::{calibrate, Start, SwapChoice};
use ridesweep::config::load_config;

#[test]
fn calibration_from_the_printed_set_meets_item3_and_matches_the_shipped_overlay() {
    let printed = common::paper_config().model;
    let cal = calibrate(&printed, SwapChoice::Auto, Start::Grid);
    let fails = biodynamics_criteria::item3_failures(&cal.fitted);
    assert!(fails.is_empty(), "{fails:#?}");
    // Masses stay Qassem's.
    assert_eq!(cal.fitted.m_body, printed.m_body);
    assert_eq!(cal.fitted.m_seat, printed.m_seat);
    // Both assignments of k15/k159 were fitted and compared.
    assert_eq!(cal.assignments_tried.len(), 2);
    // The shipped overlay is this fit (deterministic), to the printed digits.
    let shipped = load_config(&common::repo().join("configs/occupant_calibrated.toml")).unwrap();
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-6 * b.abs().max(1.0);
    for i in 0..11 {
        assert!(
            close(shipped.model.k_body[i], cal.fitted.k_body[i]),
            "k_body[{i}]"
        );
        assert!(
            close(shipped.model.b_body[i], cal.fitted.b_body[i]),
            "b_body[{i}]"
        );
    }
    for (a, b) in [
        (shipped.model.k159, cal.fitted.k159),
        (shipped.model.b159, cal.fitted.b159),
        (shipped.model.k_seat, cal.fitted.k_seat),
        (shipped.model.b_seat, cal.fitted.b_seat),
    ] {
        assert!(close(a, b), "{a} vs {b}");
    }
    // The car is untouched.
    assert_eq!(shipped.model.k_susp, printed.k_susp);
    assert_eq!(shipped.model.m5, printed.m5);
}

#[test]
fn the_command_writes_a_loadable_overlay_and_refuses_to_overwrite() {
    let dir = tempfile::tempdir().unwrap();
    let out_path = dir.path().join("overlay.toml");
    let cfg = common::repo().join("configs/paper.toml");
    let args = [
        "calibrate",
        cfg.to_str().unwrap(),
        "--out",
        out_path.to_str().unwrap(),
    ];
    let out = common::ridesweep(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&out_path).unwrap();
    assert!(text.contains("base = \""), "{text}");
    // Every changed value carries a comment.
    for line in text.lines().filter(|l| !l.trim_start().starts_with('#')) {
        let t = line.trim();
        if t.is_empty()
            || t.starts_with('[')
            || t.starts_with("base")
            || t.ends_with('[')
            || t == "]"
        {
            continue;
        }
        assert!(t.contains('#'), "uncommented value: {t}");
    }
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("residuals per reference"), "{stdout}");
    let loaded = load_config(&out_path).expect("overlay loads");
    assert!(loaded.model.k_body[0] > 30_000.0);
    // A second run without --force leaves the file alone.
    std::fs::write(&out_path, "mine").unwrap();
    let out = common::ridesweep(&args);
    assert!(!out.status.success());
    assert_eq!(std::fs::read_to_string(&out_path).unwrap(), "mine");
}
