//! Summary statistics against values worked out by hand (and by numpy's definitions).

use ridesweep::stats::{mean, quantile, std_dev, summarize, StatsError};

#[test]
fn summary_of_one_to_ten() {
    let xs: Vec<f64> = (1..=10).rev().map(f64::from).collect();
    let s = summarize(&xs).unwrap();
    assert_eq!(s.n, 10);
    assert_eq!(s.mean, 5.5);
    // Sample variance of 1..10 = n(n+1)/12 = 110/12.
    assert!((s.std.unwrap() - (110.0f64 / 12.0).sqrt()).abs() < 1e-12);
    assert_eq!((s.min, s.max), (1.0, 10.0));
    // Type 7: h = 9p; p05: 1 + 0.45 = 1.45; p50: 5.5; p95: 9 + 0.55 = 9.55
    // (numpy.quantile(range(1, 11), [0.05, 0.5, 0.95]) = [1.45, 5.5, 9.55]).
    assert!((s.p05 - 1.45).abs() < 1e-12, "{}", s.p05);
    assert_eq!(s.p50, 5.5);
    assert!((s.p95 - 9.55).abs() < 1e-12, "{}", s.p95);
    let json = serde_json::to_string(&s).unwrap();
    for key in [
        "\"n\":10",
        "\"mean\":5.5",
        "\"p05\":",
        "\"p95\":",
        "\"std\":3.02",
    ] {
        assert!(json.contains(key), "{key} in {json}");
    }
}

#[test]
fn single_value_has_no_std() {
    let s = summarize(&[3.0]).unwrap();
    assert_eq!((s.mean, s.std, s.p05, s.p95), (3.0, None, 3.0, 3.0));
    assert!(matches!(
        std_dev(&[3.0]),
        Err(StatsError::TooFew { needed: 2, .. })
    ));
}

#[test]
fn accurate_far_from_zero() {
    // 1e9 + {1, 2, 3}: naive Σx²/n − mean² loses every digit here.
    let xs = [1e9 + 1.0, 1e9 + 2.0, 1e9 + 3.0];
    assert_eq!(mean(&xs).unwrap(), 1e9 + 2.0);
    assert!((std_dev(&xs).unwrap() - 1.0).abs() < 1e-9);
}

#[test]
fn nothing_is_skipped_silently() {
    assert!(matches!(summarize(&[]), Err(StatsError::Empty { .. })));
    let e = summarize(&[1.0, 2.0, f64::INFINITY]).unwrap_err();
    assert_eq!(
        e,
        StatsError::NonFinite {
            what: "summary",
            index: 2,
            value: f64::INFINITY
        }
    );
    assert!(quantile(&[1.0, f64::NAN], 0.5).is_err());
    assert!(matches!(
        quantile(&[1.0], -0.1),
        Err(StatsError::Probability { .. })
    ));
}
