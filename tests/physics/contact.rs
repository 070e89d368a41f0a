//! Where the linear model stops being true (issue 28, `shared/spec/contact.md`): static
//! wheel loads against an independent static solve, unilateral tyres and bump stops that
//! change nothing while they are not touched, a wheel on a harmonic road against the
//! closed-form lift-off share, a car in free fall, the regime columns when dt is halved,
//! the lanes against the scalar reference with lift-off and stop contact, and the bounds of
//! plausibility on the paper's unstable τ = 0.01 s controller.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

use crate::common;
use ridesweep::analysis::freq_response::accel_transfer;
use ridesweep::config::Config;
use ridesweep::model::description::{Point, DOF_PITCH, DOF_ROLL, N_DOF};
use ridesweep::model::static_load::{lever_arm_loads, GRAVITY};
use ridesweep::model::{
    linearise, static_loads, BumpStopsConfig, ControlParams, ModelDescription, TyreContact,
};
use ridesweep::sim::cpu_backend::{run_instance_on, unit_roads};
use ridesweep::sim::{
    integrate_instance, metric_names, road_grid, Backend, CpuBackend, InstanceOutcome,
    InstanceParams, Scenario,
};

/// The deflection row of a link end: z = b·q (linearised), the road counting 0.
fn end_row(p: Point) -> DVector<f64> {
    let mut b = DVector::zeros(N_DOF);
    match p {
        Point::Dof(i) => b[i] = 1.0,
        Point::Body { p, r } => {
            b[0] = 1.0;
            b[DOF_PITCH] = p;
            b[DOF_ROLL] = r;
        }
        Point::Road { .. } => {}
    }
    b
}

/// An independent static solve: K = Σ k·b bᵀ assembled from the links by hand (no
/// linearisation of the right-hand side), K q = −m g on every vertical DOF; each tyre's
/// load −k·(z_wheel − 0).
fn hand_static_tyre_loads(desc: &ModelDescription) -> ([f64; 4], f64) {
    let mut k = DMatrix::zeros(N_DOF, N_DOF);
    for l in &desc.links {
        let b = end_row(l.upper) - end_row(l.lower);
        k += &b * b.transpose() * l.k;
    }
    let f = DVector::from_fn(N_DOF, |i, _| {
        if i == DOF_PITCH || i == DOF_ROLL {
            0.0
        } else {
            -desc.inertia[i] * GRAVITY
        }
    });
    let q = k.lu().solve(&f).expect("K is regular");
    let loads = std::array::from_fn(|c| {
        let l = &desc.links[4 + c];
        -l.k * (end_row(l.upper) - end_row(l.lower)).dot(&q)
    });
    (loads, -f.sum())
}

#[test]
fn static_wheel_loads_equal_an_independent_solve_and_carry_the_weight() {
    let desc = ModelDescription::from_config(&common::paper_config().model);
    let s = static_loads(&desc).unwrap();
    let (hand, weight) = hand_static_tyre_loads(&desc);
    println!("static wheel loads (N): {:?}, by hand {hand:?}", s.tyre);
    for c in 0..4 {
        assert!(s.tyre[c] > 0.0, "corner {} carries {} N", c + 1, s.tyre[c]);
        assert!(
            (s.tyre[c] - hand[c]).abs() <= 1e-6 * weight,
            "corner {}: {} N vs {} N by hand",
            c + 1,
            s.tyre[c],
            hand[c]
        );
    }
    let sum: f64 = s.tyre.iter().sum();
    assert!(
        (sum - s.weight).abs() <= 1e-9 * s.weight,
        "{sum} N vs weight {}",
        s.weight
    );
    assert!((s.weight - weight).abs() <= 1e-9 * weight);
    // The lever-arm estimate leaves out the seat and the occupant (about 1.2 kN, mostly
    // over corner 1): each corner within that share, and their sum short by exactly it.
    let lever = lever_arm_loads(&desc);
    let seat_and_occupant: f64 = desc.inertia[7..].iter().sum::<f64>() * GRAVITY;
    for c in 0..4 {
        let d = s.tyre[c] - lever[c];
        assert!(
            (-0.05 * seat_and_occupant..=seat_and_occupant).contains(&d),
            "corner {}: {} N vs lever arms {} N",
            c + 1,
            s.tyre[c],
            lever[c]
        );
    }
    let short = sum - lever.iter().sum::<f64>();
    assert!((short - seat_and_occupant).abs() <= 1e-6 * sum);
}

