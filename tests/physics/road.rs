//! The road: variance D0, PSD slope −w, seeds, axle delay, interpolation.

use crate::common;

use ridesweep::road::grid::{corner_inputs, RoadGrid};
use ridesweep::road::RoadModel;
use ridesweep::sim::road_grid;

fn paper_road(q: f64) -> RoadModel {
    let mut cfg = common::paper_config();
    cfg.road.q = q;
    RoadModel::from_config(&cfg.road).unwrap()
}

/// Sample variance of the random part over a long road, averaged over several seeds.
#[test]
fn random_part_variance_matches_d0() {
    let road = paper_road(0.0);
    let c = 0.9527e-6;
    let d0 = road.spectrum.d0(c);
    let seeds = 24;
    let mut vars = Vec::new();
    for seed in 0..seeds {
        let t = road.phase_table(seed);
        // 2 km at 0.25 m spacing (long against the longest wavelength, 62.8 m).
        let xs: Vec<f64> = (0..8000)
            .map(|i| road.height_exact(&t, c, 0, i as f64 * 0.25))
            .collect();
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        vars.push(xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64);
    }
    let m = vars.iter().sum::<f64>() / seeds as f64;
    let sd = (vars.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (seeds - 1) as f64).sqrt();
    let se = sd / (seeds as f64).sqrt();
    println!("variance {m:.4e} ± {se:.1e} (standard error), D0 = {d0:.4e}");
    // Within 3 standard errors of the mean across seeds (the per-road variance fluctuates
    // because a 2 km road holds only ~30 periods of the longest wave).
    assert!((m - d0).abs() < 3.0 * se + 1e-3 * d0, "{m} vs {d0}");
}

/// Periodogram slope of the random part on log-log axes: −w within 0.1.
#[test]
fn random_part_psd_follows_c_omega_to_the_minus_w() {
    let road = paper_road(0.0);
    let c = 0.9527e-6;
    let n = 1 << 15;
    let dx = 0.02; // 2 cm: Nyquist 157 rad/m, above Ω_max = 80
    let mut planner = rustfft::FftPlanner::new();
    let fft = planner.plan_fft_forward(n);
    let mut psd = vec![0.0; n / 2];
    for seed in 0..8 {
        let t = road.phase_table(seed);
        let mut buf: Vec<rustfft::num_complex::Complex64> = (0..n)
            .map(|i| {
                // Hann window against leakage.
                let w = 0.5 - 0.5 * (std::f64::consts::TAU * i as f64 / n as f64).cos();
                (w * road.height_exact(&t, c, 0, i as f64 * dx)).into()
            })
            .collect();
        fft.process(&mut buf);
        for k in 0..n / 2 {
            psd[k] += buf[k].norm_sqr();
        }
    }
    // The road is a sum of discrete lines, so estimate the density band by band: total
    // periodogram power in 1/3-octave bands over [0.5, 50] rad/m divided by the bandwidth,
    // then fit log S against log Ω.
    let df = std::f64::consts::TAU / (n as f64 * dx);
    let (mut sx, mut sy, mut sxx, mut sxy, mut m) = (0.0, 0.0, 0.0, 0.0, 0.0);
    let mut lo = 0.5f64;
    while lo * 2f64.powf(1.0 / 3.0) <= 50.0 {
        let hi = lo * 2f64.powf(1.0 / 3.0);
        let power: f64 = psd
            .iter()
            .enumerate()
            .filter(|(k, _)| (lo..hi).contains(&(*k as f64 * df)))
            .map(|(_, p)| p)
            .sum();
        let (x, y) = (((lo * hi).sqrt()).ln(), (power / (hi - lo)).ln());
        sx += x;
        sy += y;
        sxx += x * x;
        sxy += x * y;
        m += 1.0;
        lo = hi;
    }
    let slope = (m * sxy - sx * sy) / (m * sxx - sx * sx);
    println!("fitted PSD slope {slope:.3} (w = 2)");
    assert!((slope + 2.0).abs() < 0.1, "slope {slope}");
}

