//! The key cross-check: long passive time-domain runs against the frequency domain.
//!
//! Setup: configs/paper.toml, passive, q = 0 (stationary Gaussian-like road, no line),
//! 20 s at 20 m/s (400 m), RK4 at the config's dt; the metrics window is [5 s, 20 s], which
//! leaves the ramp (0.5 s), the axle delay (0.2 s) and about 5 time constants of the seat's
//! −1.03 1/s pole behind. (The slower torso pole, −0.32 1/s, has not decayed by then, but
//! its acceleration carries a factor λ² ≈ 0.1 1/s² and is invisible: measured below.)
//!
//! Three comparisons, per degree of freedom's acceleration:
//! 1. Per seed, the time-domain mean square against the exact steady-state mean square of
//!    the same seed's road over the same window (`analysis::steady_state`). No Monte Carlo
//!    error is involved, so the tolerance is tight: what remains is the start transient
//!    (the seat's at e^{−1.03·5} ≈ 0.6 % of its initial amplitude at the window's start and
//!    decaying, so far less in mean square over 15 s), the Catmull–Rom road interpolation
//!    (amplitude error < 1 % only at the shortest wavelength, where little acceleration
//!    lives), RK4 at ωh ≤ 0.4 and the sin/cos nonlinearity at milliradian angles. Measured:
//!    below 1e-4 in rms on every output; tolerance [`EXACT_TOL`] = 0.2 %.
//! 2. The mean over 16 seeds of the mean square against the expected discrete-harmonic mean
//!    square Σ_k A_k²/2 |G(VΩ_k)|² (what a long run converges to, averaged over phases),
//!    within 3 standard errors of the seed mean (sample spread across seeds / √n) plus
//!    [`BIAS`] = 0.5 % for the effects of 1. This is the Monte Carlo statement: the spread
//!    is large for the low-frequency body and occupant channels (few independent cycles of
//!    a 1 Hz response in 15 s), small for the wheels.
//! 3. The continuous-PSD rms (∫ S_t |G|² dω) against the discrete-harmonic one: the
//!    harmonics carry their bins' exact variance, so they agree within [`CONT_TOL`] = 1 %.

use ridesweep::analysis::freq_response::{output_name, FreqModel, N_OUT, OUT_SEAT_ATTACHMENT};
use ridesweep::analysis::steady_state::{steady_state_sinusoids, window_mean_square};
use ridesweep::config::load_config;
use ridesweep::model::N_DOF;
use ridesweep::sim::{integrate_instance, road_grid, Scenario};

const SEEDS: [u32; 16] = [
    11, 22, 33, 44, 55, 66, 77, 88, 99, 110, 121, 132, 143, 154, 165, 176,
];
const T0: f64 = 5.0;
/// Per-seed exact comparison: relative rms tolerance.
const EXACT_TOL: f64 = 2e-3;
/// Bias allowance of the seed-mean comparison, relative in mean square.
const BIAS: f64 = 5e-3;
/// Continuous against discrete spectrum, relative rms.
const CONT_TOL: f64 = 0.01;