#[test]
fn a_car_that_does_not_stand_on_four_wheels_is_flagged_and_refused() {
    let mut cfg = common::paper_config();
    // The seat and occupant 30 m ahead of the centre of mass tip the car onto its nose.
    cfg.model.s_y = 30.0;
    let desc = ModelDescription::from_config(&cfg.model);
    let sanity = ridesweep::analysis::sanity::sanity_report(&desc);
    let rear: Vec<&String> = sanity
        .flags
        .iter()
        .filter(|f| f.contains("does not stand on four wheels"))
        .collect();
    assert!(!rear.is_empty(), "flags: {:?}", sanity.flags);
    assert!(sanity.static_wheel_loads_n[2] <= 0.0 && sanity.static_wheel_loads_n[3] <= 0.0);
    assert!(
        Scenario::new(cfg.clone()).is_ok(),
        "a linear tyre may still be simulated"
    );
    cfg.model.tyre_contact = TyreContact::Unilateral;
    let err = Scenario::new(cfg).unwrap_err().to_string();
    assert!(
        err.contains("model.tyre_contact") && err.contains("corner 3"),
        "{err}"
    );
}

/// The paper's car on its class A road at 20 m/s, with unilateral tyres and bump stops.
fn contact_config(cfg: &mut Config) {
    cfg.model.tyre_contact = TyreContact::Unilateral;
    cfg.model.bump_stops = Some(BumpStopsConfig::default());
}

fn assert_rows_bitwise(what: &str, a: &[InstanceOutcome], b: &[InstanceOutcome]) {
    let names = metric_names();
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        let (x, y) = (x.metrics.as_ref().unwrap(), y.metrics.as_ref().unwrap());
        for (k, (u, v)) in x.iter().zip(y).enumerate() {
            assert!(
                u.to_bits() == v.to_bits(),
                "{what} #{i} {}: {u:e} vs {v:e}",
                names[k]
            );
        }
    }
}

fn batch_of(scn: &Scenario, n: u32) -> Vec<InstanceParams> {
    (0..n)
        .map(|s| scn.base_instance(1000 + s).unwrap())
        .collect()
}

fn scalar(scn: &Scenario, batch: &[InstanceParams]) -> Vec<InstanceOutcome> {
    let roads = unit_roads(scn, batch);
    let run =
        |(i, p): (usize, &InstanceParams)| run_instance_on(scn, p, &roads[&p.road_seed], i as u64);
    batch.iter().enumerate().map(run).collect()
}

#[test]
fn untouched_contact_laws_change_no_bit_on_the_papers_road() {
    let linear = common::scenario_with(|c| c.simulation.duration_s = 3.0);
    let contact = common::scenario_with(|c| {
        c.simulation.duration_s = 3.0;
        contact_config(c);
    });
    let batch = batch_of(&linear, 6);
    let (lin, con) = (
        CpuBackend::default()
            .run_batch(&linear, &batch, &|_| {})
            .unwrap(),
        CpuBackend::default()
            .run_batch(&contact, &batch, &|_| {})
            .unwrap(),
    );
    let regime = metric_names()
        .iter()
        .position(|n| n == "regime.code")
        .unwrap();
    for o in &con {
        assert_eq!(
            o.metrics.as_ref().unwrap()[regime],
            0.0,
            "no lift-off, no stop"
        );
    }
    assert_rows_bitwise("lanes: unilateral + stops vs linear", &con, &lin);
    assert_rows_bitwise(
        "scalar: unilateral + stops vs linear",
        &scalar(&contact, &batch),
        &scalar(&linear, &batch),
    );
}

