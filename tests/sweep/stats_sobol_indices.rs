//! Sobol' indices of the Ishigami function against its analytic indices.
//!
//! f(x) = sin x1 + a sin² x2 + b x3⁴ sin x1, x_i ~ U(−π, π), a = 7, b = 0.1
//! (Ishigami & Homma 1990). Partial variances (e.g. Sobol' & Levitan 1999):
//! V1 = ½(1 + bπ⁴/5)², V2 = a²/8, V3 = 0, V13 = b²π⁸(1/18 − 1/50), others 0;
//! V = a²/8 + bπ⁴/5 + b²π⁸/18 + ½.

use std::f64::consts::PI;

use ridesweep::stats::{
    saltelli, sobol_indices, SaltelliOutputs, SobolIndices, SobolOptions, StatsError,
};

const A: f64 = 7.0;
const B: f64 = 0.1;

fn ishigami(u: &[f64]) -> f64 {
    let x: Vec<f64> = u.iter().map(|v| -PI + 2.0 * PI * v).collect();
    x[0].sin() + A * x[1].sin().powi(2) + B * x[2].powi(4) * x[0].sin()
}

/// Analytic (first, total) indices.
fn analytic() -> ([f64; 3], [f64; 3]) {
    let v1 = 0.5 * (1.0 + B * PI.powi(4) / 5.0).powi(2);
    let v2 = A * A / 8.0;
    let v13 = B * B * PI.powi(8) * (1.0 / 18.0 - 1.0 / 50.0);
    let v = A * A / 8.0 + B * PI.powi(4) / 5.0 + B * B * PI.powi(8) / 18.0 + 0.5;
    // The partial variances must add up to the total (no other terms).
    assert!((v1 + v2 + v13 - v).abs() < 1e-12 * v);
    ([v1 / v, v2 / v, 0.0], [(v1 + v13) / v, v2 / v, v13 / v])
}

fn run(n: usize, seed: u32) -> SobolIndices {
    let design = saltelli(n, 3, seed).unwrap();
    let y: Vec<f64> = design.points().iter().map(|p| ishigami(p)).collect();
    let out = design.split_outputs(&y).unwrap();
    let opts = SobolOptions {
        seed,
        ..SobolOptions::default()
    };
    sobol_indices(&out, &opts).unwrap()
}

#[test]
fn analytic_values_are_the_published_ones() {
    let (s, st) = analytic();
    let published_s = [0.3139, 0.4424, 0.0];
    let published_st = [0.5576, 0.4424, 0.2437];
    for i in 0..3 {
        assert!(
            (s[i] - published_s[i]).abs() < 1e-4,
            "S{} = {}",
            i + 1,
            s[i]
        );
        assert!(
            (st[i] - published_st[i]).abs() < 1e-4,
            "ST{} = {}",
            i + 1,
            st[i]
        );
    }
}

#[test]
fn ishigami_indices_within_0_02_and_inside_their_intervals() {
    let (s, st) = analytic();
    // n = 2^13 base rows → 8192·(3 + 2) = 40 960 model runs; 1000 bootstrap resamples.
    const N: usize = 1 << 13;
    for seed in [1, 2, 3] {
        let r = run(N, seed);
        println!(
            "Ishigami, n = {N} ({} runs), seed {seed}, V = {:.4} (analytic {:.4})",
            N * 5,
            r.variance,
            A * A / 8.0 + B * PI.powi(4) / 5.0 + B * B * PI.powi(8) / 18.0 + 0.5
        );
        for i in 0..3 {
            println!(
                "  x{}: S = {:+.4} [{:+.4}, {:+.4}] (analytic {:.4}, error {:+.4}); \
                 ST = {:.4} [{:.4}, {:.4}] (analytic {:.4}, error {:+.4})",
                i + 1,
                r.first[i],
                r.first_ci[i][0],
                r.first_ci[i][1],
                s[i],
                r.first[i] - s[i],
                r.total[i],
                r.total_ci[i][0],
                r.total_ci[i][1],
                st[i],
                r.total[i] - st[i],
            );
            assert!((r.first[i] - s[i]).abs() < 0.02, "S{} seed {seed}", i + 1);
            assert!((r.total[i] - st[i]).abs() < 0.02, "ST{} seed {seed}", i + 1);
            let [lo, hi] = r.first_ci[i];
            assert!(lo <= s[i] && s[i] <= hi, "S{} CI seed {seed}", i + 1);
            assert!(lo <= r.first[i] && r.first[i] <= hi);
            let [lo, hi] = r.total_ci[i];
            assert!(lo <= st[i] && st[i] <= hi, "ST{} CI seed {seed}", i + 1);
            // An interval of useful width: not degenerate, not the whole [0, 1].
            assert!(hi - lo > 1e-4 && hi - lo < 0.1, "ST{} CI width", i + 1);
        }
    }
}

