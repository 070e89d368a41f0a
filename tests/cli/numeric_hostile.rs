//! Issue 17, numbers a vehicle cannot have: τ = 0 and values that hung the eigen-solver
//! (item 2), counts that overflowed (item 6), a day of more than 24 h (item 10), records
//! too short (item 13) or with two time columns (item 14), absurd but finite inputs that
//! printed NaN (item 15), `freq` ranges that failed after writing (item 16), limits files
//! with NaN or disordered ranges (item 17) and messages that did not name the rule (item 22).

use crate::hostile_support;

use hostile_support::{paper_with, profile_csv, ridesweep, run_limited, s, sine_csv};

/// Limit for commands that answer at once (a hang shows as a timeout, not a stuck test).
const QUICK_S: f64 = 60.0;

#[test]
fn item2_tau_zero_and_huge_values_are_refused_never_hang() {
    let t = tempfile::tempdir().unwrap();
    // A passive config with τ = 0, asked for its sliding-mode model from the command line.
    let tau0 = paper_with(t.path(), "tau0.toml", &[("tau = ", "tau = 0.0")], "");
    for cmd in ["modes", "simulate"] {
        let mut args = vec![cmd, s(&tau0), "--controller", "sliding-mode"];
        let out = t.path().join("sim");
        if cmd == "simulate" {
            args.extend(["--out", s(&out)]);
        }
        ridesweep(&args, QUICK_S).refused_with(&format!("{cmd} with τ = 0"), &["controller.tau"]);
    }
    let cases: [(&str, (&str, &str), &str); 4] = [
        ("τ = 1e-300 s", ("tau = ", "tau = 1e-300"), "controller.tau"),
        (
            "Γ = 1e300 1/s",
            ("gamma = ", "gamma = [1e300, 500.0, 500.0]"),
            "controller.gamma[0]",
        ),
        ("m5 = 1e100 kg", ("m5 = ", "m5 = 1e100"), "model.m5"),
        ("m5 = 1e308 kg", ("m5 = ", "m5 = 1e308"), "model.m5"),
    ];
    for (what, edit, key) in cases {
        let cfg = paper_with(
            t.path(),
            "c.toml",
            &[edit, ("kind = ", "kind = \"sliding_mode\"")],
            "",
        );
        for cmd in ["modes", "calibrate"] {
            let overlay = t.path().join("overlay.toml");
            let mut args = vec![cmd, s(&cfg)];
            if cmd == "calibrate" {
                args.extend(["--out", s(&overlay)]);
            }
            ridesweep(&args, QUICK_S).refused_with(&format!("{cmd}, {what}"), &[key, "c.toml"]);
            assert!(!overlay.exists(), "{what}: no overlay written");
        }
    }
}

#[test]
fn item2_the_eigen_solver_has_an_iteration_limit() {
    use nalgebra::DMatrix;
    // A matrix with a non-finite entry never converges: an error, not a spin.
    let mut a = DMatrix::<f64>::identity(44, 44);
    a[(3, 7)] = f64::INFINITY;
    let e = ridesweep::model::eigen::eigenvalues(&a).expect_err("inf entry");
    assert!(e.to_string().contains("non-finite"), "{e}");
    a[(3, 7)] = f64::NAN;
    assert!(ridesweep::model::eigen::eigenvalues(&a).is_err());
    // A well-posed matrix still gives its eigenvalues.
    let b = DMatrix::from_fn(3, 3, |i, j| if i == j { -(i as f64 + 1.0) } else { 0.0 });
    let mut ev: Vec<f64> = ridesweep::model::eigen::eigenvalues(&b)
        .unwrap()
        .iter()
        .map(|l| l.re)
        .collect();
    ev.sort_by(f64::total_cmp);
    assert_eq!(ev, [-3.0, -2.0, -1.0]);
}