/// A profile file of a sinusoid of amplitude `amp` (m) and wavelength `wavelength` (m) on
/// both tracks, `length` m long at 10 mm spacing.
fn sinusoid_profile(
    dir: &std::path::Path,
    amp: f64,
    wavelength: f64,
    length: f64,
) -> std::path::PathBuf {
    use std::fmt::Write;
    let mut s = String::from("# test sinusoid\ndistance_m,left_m,right_m\n");
    let n = (length / 0.01) as usize;
    for i in 0..=n {
        let x = i as f64 * 0.01;
        let z = amp * (std::f64::consts::TAU * x / wavelength).sin();
        let _ = writeln!(s, "{x:.2},{z:.9},{z:.9}");
    }
    let path = dir.join("sinusoid.csv");
    std::fs::write(&path, s).unwrap();
    path
}

const SPEED: f64 = 20.0;
const WAVELENGTH: f64 = 2.5;

/// Dynamic tyre force amplitude per corner (N per m of road amplitude) of the linearised
/// passive car driving a sinusoid of `WAVELENGTH` at `SPEED` on both tracks: the frequency
/// domain's steady state, the rear axle delayed by (a + b)/V.
fn tyre_force_gain(desc: &ModelDescription) -> [f64; 4] {
    let w = std::f64::consts::TAU * SPEED / WAVELENGTH;
    let lin = linearise(desc, &ControlParams::passive());
    let h = accel_transfer(&lin, N_DOF, w).unwrap();
    let delay = Complex64::from_polar(1.0, -w * desc.wheelbase / SPEED);
    let u: [Complex64; 4] = std::array::from_fn(|c| if c < 2 { 1.0.into() } else { delay });
    std::array::from_fn(|c| {
        let wheel = 3 + c;
        let acc: Complex64 = (0..4).map(|j| h[(wheel, j)] * u[j]).sum();
        let y = acc / Complex64::new(-w * w, 0.0);
        desc.links[4 + c].k * (y - u[c]).norm()
    })
}

fn harmonic_scenario(dir: &std::path::Path, tyres: TyreContact) -> (Scenario, [f64; 4], f64) {
    let desc = ModelDescription::from_config(&common::paper_config().model);
    let fs = static_loads(&desc).unwrap().tyre;
    let gain = tyre_force_gain(&desc);
    // The corner that lifts most at 1.6 × its static load; the others by their own gains.
    let amp = 1.6
        * (0..4)
            .map(|c| fs[c] / gain[c])
            .fold(f64::INFINITY, f64::min);
    let profile = sinusoid_profile(dir, amp, WAVELENGTH, 300.0);
    let scn = common::scenario_with(|c| {
        c.road.profile = Some(profile);
        c.simulation.speed_mps = SPEED;
        c.simulation.duration_s = 12.0;
        c.simulation.metrics_start_s = Some(6.0);
        c.model.tyre_contact = tyres;
    });
    (scn, gain.map(|g| g * amp), amp)
}

fn column(o: &InstanceOutcome, name: &str) -> f64 {
    let k = metric_names().iter().position(|n| n == name).unwrap();
    o.metrics.as_ref().unwrap()[k]
}