#[test]
fn reproducible_and_seed_dependent() {
    let a = run(256, 5);
    assert_eq!(a, run(256, 5));
    assert_ne!(a.first, run(256, 6).first);
    let named = a
        .with_names(vec!["x1".into(), "x2".into(), "x3".into()])
        .unwrap();
    assert_eq!(named.names.as_ref().unwrap()[2], "x3");
    assert!(named.with_names(vec!["x1".into()]).is_err());
}

#[test]
fn additive_linear_model_has_exact_shares() {
    // y = 1·x1 + 2·x2 + 0·x3 on U(0,1): S_i = ST_i = c_i² / Σc² = 1/5, 4/5, 0.
    let design = saltelli(1 << 12, 3, 4).unwrap();
    let y: Vec<f64> = design
        .points()
        .iter()
        .map(|p| p[0] + 2.0 * p[1] + 0.0 * p[2])
        .collect();
    let r = sobol_indices(&design.split_outputs(&y).unwrap(), &SobolOptions::default()).unwrap();
    for (i, want) in [0.2, 0.8, 0.0].into_iter().enumerate() {
        assert!(
            (r.first[i] - want).abs() < 0.01,
            "S{} = {}",
            i + 1,
            r.first[i]
        );
        assert!(
            (r.total[i] - want).abs() < 0.01,
            "ST{} = {}",
            i + 1,
            r.total[i]
        );
    }
    // Adding a large constant to the output changes nothing (centring).
    let y2: Vec<f64> = y.iter().map(|v| v + 1e6).collect();
    let r2 = sobol_indices(
        &design.split_outputs(&y2).unwrap(),
        &SobolOptions::default(),
    )
    .unwrap();
    for i in 0..3 {
        assert!((r2.first[i] - r.first[i]).abs() < 1e-6);
    }
}

#[test]
fn bad_outputs_are_refused() {
    let design = saltelli(64, 2, 0).unwrap();
    let mut y = vec![1.0; design.runs()];
    let out = design.split_outputs(&y).unwrap();
    assert!(matches!(
        sobol_indices(&out, &SobolOptions::default()),
        Err(StatsError::ZeroVariance { .. })
    ));
    y[70] = f64::NAN;
    let out = design.split_outputs(&y).unwrap();
    assert!(matches!(
        sobol_indices(&out, &SobolOptions::default()),
        Err(StatsError::NonFinite { index: 6, .. })
    ));
    let opts = SobolOptions {
        resamples: 10,
        ..SobolOptions::default()
    };
    let y: Vec<f64> = (0..design.runs()).map(|k| k as f64).collect();
    assert!(matches!(
        sobol_indices(&design.split_outputs(&y).unwrap(), &opts),
        Err(StatsError::Resamples { .. })
    ));
}

#[test]
fn a_resample_without_variance_is_named_the_same_way_every_time() {
    // Four base rows with f(A) = f(B) row by row: a bootstrap resample that draws one row
    // four times (p = 1/64) has no variance, so about 15 of the 1000 fail. The parallel bootstrap used to name
    // whichever failure a thread met first (study_gains' report said resample 166 in one
    // run and 515 in the next); it must name the lowest and say how many failed.
    let out = SaltelliOutputs {
        fa: vec![0.1, 0.7, 0.3, 0.9],
        fb: vec![0.1, 0.7, 0.3, 0.9],
        fab: vec![vec![0.3, 0.6, 0.1, 0.7], vec![0.9, 0.4, 0.2, 0.5]],
    };
    let message = || match sobol_indices(&out, &SobolOptions::default()) {
        Err(StatsError::ZeroVariance { what }) => what,
        other => panic!("expected a resample without variance, got {other:?}"),
    };
    let first = message();
    assert!(first.contains("(of 1000 resamples, "), "{first}");
    let failed: usize = first
        .rsplit_once(", ")
        .and_then(|(_, t)| t.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no failure count in {first}"));
    assert!(
        (2..=60).contains(&failed),
        "about 15 of 1000 should fail: {first}"
    );
    for _ in 0..8 {
        assert_eq!(message(), first);
    }
}