#[test]
fn item6_instance_counts_beyond_the_counters_get_runs_size_error() {
    let cfg = "configs/paper.toml";
    let max = "18446744073709551615";
    let cases: [&[&str]; 4] = [
        &["validate", cfg, "--instances", max],
        &["bench", cfg, "--instances", max],
        &["bench", cfg, "--scan", max],
        &["validate", cfg, "--instances", "10000000000"],
    ];
    for args in cases {
        let o = ridesweep(args, QUICK_S);
        let flag = if args.contains(&"--scan") {
            "--scan"
        } else {
            "--instances"
        };
        o.refused_with(&format!("{args:?}"), &[flag, "counters"]);
    }
    // Below the counters' limit but beyond what validate holds in memory at once.
    ridesweep(&["validate", cfg, "--instances", "50000000"], QUICK_S)
        .refused_with("5e7 instances", &["--instances", "memory"]);
}

#[test]
fn item10_a_daily_exposure_beyond_24_h_is_refused_by_the_config() {
    let t = tempfile::tempdir().unwrap();
    for v in ["1e300", "25.0"] {
        let cfg = paper_with(
            t.path(),
            "c.toml",
            &[("daily_exposure_h", &format!("daily_exposure_h = {v}"))],
            "",
        );
        ridesweep(&["modes", s(&cfg)], QUICK_S).refused_with(
            &format!("daily_exposure_h = {v}"),
            &["assessment.daily_exposure_h", "24"],
        );
    }
}

#[test]
fn item13_a_record_shorter_than_1_s_is_warned_of() {
    let t = tempfile::tempdir().unwrap();
    let short = sine_csv(t.path(), "short.csv", "t,seat", 1000.0, 0.3);
    let o = ridesweep(&["iso2631", s(&short)], QUICK_S);
    o.ok("iso2631 on 0.3 s");
    assert!(
        o.stderr.contains("WARNING") && o.stderr.contains("1 s"),
        "{}",
        o.stderr
    );
    let long = sine_csv(t.path(), "long.csv", "t,seat", 1000.0, 3.0);
    let o = ridesweep(&["iso2631", s(&long)], QUICK_S);
    o.ok("iso2631 on 3 s");
    assert!(!o.stderr.contains("WARNING"), "{}", o.stderr);
}

#[test]
fn item14_two_time_columns_are_refused() {
    let t = tempfile::tempdir().unwrap();
    let csv = sine_csv(t.path(), "two_t.csv", "t [s],t,seat", 1000.0, 3.0);
    ridesweep(&["iso2631", s(&csv)], QUICK_S)
        .refused_with("t [s],t,seat", &["two_t.csv", "`t` appears twice"]);
}

#[test]
fn item15_absurd_finite_inputs_are_errors_naming_the_input_not_nan() {
    let t = tempfile::tempdir().unwrap();
    let k = paper_with(
        t.path(),
        "k.toml",
        &[("k_body = ", "k_body = [ 1e300, 52621.0, 52621.0, 52621.0, 52621.0, 877.0, 877.0, 877.0, 52621.0, 97542.0, 97542.0 ]")],
        "",
    );
    let overlay = t.path().join("overlay.toml");
    for args in [
        vec!["modes", s(&k)],
        vec!["simulate", s(&k), "--out", s(&t.path().join("sim"))],
        vec!["calibrate", s(&k), "--out", s(&overlay)],
    ] {
        ridesweep(&args, QUICK_S).refused_with(&format!("{args:?}"), &["model.k_body[0]"]);
    }
    assert!(!overlay.exists());
    ridesweep(
        &[
            "freq",
            "configs/paper.toml",
            "--fmin",
            "1e-100",
            "--out",
            s(&t.path().join("f")),
        ],
        QUICK_S,
    )
    .refused_with("--fmin 1e-100", &["--fmin"]);
    // A profile ×1e300: refused naming the file.
    let p = profile_csv(t.path(), "huge.csv", 400.0, 1e300);
    let line = format!("tracks = \"independent\"\nprofile = \"{}\"", s(&p));
    let cfg = paper_with(t.path(), "p.toml", &[("tracks = ", &line)], "");
    ridesweep(&["modes", s(&cfg)], QUICK_S).refused_with("profile ×1e300", &["huge.csv"]);
}

