//! Acceptance: the assessments (issue 3): the older ISO 2631 fatigue-decreased proficiency
//! boundary, the health caution zone, comfort, motion sickness, validity of the basic method,
//! and overriding the limits.

use ridesweep::iso2631::assess::{comfort_categories, fdp_boundary};
use ridesweep::iso2631::{
    comfort_label, fdp_allowed_exposure, health_zone, health_zone_vdv, motion_sickness_percent,
    AssessmentLimits, BasicMethodValidity, FdpCriterion, FdpRange, HealthZone, BAND_NOMINAL_HZ,
    NUM_BANDS,
};

const FDP: FdpCriterion = FdpCriterion::FatigueDecreasedProficiency;

fn band(f: f64) -> usize {
    BAND_NOMINAL_HZ.iter().position(|&b| b == f).unwrap()
}

fn spectrum(pairs: &[(f64, f64)]) -> [f64; NUM_BANDS] {
    let mut s = [0.0; NUM_BANDS];
    for &(f, a) in pairs {
        s[band(f)] = a;
    }
    s
}

#[test]
fn fdp_8h_column_is_the_standards() {
    let l = AssessmentLimits::default();
    // The remembered 8 h column of ISO 2631:1978 Table 1 (z axis), 1 … 80 Hz.
    let expected = [
        0.63, 0.56, 0.50, 0.45, 0.40, 0.355, 0.315, 0.315, 0.315, 0.315, 0.40, 0.50, 0.63, 0.80,
        1.00, 1.25, 1.60, 2.00, 2.50, 3.15,
    ];
    for (i, e) in expected.iter().enumerate() {
        let v = fdp_boundary(i, 6, FDP, &l);
        assert!(
            (v - e).abs() < 1e-9,
            "{} Hz: {v} vs {e}",
            BAND_NOMINAL_HZ[i]
        );
    }
    // 24 h, 1 Hz and 80 Hz: 0.28 and 1.40.
    assert!((fdp_boundary(0, 8, FDP, &l) - 0.28).abs() < 1e-9);
    assert!((fdp_boundary(19, 8, FDP, &l) - 1.40).abs() < 1e-9);
}

#[test]
fn flat_spectrum_at_the_8h_limit_gives_8h() {
    let l = AssessmentLimits::default();
    let s = spectrum(&[(4.0, 0.315), (5.0, 0.315), (6.3, 0.315), (8.0, 0.315)]);
    let r = fdp_allowed_exposure(&s, FDP, &l);
    assert!((r.allowed_hours - 8.0).abs() < 1e-9, "{r:?}");
    assert_eq!(r.range, FdpRange::Within);
    assert_eq!(r.limiting_band_hz, Some(4.0), "ties go to the lowest band");
    // Exposure limit (×2) and reduced comfort (÷3.15) at their own 8 h levels.
    let s2 = spectrum(&[(5.0, 0.63)]);
    let r2 = fdp_allowed_exposure(&s2, FdpCriterion::ExposureLimit, &l);
    assert!((r2.allowed_hours - 8.0).abs() < 1e-9, "{r2:?}");
    let s3 = spectrum(&[(5.0, 0.1)]);
    let r3 = fdp_allowed_exposure(&s3, FdpCriterion::ReducedComfort, &l);
    assert!((r3.allowed_hours - 8.0).abs() < 1e-9, "{r3:?}");
    // A flat spectrum at the 1 h value reads 1 h, at 2.5 h 2.5 h.
    for (a, h) in [(1.18, 1.0), (0.71, 2.5), (0.212, 16.0)] {
        let r = fdp_allowed_exposure(&spectrum(&[(6.3, a)]), FDP, &l);
        assert!((r.allowed_hours - h).abs() < 1e-9, "{a}: {r:?}");
    }
}

#[test]
fn limiting_band_of_shaped_spectra() {
    let l = AssessmentLimits::default();
    // Hand-computed, log–log between the table's columns (R40-rounded boundaries):
    // 1 Hz 0.3 → 22.44 h (16 h 0.425, 24 h 0.28); 2 Hz 0.6 → 5.415 h (4 h 0.75, 8 h 0.45);
    // 6.3 Hz 0.2 → 16.94 h; 31.5 Hz 1.0 → 11.95 h (8 h 1.25, 16 h 0.85). The 2 Hz band limits.
    let s = spectrum(&[(1.0, 0.3), (2.0, 0.6), (6.3, 0.2), (31.5, 1.0)]);
    let r = fdp_allowed_exposure(&s, FDP, &l);
    assert_eq!(r.limiting_band_hz, Some(2.0), "{r:?}");
    assert!((r.allowed_hours - 5.4145).abs() < 1e-3, "{r:?}");
    // 5 Hz 0.3 → 8.713 h against 63 Hz 2.4 → 8.609 h (8 h 2.5, 16 h 1.7): the 63 Hz band
    // limits, though its rms is 8× larger, because the boundary rises ∝ f above 8 Hz.
    let s = spectrum(&[(5.0, 0.3), (63.0, 2.4)]);
    let r = fdp_allowed_exposure(&s, FDP, &l);
    assert_eq!(r.limiting_band_hz, Some(63.0), "{r:?}");
    assert!((r.allowed_hours - 8.609).abs() < 1e-3, "{r:?}");
    // Without the 63 Hz band the 5 Hz one limits.
    let r = fdp_allowed_exposure(&spectrum(&[(5.0, 0.3)]), FDP, &l);
    assert!((r.allowed_hours - 8.7133).abs() < 1e-3, "{r:?}");
}

