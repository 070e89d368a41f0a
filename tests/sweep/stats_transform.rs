//! Parameter transforms and their validation messages.

use ridesweep::stats::{log_uniform, normal, pick, pick_index, uniform, StatsError, Transform};

#[test]
fn values() {
    assert_eq!(uniform(0.25, 10.0, 30.0).unwrap(), 15.0);
    assert_eq!(uniform(1.0, 10.0, 30.0).unwrap(), 30.0);
    // Log-uniform 1..100: u = 1/2 is the geometric mean 10.
    assert!((log_uniform(0.5, 1.0, 100.0).unwrap() - 10.0).abs() < 1e-12);
    assert_eq!(log_uniform(0.0, 2e4, 2e5).unwrap(), 2e4);
    // Φ⁻¹(0.975) = 1.959964; Φ⁻¹(0.5) = 0.
    assert!((normal(0.975, 80.0, 10.0).unwrap() - 99.59964).abs() < 1e-4);
    assert_eq!(normal(0.5, 80.0, 10.0).unwrap(), 80.0);
    // u = 0 and 1 stay finite (about ±6.3 σ) instead of ±∞.
    let lo = normal(0.0, 0.0, 1.0).unwrap();
    let hi = normal(1.0, 0.0, 1.0).unwrap();
    assert!(lo.is_finite() && (-6.5..-6.0).contains(&lo), "{lo}");
    assert!((hi + lo).abs() < 1e-6, "{hi}");
    assert_eq!(pick_index(0.0, 3).unwrap(), 0);
    assert_eq!(pick_index(0.34, 3).unwrap(), 1);
    assert_eq!(pick_index(0.999, 3).unwrap(), 2);
    assert_eq!(pick_index(1.0, 3).unwrap(), 2);
    assert_eq!(*pick(0.5, &["A", "B", "C", "D"]).unwrap(), "C");
    let t = Transform::LogUniform { lo: 1.0, hi: 1e4 };
    assert!((t.apply(0.25).unwrap() - 10.0).abs() < 1e-12);
    assert_eq!(Transform::Choice { count: 4 }.apply(0.6).unwrap(), 2.0);
}

#[test]
fn validation_errors_name_the_value() {
    let cases: Vec<(StatsError, &str)> = vec![
        (uniform(0.5, 2.0, 2.0).unwrap_err(), "2"),
        (uniform(0.5, 3.5, 1.25).unwrap_err(), "3.5"),
        (uniform(0.5, f64::NAN, 1.0).unwrap_err(), "NaN"),
        (log_uniform(0.5, -2.5, 10.0).unwrap_err(), "-2.5"),
        (log_uniform(0.5, 0.0, 10.0).unwrap_err(), "lo = 0"),
        (normal(0.5, 1.0, -0.75).unwrap_err(), "-0.75"),
        (normal(0.5, 1.0, 0.0).unwrap_err(), "std = 0"),
        (uniform(1.5, 0.0, 1.0).unwrap_err(), "1.5"),
        (pick_index(-0.1, 3).unwrap_err(), "-0.1"),
    ];
    for (e, needle) in &cases {
        let msg = e.to_string();
        assert!(msg.contains(needle), "{msg:?} should mention {needle}");
    }
    assert!(matches!(cases[0].0, StatsError::EmptyRange { .. }));
    assert!(matches!(cases[1].0, StatsError::ReversedRange { .. }));
    assert!(matches!(cases[3].0, StatsError::LogNonPositive { .. }));
    assert!(matches!(cases[5].0, StatsError::NormalParams { .. }));
    assert_eq!(pick_index(0.5, 0), Err(StatsError::EmptyList));
    assert!(pick::<u8>(0.5, &[]).is_err());
    assert!(Transform::Uniform { lo: 1.0, hi: 0.0 }.validate().is_err());
    assert!(Transform::Normal {
        mean: 0.0,
        std: 1.0
    }
    .validate()
    .is_ok());
    // The crate error keeps the message.
    let e: ridesweep::Error = uniform(0.5, 3.5, 1.25).unwrap_err().into();
    assert!(e.to_string().contains("3.5"));
}
