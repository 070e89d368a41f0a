//! Bad input exits non-zero with a message naming the key (and line), never a panic.

use crate::common;

use common::{edited_paper_toml, ridesweep};

fn fails_with(path: &std::path::Path, needles: &[&str]) {
    let out = ridesweep(&[
        "simulate",
        path.to_str().unwrap(),
        "--out",
        "/tmp/ridesweep-test-never",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "succeeded on bad input");
    assert_eq!(out.status.code(), Some(2), "exit code; stderr: {err}");
    assert!(!err.contains("panicked"), "panic: {err}");
    for n in needles {
        assert!(err.contains(n), "stderr lacks `{n}`: {err}");
    }
}

#[test]
fn unknown_key_is_named_with_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let p = edited_paper_toml(dir.path(), "bad.toml", |l| {
        if l.starts_with("q = 0.1") {
            l.replacen("q = ", "qq = ", 1)
        } else {
            l.to_string()
        }
    });
    fails_with(&p, &["road.qq", "unknown field", "line 32"]);
}

#[test]
fn negative_mass_zero_stiffness_and_nan_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&str, &str, &str, &[&str]); 3] = [
        (
            "m5 = ",
            "m5 = -1108.64",
            "neg.toml",
            &["model.m5", "must be > 0", "line 5"],
        ),
        (
            "k_tyre = ",
            "k_tyre = [211180.0, 0.0, 211180.0, 211180.0]",
            "zero.toml",
            &["model.k_tyre[1]", "must be > 0"],
        ),
        (
            "k_seat = ",
            "k_seat = nan",
            "nan.toml",
            &["model.k_seat", "not a finite number"],
        ),
    ];
    for (prefix, replacement, name, needles) in cases {
        let p = edited_paper_toml(dir.path(), name, |l| {
            if l.starts_with(prefix) {
                replacement.to_string()
            } else {
                l.to_string()
            }
        });
        fails_with(&p, needles);
    }
}

#[test]
fn a_step_above_the_rk4_limit_is_refused_with_the_limit() {
    let dir = tempfile::tempdir().unwrap();
    let p = edited_paper_toml(dir.path(), "dt.toml", |l| {
        if l.starts_with("dt_s = ") {
            "dt_s = 5e-4".to_string()
        } else {
            l.to_string()
        }
    });
    fails_with(&p, &["simulation.dt_s", "RK4 stability limit 3.7405e-4 s"]);
}

#[test]
fn missing_file_and_garbage_are_errors() {
    let out = ridesweep(&["simulate", "/nonexistent/ridesweep.toml"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("No such file"));
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("garbage.toml");
    std::fs::write(&p, "[model\nm5 = 3").unwrap();
    fails_with(&p, &["line 1"]);
}

#[test]
fn simulate_writes_histories_and_prints_rms() {
    let dir = tempfile::tempdir().unwrap();
    let out = ridesweep(&[
        "simulate",
        "configs/paper.toml",
        "--out",
        dir.path().to_str().unwrap(),
        "--every",
        "40",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let pelvis: f64 = text
        .lines()
        .find(|l| l.trim_start().starts_with("pelvis"))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|v| v.parse().ok())
        .expect("pelvis rms printed");
    assert!(pelvis > 1e-3 && pelvis < 1.0, "pelvis rms {pelvis}");
    let csv = std::fs::read_to_string(dir.path().join("history.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 20_000 / 40 + 1);
    assert!(
        csv.starts_with("t,road_1 [m],road_2 [m],road_3 [m],road_4 [m],acc_body_bounce [m/s^2]")
    );
    for plot in ["accelerations.svg", "road.svg"] {
        let svg = std::fs::read_to_string(dir.path().join(plot)).unwrap();
        assert!(
            svg.contains("<svg") && svg.contains("polyline"),
            "{plot} has no curve"
        );
    }
}

#[test]
fn a_config_builds_on_its_base_and_errors_name_the_right_file() {
    let dir = tempfile::tempdir().unwrap();
    let base = common::repo().join("configs/paper.toml");
    let write = |name: &str, body: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, format!("base = {:?}\n{body}", base.to_str().unwrap())).unwrap();
        p
    };
    // A value of the file replaces the base's, key by key; the rest comes from the base.
    let ok = write("fast.toml", "[simulation]\nspeed_mps = 30.0\n");
    let cfg = ridesweep::config::load_config(&ok).unwrap();
    assert_eq!(cfg.simulation.speed_mps, 30.0);
    assert_eq!(cfg.simulation.duration_s, 5.0);
    assert_eq!(cfg.model.m5, 1108.64);
    // A bad value in the file is located in the file…
    let bad = write("bad.toml", "\n[model]\nm5 = -1.0\n");
    fails_with(&bad, &["bad.toml", "line 4", "model.m5", "must be > 0"]);
    // …an unknown key too, and a missing base is named.
    let unknown = write("unknown.toml", "[road]\nqq = 1.0\n");
    fails_with(&unknown, &["unknown.toml", "qq", "unknown field"]);
    let p = dir.path().join("nobase.toml");
    std::fs::write(&p, "base = \"does-not-exist.toml\"\n").unwrap();
    fails_with(&p, &["nobase.toml", "base", "cannot read"]);
}
