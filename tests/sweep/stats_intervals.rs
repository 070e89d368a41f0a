//! Binomial intervals against independently computed reference values, and coverage.
//!
//! References: computed with mpmath 1.3 at 30 digits (scipy was not available): the
//! Clopper–Pearson bounds by bisection on the regularised incomplete beta function
//! `betainc(a, b, 0, p, regularized=True)`, Wilson from its closed form with
//! z = √2·erfinv(level). They agree with the published tables: Clopper–Pearson 95 % for
//! 0/10 = [0, 0.3085], 1/10 = [0.0025, 0.4450], 5/10 = [0.1871, 0.8129] (e.g. Brown, Cai
//! & DasGupta 2001; Newcombe 1998), and Wilson 95 % for 81/263 = [0.2553, 0.3662].

use ridesweep::road::rng::{uniform_f64_hi, Stream};
use ridesweep::stats::{
    clopper_pearson, proportion, rule_of_three, wilson, IntervalMethod, StatsError, DEFAULT_LEVEL,
};

fn close(got: f64, want: f64, tol: f64, what: &str) {
    assert!(
        (got - want).abs() <= tol,
        "{what}: got {got}, want {want} (±{tol})"
    );
}

#[test]
fn clopper_pearson_textbook_cases() {
    // (k, n, lower, upper) at 95 %, mpmath references.
    let cases = [
        (0, 10, 0.0, 0.308497107819),
        (1, 10, 0.00252857854446, 0.445016117028),
        (5, 10, 0.187086028447, 0.812913971553),
        (10, 10, 0.691502892181, 1.0),
        (81, 263, 0.252736745585, 0.367621922601),
        (3, 50, 0.0125485878353, 0.165481946604),
    ];
    for (k, n, lo, hi) in cases {
        let p = clopper_pearson(k, n, DEFAULT_LEVEL).unwrap();
        close(p.lower, lo, 1e-7, &format!("CP lower {k}/{n}"));
        close(p.upper, hi, 1e-7, &format!("CP upper {k}/{n}"));
        assert_eq!(p.estimate, k as f64 / n as f64);
        assert_eq!(p.method, IntervalMethod::ClopperPearson);
    }
    // Another level: 99 % for 1/10.
    let p = clopper_pearson(1, 10, 0.99).unwrap();
    close(p.lower, 0.000501128575465, 1e-8, "CP99 lower");
    close(p.upper, 0.5442870569, 1e-7, "CP99 upper");
}

#[test]
fn wilson_textbook_cases() {
    let cases = [
        (81, 263, 0.95, 0.255288519878, 0.366209576983),
        (81, 263, 0.99, 0.240136902688, 0.385282502318),
        (0, 10, 0.95, 0.0, 0.277532799863),
        (1, 10, 0.95, 0.0178762130951, 0.404150026795),
        (15, 148, 0.95, 0.0623863995307, 0.160487241723),
    ];
    for (k, n, level, lo, hi) in cases {
        let p = wilson(k, n, level).unwrap();
        close(
            p.lower,
            lo,
            1e-9,
            &format!("Wilson lower {k}/{n} @ {level}"),
        );
        close(
            p.upper,
            hi,
            1e-9,
            &format!("Wilson upper {k}/{n} @ {level}"),
        );
        assert!(p.lower >= 0.0 && p.upper <= 1.0);
    }
}

#[test]
fn rule_of_three_at_zero_and_all() {
    let p = rule_of_three(0, 30, DEFAULT_LEVEL).unwrap();
    assert_eq!((p.lower, p.upper), (0.0, 0.1));
    let p = proportion(40, 40, IntervalMethod::RuleOfThree, DEFAULT_LEVEL).unwrap();
    assert_eq!((p.lower, p.upper), (1.0 - 3.0 / 40.0, 1.0));
    // Other levels: −ln(1 − level)/n, e.g. 99 % → 4.605/n.
    let p = rule_of_three(0, 100, 0.99).unwrap();
    close(
        p.upper,
        0.01f64.ln().abs() / 100.0,
        1e-15,
        "rule of three 99 %",
    );
    // Tiny n: the bound is capped at 1.
    assert_eq!(rule_of_three(0, 2, DEFAULT_LEVEL).unwrap().upper, 1.0);
    assert_eq!(
        rule_of_three(3, 10, DEFAULT_LEVEL),
        Err(StatsError::RuleOfThree {
            successes: 3,
            trials: 10
        })
    );
}

#[test]
fn invalid_inputs_are_refused() {
    assert!(matches!(wilson(1, 0, 0.95), Err(StatsError::Counts { .. })));
    assert!(matches!(
        clopper_pearson(11, 10, 0.95),
        Err(StatsError::Counts { .. })
    ));
    for level in [0.0, 1.0, -0.5, f64::NAN] {
        assert!(matches!(
            wilson(1, 10, level),
            Err(StatsError::Level { .. })
        ));
    }
    let msg = wilson(11, 10, 0.95).unwrap_err().to_string();
    assert!(msg.contains("11") && msg.contains("10"), "{msg}");
}

/// Fraction of `draws` simulated Binomial(n, p) counts whose interval contains p.
fn coverage(method: IntervalMethod, n: u64, p: f64, draws: u64, seed: u32) -> f64 {
    let mut hit = 0;
    for r in 0..draws {
        let k = (0..n)
            .filter(|&t| uniform_f64_hi(seed, Stream::Sampling as u32, r * n + t) < p)
            .count() as u64;
        let iv = proportion(k, n, method, DEFAULT_LEVEL).unwrap();
        if iv.lower <= p && p <= iv.upper {
            hit += 1;
        }
    }
    hit as f64 / draws as f64
}

#[test]
fn coverage_is_near_nominal() {
    // 4000 draws: the standard error of a coverage near 0.95 is 0.0034, so the bands
    // below are about ±3 σ around what the methods are known to achieve at these n, p
    // (Brown, Cai & DasGupta 2001: Wilson close to nominal, Clopper–Pearson above it).
    for (n, p) in [(50, 0.3), (200, 0.05), (20, 0.5)] {
        let w = coverage(IntervalMethod::Wilson, n, p, 4000, 11);
        let cp = coverage(IntervalMethod::ClopperPearson, n, p, 4000, 11);
        println!("n = {n}, p = {p}: Wilson {w:.4}, Clopper–Pearson {cp:.4}");
        assert!((0.925..=0.975).contains(&w), "Wilson coverage {w}");
        assert!(cp >= 0.94, "Clopper–Pearson coverage {cp}");
        assert!(cp >= w - 0.002, "CP is never less conservative than Wilson");
    }
}

#[test]
fn proportion_serialises_with_its_method() {
    let p = wilson(81, 263, DEFAULT_LEVEL).unwrap();
    let json = serde_json::to_string(&p).unwrap();
    for key in [
        "\"successes\":81",
        "\"trials\":263",
        "\"method\":\"wilson\"",
        "\"level\":0.95",
        "\"lower\":0.2552",
    ] {
        assert!(json.contains(key), "{key} in {json}");
    }
    let cp = proportion(1, 10, IntervalMethod::ClopperPearson, DEFAULT_LEVEL).unwrap();
    assert!(serde_json::to_string(&cp)
        .unwrap()
        .contains("\"method\":\"clopper_pearson\""));
}