#[test]
fn long_passive_runs_match_the_frequency_domain() {
    let mut cfg = load_config(std::path::Path::new("configs/paper.toml")).unwrap();
    cfg.road.q = 0.0;
    cfg.simulation.duration_s = 20.0;
    let scn = Scenario::new(cfg).unwrap();
    let (p, r) = scn.model.seat_arm;
    let t1 = scn.config.simulation.duration_s;
    let mut per_seed = Vec::new();
    let started = std::time::Instant::now();
    for &seed in &SEEDS {
        let inst = scn.base_instance(seed).unwrap();
        let fm = FreqModel::new(&scn, &inst.control, inst.speed, inst.c);
        let grid = road_grid(&scn, &inst);
        let mut sum = [0.0; N_OUT];
        let mut count = 0u64;
        integrate_instance(&scn, &inst, &grid, 0, |s| {
            if s.t >= T0 {
                for i in 0..N_DOF {
                    sum[i] += s.accel(i).powi(2);
                }
                let a = s.accel(0) + p * s.accel(1) + r * s.accel(2);
                sum[OUT_SEAT_ATTACHMENT] += a * a;
                count += 1;
            }
        })
        .unwrap();
        let td: Vec<f64> = sum.iter().map(|s| s / count as f64).collect();
        let table = scn.road.phase_table(seed);
        let sines = steady_state_sinusoids(&fm, &scn.road, &table, inst.c);
        let fd = window_mean_square(&sines, T0, t1);
        per_seed.push((td, fd, fm));
    }
    println!(
        "{} runs in {:.1} s",
        SEEDS.len(),
        started.elapsed().as_secs_f64()
    );

    let expected = per_seed[0].2.mean_square_discrete();
    let continuous = per_seed[0].2.rms_continuous(3000);
    let n = SEEDS.len() as f64;
    let mut failures = Vec::new();
    println!(
        "{:<16} {:>10} {:>9} {:>10} {:>10} {:>8} {:>8} {:>10}",
        "output", "rms td", "seed err", "mean td", "E[rms] fd", "ms err", "ms tol", "rms cont."
    );
    for i in 0..N_OUT {
        // 1. per seed, exact.
        let worst = per_seed
            .iter()
            .map(|(td, fd, _)| (td[i] / fd[i]).sqrt() - 1.0)
            .fold(0.0f64, |a, b| if b.abs() > a.abs() { b } else { a });
        if worst.abs() > EXACT_TOL {
            failures.push(format!(
                "{}: per-seed rms error {:+.4}",
                output_name(i),
                worst
            ));
        }
        // 2. seed mean against the expectation.
        let ms: Vec<f64> = per_seed.iter().map(|(td, _, _)| td[i]).collect();
        let mean = ms.iter().sum::<f64>() / n;
        let sd = (ms.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        let tol = 3.0 * sd / n.sqrt() / expected[i] + BIAS;
        let rel = mean / expected[i] - 1.0;
        if rel.abs() > tol {
            failures.push(format!(
                "{}: seed-mean mean square {:+.4} off the expectation (tolerance {:.4})",
                output_name(i),
                rel,
                tol
            ));
        }
        let cont_err = continuous[i] / expected[i].sqrt() - 1.0;
        if cont_err.abs() > CONT_TOL {
            failures.push(format!(
                "{}: continuous PSD rms {:+.4} off",
                output_name(i),
                cont_err
            ));
        }
        println!(
            "{:<16} {:>10.4e} {:>+9.1e} {:>10.4e} {:>10.4e} {:>+8.4} {:>8.4} {:>10.4e}",
            output_name(i),
            ms[0].sqrt(),
            worst,
            mean.sqrt(),
            expected[i].sqrt(),
            rel,
            tol,
            continuous[i]
        );
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The same exact per-seed comparison with the paper's undulation (q = 0.1, random phase)
/// and identical tracks, which exercises the line and the amplitude addition of the
/// tracks; 12 s, window [4 s, 12 s], two seeds, tolerance [`EXACT_TOL`].
#[test]
fn undulation_and_identical_tracks_match_the_steady_state() {
    let mut cfg = load_config(std::path::Path::new("configs/paper.toml")).unwrap();
    cfg.road.tracks = ridesweep::config::TrackRelation::Identical;
    cfg.simulation.duration_s = 12.0;
    let scn = Scenario::new(cfg).unwrap();
    let t0 = 4.0;
    for seed in [5u32, 6] {
        let inst = scn.base_instance(seed).unwrap();
        let fm = FreqModel::new(&scn, &inst.control, inst.speed, inst.c);
        let grid = road_grid(&scn, &inst);
        let mut sum = [0.0; N_DOF];
        let mut count = 0u64;
        integrate_instance(&scn, &inst, &grid, 0, |s| {
            if s.t >= t0 {
                for (i, acc) in sum.iter_mut().enumerate() {
                    *acc += s.accel(i).powi(2);
                }
                count += 1;
            }
        })
        .unwrap();
        let table = scn.road.phase_table(seed);
        let fd = window_mean_square(
            &steady_state_sinusoids(&fm, &scn.road, &table, inst.c),
            t0,
            12.0,
        );
        for i in 0..N_DOF {
            let td = sum[i] / count as f64;
            let err = (td / fd[i]).sqrt() - 1.0;
            println!(
                "seed {seed} {:<16} rms {:.4e} err {:+.1e}",
                output_name(i),
                td.sqrt(),
                err
            );
            // Identical tracks on this asymmetric car still roll (c ≠ d, off-centre seat).
            assert!(
                err.abs() < EXACT_TOL,
                "seed {seed} {}: {err:+.2e}",
                output_name(i)
            );
        }
    }
}