#[test]
fn same_seed_same_road_other_seed_other_road() {
    let road = paper_road(0.1);
    let (a, b, c) = (
        road.phase_table(5),
        road.phase_table(5),
        road.phase_table(6),
    );
    assert_eq!(a, b);
    let h = |t, l| road.height_exact(t, 1e-6, 0, l);
    assert_eq!(h(&a, 12.3), h(&b, 12.3));
    assert!((h(&a, 12.3) - h(&c, 12.3)).abs() > 1e-6);
    // Independent tracks differ; identical tracks coincide.
    assert!(
        (road.height_exact(&a, 1e-6, 0, 7.0) - road.height_exact(&a, 1e-6, 1, 7.0)).abs() > 1e-6
    );
    let mut cfg = common::paper_config();
    cfg.road.tracks = ridesweep::config::TrackRelation::Identical;
    let same = RoadModel::from_config(&cfg.road).unwrap();
    let t = same.phase_table(5);
    assert_eq!(
        same.height_exact(&t, 1e-6, 0, 7.0),
        same.height_exact(&t, 1e-6, 1, 7.0)
    );
}

#[test]
fn grid_samples_equal_the_exact_function_and_interpolate_closely() {
    let road = paper_road(0.1);
    let t = road.phase_table(3);
    let c = 0.9527e-6;
    let grid = RoadGrid::synthesize(&road, &t, c, 0.0, 50.0);
    let mut max_rel = 0.0f64;
    let rms = road.spectrum.d0(c).sqrt();
    for i in 1..2000 {
        let l = i as f64 * 0.0237;
        let exact = road.height_exact(&t, c, 0, l);
        let (interp, _) = grid.height_and_slope(0, l);
        max_rel = max_rel.max((interp - exact).abs() / rms);
        if i % 100 == 0 {
            let j = (l / road.dx).round() as i64;
            let on_grid = road.height_at_index(&t, c, 0, j);
            let exact_j = road.height_exact(&t, c, 0, j as f64 * road.dx);
            assert!((on_grid - exact_j).abs() < 1e-9 * rms, "grid index {j}");
        }
    }
    println!("Catmull–Rom interpolation error: max {max_rel:.2e} of the road's rms");
    // The grid's samples (phasor recurrence) equal the exact function at the grid points
    // (j = 0, at l = 0, is flat by the ramp convention).
    let mut max_grid = 0.0f64;
    for (j, &g) in grid.tracks[0].iter().enumerate().skip(1) {
        let exact = road.height_at_index(&t, c, 0, j as i64);
        max_grid = max_grid.max((g - exact).abs() / rms);
    }
    println!("grid samples vs height_at_index: max {max_grid:.2e} of the road's rms");
    assert!(max_grid < 1e-11, "{max_grid}");
    assert!(max_rel < 0.01, "{max_rel}");
}

#[test]
fn rear_wheels_see_the_front_road_delayed_by_wheelbase_over_speed() {
    let scn = common::scenario_with(|_| {});
    let p = scn.base_instance(9).unwrap();
    let grid = road_grid(&scn, &p);
    let delay = scn.model.wheelbase / p.speed;
    for k in 0..50 {
        let t = 0.5 + k as f64 * 0.0731;
        let (now, _) = corner_inputs(&grid, p.speed, scn.model.wheelbase, t);
        let (before, _) = corner_inputs(&grid, p.speed, scn.model.wheelbase, t - delay);
        // Same distance → same value: exact up to the rounding of V·t − (a+b) vs V·(t − τ).
        assert!((now[2] - before[0]).abs() < 1e-12, "left track at t = {t}");
        assert!((now[3] - before[1]).abs() < 1e-12, "right track at t = {t}");
    }
    // Before the rear wheels reach the start (t < delay) their road is flat.
    let (early, _) = corner_inputs(&grid, p.speed, scn.model.wheelbase, 0.5 * delay);
    assert_eq!(early[2], 0.0);
    assert_eq!(early[3], 0.0);
}
