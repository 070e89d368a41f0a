//! The International Roughness Index (road::iri): the golden car against its closed-form
//! steady-state response to a sinusoid, the lead-in initialisation, linearity in the
//! profile, and the road columns of instances.

use crate::common;

use ridesweep::road::iri::{iri_m_per_km, iri_of_sine, smooth, IRI_SPEED_MPS};
use ridesweep::sim::metric_names;
use ridesweep::sim::road_columns::{road_iri, road_iri_uncached};
use ridesweep::sim::{run_instance_cpu, Scenario};

fn sine(amp: f64, lambda: f64, dx: f64, length: f64) -> Vec<f64> {
    let n = (length / dx) as usize + 1;
    (0..n)
        .map(|j| amp * (std::f64::consts::TAU * j as f64 * dx / lambda).sin())
        .collect()
}

/// A sinusoid's IRI equals the golden car's steady-state stroke rate (closed form, with the
/// moving average's gain) within 1 % over 2 km, at several wavelengths and two spacings.
#[test]
fn sine_matches_closed_form() {
    for &dx in &[0.01, 0.05] {
        for &lambda in &[0.8, 1.5, 2.21, 5.0, 12.0, 30.0] {
            let amp = 0.004;
            let got = iri_m_per_km(&sine(amp, lambda, dx, 2000.0), dx);
            let want = iri_of_sine(amp, lambda);
            println!("dx {dx} m, λ {lambda} m: IRI {got:.4} m/km, closed form {want:.4} m/km");
            assert!(
                (got - want).abs() < 0.01 * want,
                "λ = {lambda} m, dx = {dx} m: {got} vs {want} m/km"
            );
        }
    }
}

/// The closed form itself: at long wavelengths the car follows the road (little stroke),
/// and the response per unit amplitude peaks near the unsprung resonance (≈ 10 Hz at
/// 80 km/h: λ ≈ 2.2 m).
#[test]
fn closed_form_has_the_golden_car_resonance() {
    let at = |l: f64| iri_of_sine(0.001, l);
    assert!(at(500.0) < 0.05 * at(18.0), "long waves are followed");
    assert!(
        at(2.2) > at(1.2) && at(2.2) > at(4.0),
        "unsprung peak near 2.2 m"
    );
}

/// A flat road and a constant grade have IRI 0: the 11 m lead-in starts the car moving
/// with the road, so there is no transient from rest.
#[test]
fn grade_has_zero_iri() {
    let dx = 0.02;
    let flat = vec![0.3; 5000];
    assert_eq!(iri_m_per_km(&flat, dx), 0.0);
    let grade: Vec<f64> = (0..5000).map(|j| 0.05 * j as f64 * dx).collect();
    let v = iri_m_per_km(&grade, dx);
    assert!(v.abs() < 1e-9, "5 % grade: IRI {v} m/km");
    // Without the lead-in (starting from rest) the same grade would read a transient: the
    // initialisation is doing work. Check by prefixing 11 m of flat road.
    let mut step = vec![0.0; (11.0 / dx) as usize];
    step.extend(grade.iter());
    assert!(
        iri_m_per_km(&step, dx) > 0.1,
        "a grade starting after a flat lead-in is felt"
    );
}

/// The 250 mm moving average: mean of round(0.25/dx) samples; spacings ≥ 0.25 m untouched.
#[test]
fn moving_average_base_is_250_mm() {
    let x: Vec<f64> = (0..100).map(|j| j as f64).collect();
    let s = smooth(&x, 0.05); // 5 samples
    assert_eq!(s.len(), 96);
    assert!((s[0] - 2.0).abs() < 1e-12);
    assert_eq!(smooth(&x, 0.25), x);
    assert!((IRI_SPEED_MPS - 22.2222).abs() < 1e-3);
}

/// IRI is linear in the profile: the same road (seed) at 4·C has twice the heights and so
/// twice the IRI, on both tracks.
#[test]
fn four_c_doubles_iri() {
    let scn = common::scenario_with(|_| {});
    let mut p = scn.base_instance(7).unwrap();
    let a = road_iri_uncached(&scn, &p);
    p.c *= 4.0;
    let b = road_iri_uncached(&scn, &p);
    // The cached, √C-scaled values are the direct ones.
    let cached = road_iri(&scn, &p);
    for t in 0..2 {
        assert!(
            (cached[t] - b[t]).abs() < 1e-12 * b[t],
            "{cached:?} vs {b:?}"
        );
    }
    println!("paper road seed 7: IRI {a:?} m/km; at 4·C {b:?} m/km");
    for t in 0..2 {
        assert!(a[t] > 0.0);
        assert!(
            (b[t] / a[t] - 2.0).abs() < 1e-9,
            "track {t}: {} vs {}",
            b[t],
            a[t]
        );
    }
    // Independent tracks: different IRI; identical tracks: equal.
    assert!((a[0] - a[1]).abs() > 1e-6);
    let same =
        common::scenario_with(|c| c.road.tracks = ridesweep::config::TrackRelation::Identical);
    let s = road_iri(&same, &same.base_instance(7).unwrap());
    assert_eq!(s[0], s[1]);
}

/// The instance columns carry the road's IRI, independent of the controller (a road property).
#[test]
fn instance_columns_carry_the_iri() {
    let names = metric_names();
    let col = |n: &str| names.iter().position(|x| x == n).unwrap();
    let scn: Scenario = common::scenario_with(|c| c.simulation.duration_s = 1.5);
    let p = scn.base_instance(3).unwrap();
    let m = run_instance_cpu(&scn, &p, 0).metrics.unwrap();
    let want = road_iri(&scn, &p);
    assert_eq!(m[col("road.iri_left")], want[0]);
    assert_eq!(m[col("road.iri_right")], want[1]);
    let mut q = p;
    q.control = ridesweep::model::ControlParams {
        active: true,
        ..q.control
    };
    q.control.tau = 0.1;
    let m2 = run_instance_cpu(&scn, &q, 0).metrics.unwrap();
    assert_eq!(m2[col("road.iri_left")], m[col("road.iri_left")]);
}
