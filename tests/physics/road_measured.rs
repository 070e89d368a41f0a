//! Measured road profiles (`[road] profile`): parsing with clean errors, resampling onto
//! the road grid, seeded offsets, and instances driving the committed example profile.

use crate::common;

use std::path::Path;

use ridesweep::road::measured::MeasuredProfile;
use ridesweep::sim::road_columns::{road_iri, road_iri_uncached};
use ridesweep::sim::{metric_names, road_grid, run_instance_cpu, Scenario};

fn parse(text: &str) -> Result<MeasuredProfile, String> {
    MeasuredProfile::parse(text, Path::new("p.csv")).map_err(|e| e.to_string())
}

#[test]
fn parses_two_and_three_columns_with_header_and_comments() {
    let p =
        parse("# a comment\ndistance_m,left_m,right_m\n0,0,1\n0.5,0.1,1.1\n1.0,0.2,1.2\n").unwrap();
    assert_eq!(p.distance, vec![0.0, 0.5, 1.0]);
    assert_eq!(p.tracks[1], vec![1.0, 1.1, 1.2]);
    // One elevation column: both tracks are it.
    let p = parse("0,0.0\n0.3,0.3\n1.0,1.0\n").unwrap();
    assert_eq!(p.tracks[0], p.tracks[1]);
    // Non-uniform spacing is linear-interpolated.
    assert!((p.height_at(0, 0.65) - 0.65).abs() < 1e-12);
    assert!((p.length() - 1.0).abs() < 1e-12);
}

#[test]
fn bad_profiles_are_refused_with_file_and_line() {
    let e = parse("0,0\n1,0\n1,0\n").unwrap_err();
    assert!(
        e.contains("p.csv") && e.contains("line 3") && e.contains("does not increase"),
        "{e}"
    );
    let e = parse("0,0\n1,nan\n").unwrap_err();
    assert!(
        e.contains("line 2") && e.contains("not a finite number"),
        "{e}"
    );
    let e = parse("0,0\n1,\n").unwrap_err();
    assert!(e.contains("line 2"), "{e}");
    let e = parse("0,0\n0.1,0\n0.2,0\n0.3,0\n5.0,0\n5.1,0\n").unwrap_err();
    assert!(e.contains("line 5") && e.contains("gap"), "{e}");
    let e = parse("0,0,0\n1,0\n").unwrap_err();
    assert!(e.contains("line 2") && e.contains("columns"), "{e}");
    let e = parse("# nothing\n").unwrap_err();
    assert!(e.contains("at least 2"), "{e}");
    let p = parse("0,0\n10,0\n").unwrap();
    let e = p.check_length(20.0, 4.0).unwrap_err().to_string();
    assert!(e.contains("shorter than"), "{e}");
}

fn example() -> Scenario {
    common::scenario_with(|c| {
        c.road.profile = Some(common::repo().join("configs/profiles/example_class_c.csv"));
    })
}

/// The grid is the profile's stretch at the instance's seeded offset, shifted to start at
/// 0: grid sample j equals the profile at offset + j·dx minus its start height (ramp aside).
#[test]
fn grid_resamples_the_profile_at_a_seeded_offset() {
    let scn = example();
    let m = scn.measured.as_ref().unwrap();
    let p = scn.base_instance(11).unwrap();
    let length = scn.road_length(p.speed);
    let off = m.offset(p.road_seed, length);
    assert!(off >= 0.0 && off + length <= m.length());
    assert_ne!(
        off,
        m.offset(12, length),
        "different seeds, different offsets"
    );
    assert_eq!(off, m.offset(11, length), "seeded");
    let g = road_grid(&scn, &p);
    let ramp = p.speed * scn.ramp_s;
    let j = ((ramp + 20.0) / g.dx) as usize;
    for t in 0..2 {
        let want = m.height_at(t, off + j as f64 * g.dx) - m.height_at(t, off);
        assert!((g.tracks[t][j] - want).abs() < 1e-12);
    }
}

/// A measured profile drives instances: finite metrics, IRI from the profile (not from C).
#[test]
fn instances_drive_the_example_profile() {
    let scn = example();
    let names = metric_names();
    let col = |n: &str| names.iter().position(|x| x == n).unwrap();
    let mut p = scn.base_instance(2).unwrap();
    let iri = road_iri(&scn, &p);
    p.c *= 4.0;
    assert_eq!(
        road_iri_uncached(&scn, &p),
        iri,
        "C does not shape a measured road"
    );
    println!("example profile, seed 2: IRI {iri:?} m/km");
    assert!(iri[0] > 0.5 && iri[0] < 20.0);
    let mut short = scn.clone();
    short.config.simulation.duration_s = 2.0;
    short.steps = (2.0 / short.dt) as u64;
    let m = run_instance_cpu(&short, &p, 0).metrics.unwrap();
    assert!(m[col("seat.a_w")] > 0.0 && m.iter().all(|v| v.is_finite()));
}

/// A config naming a profile resolves it relative to the config file; a drive longer than
/// the profile is refused when the scenario is built.
#[test]
fn config_paths_and_too_short_profiles() {
    let cfg = ridesweep::config::load_config(&common::repo().join("configs/measured_profile.toml"))
        .unwrap();
    let path = cfg.road.profile.clone().unwrap();
    assert!(path.ends_with("profiles/example_class_c.csv") && path.exists());
    let mut long = cfg.clone();
    long.simulation.duration_s = 60.0;
    let e = Scenario::new(long).unwrap_err().to_string();
    assert!(
        e.contains("shorter than") && e.contains("example_class_c.csv"),
        "{e}"
    );
}

/// Sweeping C over a measured profile is refused (C does not shape it), naming the key.
#[test]
fn sweeping_c_over_a_profile_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let profile = common::repo().join("configs/profiles/example_class_c.csv");
    let base = common::repo().join("configs/paper.toml");
    let cfg = dir.path().join("c_sweep.toml");
    std::fs::write(
        &cfg,
        format!(
            "base = {base:?}\n[road]\nprofile = {profile:?}\n[sweep]\ninstances = 2\n\
             [sweep.params]\nc = {{ dist = \"uniform\", lo = 1e-6, hi = 4e-6 }}\n"
        ),
    )
    .unwrap();
    let out_dir = dir.path().join("out");
    let out = common::ridesweep(&[
        "run",
        cfg.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
        "--backend",
        "cpu",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.contains("sweep.params.c") && err.contains("measured profile"),
        "{err}"
    );
}