#[test]
fn item16_freq_refuses_its_range_before_writing_anything() {
    let t = tempfile::tempdir().unwrap();
    for (flag, v) in [("--points", "2"), ("--fmax", "inf"), ("--fmin", "nan")] {
        let out = t.path().join(format!("f{}", flag.trim_start_matches('-')));
        ridesweep(
            &["freq", "configs/paper.toml", flag, v, "--out", s(&out)],
            QUICK_S,
        )
        .refused_with(&format!("freq {flag} {v}"), &[flag]);
        assert!(!out.exists(), "freq {flag} {v}: nothing written");
    }
}

#[test]
fn item17_limits_files_with_nan_or_disordered_values_are_refused() {
    let t = tempfile::tempdir().unwrap();
    let csv = sine_csv(t.path(), "sine.csv", "t,seat", 1000.0, 3.0);
    let default_ranges =
        "[[0.0, 0.315], [0.315, 0.63], [0.5, 1.0], [0.8, 1.6], [1.25, 2.5], [2.0, inf]]";
    let cases = [
        (
            "comfort_ranges_ms2",
            format!(
                "comfort_ranges_ms2 = {}",
                default_ranges.replace("0.63]", "nan]")
            ),
        ),
        (
            "comfort_ranges_ms2",
            format!(
                "comfort_ranges_ms2 = {}",
                default_ranges.replace("[0.5, 1.0]", "[0.1, 0.2]")
            ),
        ),
        (
            "fdp_durations_h",
            "fdp_durations_h = [1.0, inf]\nfdp_flat_ms2 = [1.0, 0.5]".into(),
        ),
        ("crest_factor_max", "crest_factor_max = nan".into()),
        ("mtvv_ratio_max", "mtvv_ratio_max = -1.0".into()),
    ];
    for (key, text) in cases {
        let limits = t.path().join("limits.toml");
        std::fs::write(&limits, &text).unwrap();
        ridesweep(&["iso2631", s(&csv), "--limits", s(&limits)], QUICK_S)
            .refused_with(&format!("limits `{text}`"), &[key, "limits.toml"]);
    }
}

#[test]
fn item22_messages_name_the_input_and_the_rule() {
    let t = tempfile::tempdir().unwrap();
    let csv = sine_csv(t.path(), "sine.csv", "t,seat", 1000.0, 3.0);
    let cases = [
        ("1e400h", "not a finite number"),
        ("nanh", "no number before the unit"),
        ("1e300h", "at most 24 h"),
        ("1e-300h", "at least 1 s"),
    ];
    for (v, rule) in cases {
        let o = ridesweep(&["iso2631", s(&csv), "--exposure", v], QUICK_S);
        o.refused_with(&format!("--exposure {v}"), &[v, rule]);
        // Never 300 digits for 1e300.
        assert!(!o.stderr.contains("0000000000"), "{}", o.stderr);
    }
    let o = ridesweep(&["iso2631", s(&csv), "--start", "1e300"], QUICK_S);
    o.refused_with("--start 1e300", &["start time"]);
    assert!(!o.stderr.contains("0000000000"), "{}", o.stderr);
    // A 1 GHz file of a few thousand rows is too short, not "leaves no samples".
    let ghz = sine_csv(t.path(), "ghz.csv", "t,seat", 1e9, 4e-6);
    let o = ridesweep(&["iso2631", s(&ghz)], QUICK_S);
    assert!(o.crashed().is_none(), "{o:?}");
    if o.code == Some(2) {
        assert!(!o.stderr.contains("leaves no samples"), "{}", o.stderr);
        assert!(o.stderr.contains("ghz.csv"), "{}", o.stderr);
    }
    // A record on standard input (not seekable) is read, not an "Illegal seek".
    let mut c = hostile_support::bin();
    c.args(["iso2631", "/dev/stdin"]);
    let o = run_limited(c, Some(&std::fs::read(&csv).unwrap()), QUICK_S);
    o.ok("iso2631 /dev/stdin");
    assert!(o.stdout.contains("seat"), "{}", o.stdout);
}