#[test]
fn a_linear_tyre_on_a_harmonic_road_would_pull_for_the_closed_form_share_of_each_cycle() {
    let dir = tempfile::tempdir().unwrap();
    let (scn, force_amp, amp) = harmonic_scenario(dir.path(), TyreContact::Linear);
    let p = scn.base_instance(7).unwrap();
    let o = CpuBackend::default()
        .run_batch(&scn, &[p], &|_| {})
        .unwrap()
        .remove(0);
    let w = std::f64::consts::TAU * SPEED / WAVELENGTH;
    let cycles = 6.0 * SPEED / WAVELENGTH;
    let mut lifted = 0;
    for c in 0..4 {
        let fs = column(&o, &format!("tyre_load_{}.static", c + 1));
        let ratio = (fs / force_amp[c]).min(1.0);
        let share = ratio.acos() / std::f64::consts::PI;
        let got = column(&o, &format!("airborne_{}.share", c + 1));
        let longest = column(&o, &format!("airborne_{}.longest_s", c + 1));
        let liftoffs = column(&o, &format!("airborne_{}.liftoffs", c + 1));
        let min_load = column(&o, &format!("tyre_load_{}.min", c + 1));
        println!(
            "corner {}: road {amp:.4} m, force amplitude {:.0} N, static {fs:.0} N: share {got:.4} \
             (closed form {share:.4}), longest {longest:.4} s ({:.4}), {liftoffs} lift-offs, \
             min load {min_load:.0} N ({:.0})",
            c + 1,
            force_amp[c],
            2.0 * ratio.acos() / w,
            fs - force_amp[c]
        );
        assert!(
            (got - share).abs() <= 0.006,
            "corner {}: share {got} vs {share}",
            c + 1
        );
        assert!((min_load - (fs - force_amp[c])).abs() <= 0.01 * fs);
        if share > 0.0 {
            lifted += 1;
            assert!((longest - 2.0 * ratio.acos() / w).abs() <= 3.0 * scn.dt);
            assert!(
                (liftoffs - cycles).abs() <= 1.0,
                "{liftoffs} lift-offs in {cycles} cycles"
            );
        } else {
            assert_eq!(liftoffs, 0.0);
        }
    }
    assert!(lifted >= 1);
    assert_eq!(column(&o, "regime.code"), 1.0, "airborne");
}

#[test]
fn a_unilateral_tyre_never_pulls_and_a_car_in_free_flight_falls_at_g() {
    let dir = tempfile::tempdir().unwrap();
    let (mut scn, _, _) = harmonic_scenario(dir.path(), TyreContact::Unilateral);
    let fs = scn.static_tyre;
    let p = scn.base_instance(7).unwrap();
    let o = CpuBackend::default()
        .run_batch(&scn, &[p], &|_| {})
        .unwrap()
        .remove(0);
    let mut off = 0;
    for c in 1..=4 {
        let min_load = column(&o, &format!("tyre_load_{c}.min"));
        assert!(min_load >= 0.0, "corner {c}: a total load of {min_load} N");
        // A wheel off the road carries exactly nothing: the preload, not a negative load.
        if column(&o, &format!("airborne_{c}.share")) > 0.0 {
            assert_eq!(min_load, 0.0, "corner {c}");
            off += 1;
        }
    }
    assert!(off >= 1, "a wheel leaves the road");
    // Twice the road: all four wheels leave it at once for some samples; there the only
    // vertical force on the car is its weight, so Σ m·a over the vertical DOFs is −W.
    let profile = sinusoid_profile(dir.path(), 0.06, WAVELENGTH, 300.0);
    scn.config.road.profile = Some(profile);
    let scn = Scenario::new(scn.config.clone()).unwrap();
    let weight: f64 = fs.iter().sum();
    let (mut flights, mut worst) = (0u64, 0.0f64);
    integrate_instance(&scn, &p, &road_grid(&scn, &p), 0, |s| {
        if (0..4).all(|c| s.extras.tyre_force[c] == -fs[c]) {
            flights += 1;
            let force: f64 = (0..N_DOF)
                .filter(|&i| i != DOF_PITCH && i != DOF_ROLL)
                .map(|i| scn.model.inertia[i] * s.accel(i))
                .sum();
            worst = worst.max((force + weight).abs() / weight);
        }
    })
    .unwrap();
    println!("{flights} samples with all four wheels off the road; Σ m·a + W within {worst:.2e} W");
    assert!(flights > 10, "{flights} samples in free flight");
    assert!(worst <= 1e-9, "free flight: Σ m·a = −W to {worst:e}");
}

/// The paper's passive car on a class D road at 25 m/s with unilateral tyres and bump
/// stops of 3 cm (so that both laws act), drive `duration` s, step `dt` s.
fn rough(duration: f64, dt: f64) -> Scenario {
    common::scenario_with(|c| {
        c.road.c = None;
        c.road.class = Some("D".into());
        c.simulation.speed_mps = 25.0;
        c.simulation.duration_s = duration;
        c.simulation.dt_s = dt;
        contact_config(c);
        let stops = c.model.bump_stops.as_mut().unwrap();
        stops.jounce_clearance_m = [0.03; 4];
        stops.rebound_clearance_m = [0.03; 4];
    })
}