#[test]
fn fdp_outside_the_table_is_clamped_and_flagged() {
    let l = AssessmentLimits::default();
    let r = fdp_allowed_exposure(&spectrum(&[(5.0, 10.0)]), FDP, &l);
    assert_eq!(r.range, FdpRange::BelowShortest);
    assert!((r.allowed_hours - 1.0 / 60.0).abs() < 1e-12);
    let r = fdp_allowed_exposure(&spectrum(&[(5.0, 0.01)]), FDP, &l);
    assert_eq!(r.range, FdpRange::AboveLongest);
    assert_eq!(r.allowed_hours, 24.0);
    let r = fdp_allowed_exposure(&[0.0; NUM_BANDS], FDP, &l);
    assert_eq!(r.limiting_band, None);
}

#[test]
fn health_caution_zone() {
    let l = AssessmentLimits::default();
    assert_eq!(health_zone(0.3, 8.0, &l), HealthZone::Below);
    assert_eq!(health_zone(0.6, 8.0, &l), HealthZone::Inside);
    assert_eq!(health_zone(1.0, 8.0, &l), HealthZone::Above);
    // Eq. B.1: at 2 h the bounds double (0.86 … 1.72).
    assert_eq!(health_zone(1.0, 2.0, &l), HealthZone::Inside);
    assert_eq!(health_zone(0.8, 2.0, &l), HealthZone::Below);
    // Eq. B.2 (T^¼): at 0.5 h the bounds are ×2 (0.86 … 1.72) instead of ×4.
    let b2 = AssessmentLimits {
        health_time_exponent: 0.25,
        ..AssessmentLimits::default()
    };
    assert_eq!(health_zone(1.8, 0.5, &b2), HealthZone::Above);
    assert_eq!(health_zone(1.8, 0.5, &l), HealthZone::Inside);
    assert_eq!(health_zone_vdv(5.0, &l), HealthZone::Below);
    assert_eq!(health_zone_vdv(10.0, &l), HealthZone::Inside);
    assert_eq!(health_zone_vdv(20.0, &l), HealthZone::Above);
}

#[test]
fn comfort_scale_overlaps() {
    let l = AssessmentLimits::default();
    assert_eq!(comfort_label(0.2, &l), "not uncomfortable");
    assert_eq!(
        comfort_label(0.55, &l),
        "a little uncomfortable / fairly uncomfortable"
    );
    assert_eq!(comfort_label(0.7, &l), "fairly uncomfortable");
    assert_eq!(comfort_categories(2.2, &l).len(), 2);
    assert_eq!(comfort_label(3.0, &l), "extremely uncomfortable");
}

#[test]
fn motion_sickness_and_validity() {
    let l = AssessmentLimits::default();
    assert!((motion_sickness_percent(30.0, &l) - 10.0).abs() < 1e-12);
    // a_w 1, peak 10, MTVV 1.6, VDV 2·(T=16 s)^¼ = 4: all three checks exceeded.
    let v = BasicMethodValidity::new(1.0, 10.0, 1.6, 4.0, 16.0, &l);
    assert!(v.crest_factor_exceeded && v.mtvv_ratio_exceeded && v.vdv_ratio_exceeded);
    assert!((v.vdv_ratio - 2.0).abs() < 1e-12);
    assert!(!v.basic_method_ok());
    // A sine: crest √2, MTVV/a_w ≈ 1, VDV/(a_w T^¼) = (3/8)^¼·√2 ≈ 1.107: fine.
    let s = BasicMethodValidity::new(1.0, 2f64.sqrt(), 1.0, 1.1067 * 16f64.powf(0.25), 16.0, &l);
    assert!(s.basic_method_ok());
}

#[test]
fn limits_from_toml() {
    let l = AssessmentLimits::from_toml(
        "motion_sickness_km = 0.5\nhealth_lower_8h_ms2 = 0.45\nhealth_upper_8h_ms2 = 0.9\n",
    )
    .unwrap();
    assert_eq!(l.motion_sickness_km, 0.5);
    assert_eq!(l.health_lower_8h_ms2, 0.45);
    assert_eq!(l.crest_factor_max, 9.0, "unset keys keep their default");
    assert!(AssessmentLimits::from_toml("no_such_key = 1").is_err());
    assert!(AssessmentLimits::from_toml("fdp_flat_ms2 = [1.0, 2.0, 3.0]").is_err());
    assert!(AssessmentLimits::from_toml("motion_sickness_km = -1").is_err());
    assert!(AssessmentLimits::default().validate().is_ok());
}