#[test]
fn lanes_equal_the_scalar_reference_with_lift_off_and_stop_contact() {
    let scn = rough(3.0, 2.5e-4);
    let batch = batch_of(&scn, 5);
    let lanes = CpuBackend::default()
        .run_batch(&scn, &batch, &|_| {})
        .unwrap();
    let airborne = lanes
        .iter()
        .filter(|o| column(o, "regime.code") == 3.0)
        .count();
    assert!(
        airborne >= 3,
        "{airborne} of 5 with lift-off and stop contact"
    );
    assert_rows_bitwise(
        "lanes vs scalar with contact",
        &lanes,
        &scalar(&scn, &batch),
    );
}

/// The change of the regime columns and of the seat's a_w when dt is halved, on a rough
/// road with lift-off and stop contact: RK4 steps over the kinks of both laws, so it loses
/// its fourth order there; the bounds below hold the measured changes with room.
#[test]
fn halving_dt_moves_the_regime_columns_and_seat_a_w_within_stated_bounds() {
    let (coarse, fine) = (rough(8.0, 2.5e-4), rough(8.0, 1.25e-4));
    let batch = batch_of(&coarse, 4);
    let a = CpuBackend::default()
        .run_batch(&coarse, &batch, &|_| {})
        .unwrap();
    let b = CpuBackend::default()
        .run_batch(&fine, &batch, &|_| {})
        .unwrap();
    let (mut share, mut a_w, mut liftoffs) = (0.0f64, 0.0f64, 0.0f64);
    for (x, y) in a.iter().zip(&b) {
        share = share.max(
            (column(x, "regime.airborne_share_max") - column(y, "regime.airborne_share_max")).abs(),
        );
        a_w = a_w.max((column(x, "seat.a_w") / column(y, "seat.a_w") - 1.0).abs());
        let (lx, ly) = (
            column(x, "regime.liftoffs_max"),
            column(y, "regime.liftoffs_max"),
        );
        liftoffs = liftoffs.max((lx - ly).abs() / ly.max(1.0));
        assert!(column(y, "regime.airborne_share_max") > 0.0);
    }
    println!(
        "dt 2.5e-4 → 1.25e-4 s: airborne share changes by {share:.2e} (absolute), seat a_w by \
         {a_w:.2e} (relative), lift-offs by {liftoffs:.2e} (relative)"
    );
    assert!(share <= 2e-3, "airborne share moved {share}");
    assert!(a_w <= 5e-3, "seat a_w moved {a_w}");
    assert!(liftoffs <= 0.05, "lift-offs moved {liftoffs}");
}

/// The paper's gains with τ = 0.01 s (linearly unstable, Re λ ≈ +0.61 1/s) over a 400 s
/// drive: before the bounds of plausibility this finished `ok` with 5·10³ m of travel.
#[test]
fn the_unstable_paper_controller_is_stopped_at_a_bound_of_plausibility() {
    let scn = common::scenario_with(|c| {
        c.controller.kind = ridesweep::config::ControllerKind::SlidingMode;
        c.controller.tau = 0.01;
        c.simulation.duration_s = 400.0;
    });
    let p = scn.base_instance(3).unwrap();
    let o = CpuBackend::default()
        .run_batch(&scn, &[p], &|_| {})
        .unwrap()
        .remove(0);
    let d = o.metrics.expect_err("diverged");
    println!(
        "diverged at step {} (t = {} s): {}",
        d.step, d.time_s, d.message
    );
    assert!(d.message.contains("bound of plausibility"), "{}", d.message);
    assert!(d.time_s > 1.0 && d.time_s < 400.0);
    assert_eq!(
        o.steps_taken + 1,
        d.step,
        "stopped at the sample that crossed"
    );
}
