//! Issue 10, `iso2631` on real-world files: the sampling rate from the whole `t` column
//! (item 9), only acceleration columns, no duplicates, no infinite results (item 10), and
//! messages that help (item 16).

use crate::common;

use ridesweep::iso2631::{evaluate_csv, evaluate_csv_columns, Weighting};
use std::path::Path;

fn csv(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// `secs` of a 4 Hz, 1 m/s² sine at `fs`, with `t` printed by `time`.
fn sine(fs: f64, secs: f64, time: impl Fn(f64) -> String) -> String {
    let mut s = String::from("t,seat\n");
    for n in 0..(fs * secs) as usize {
        let t = n as f64 / fs;
        s.push_str(&format!(
            "{},{:.6}\n",
            time(t),
            (2.0 * std::f64::consts::PI * 4.0 * t).sin()
        ));
    }
    s
}

#[test]
fn rounded_timestamps_give_the_true_rate() {
    let t = tempfile::tempdir().unwrap();
    for (fs, name, time) in [
        (
            256.0,
            "256hz.csv",
            Box::new(|t: f64| format!("{t:.6}")) as Box<dyn Fn(f64) -> String>,
        ),
        (1024.0, "1024hz.csv", Box::new(|t: f64| format!("{t:.6}"))),
        (
            1000.0,
            "epoch.csv",
            Box::new(|t: f64| format!("{:.3}", 1_700_000_000.0 + t)),
        ),
    ] {
        let p = csv(t.path(), name, &sine(fs, 60.0, time));
        let e = evaluate_csv(&p, Weighting::Wk, 0.0).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(
            (e.sample_rate_hz - fs).abs() < 1e-6 * fs,
            "{name}: {} Hz",
            e.sample_rate_hz
        );
        // A 4 Hz sine of amplitude 1: rms 1/√2.
        let rms = e.channels[0].metrics.rms;
        assert!((rms - 0.5f64.sqrt()).abs() < 0.01, "{name}: rms {rms}");
    }
    // A dropped sample is still refused, at its line.
    let mut lines: Vec<String> = sine(1000.0, 2.0, |t| format!("{t:.6}"))
        .lines()
        .map(String::from)
        .collect();
    lines.remove(500);
    let p = csv(t.path(), "gap.csv", &lines.join("\n"));
    let e = evaluate_csv(&p, Weighting::Wk, 0.0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("line 501") && e.contains("non-uniform"), "{e}");
    assert!(!e.contains("00000000"), "float noise: {e}");
}

#[test]
fn only_acceleration_columns_are_evaluated() {
    let t = tempfile::tempdir().unwrap();
    let mut s = String::from("t,acc_seat [m/s^2],acc_pitch [rad/s^2],tyre_force_1 [N],head\n");
    for n in 0..4000 {
        let t = n as f64 / 1000.0;
        let a = (2.0 * std::f64::consts::PI * 5.0 * t).sin();
        s.push_str(&format!(
            "{t:.3},{a:.6},{a:.6},{:.1},{a:.6}\n",
            3000.0 + 100.0 * a
        ));
    }
    let p = csv(t.path(), "history.csv", &s);
    let e = evaluate_csv(&p, Weighting::Wk, 0.0).unwrap();
    let names: Vec<&str> = e.channels.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["acc_seat [m/s^2]", "head"]);
    let skipped: Vec<&str> = e.skipped.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(skipped, ["acc_pitch [rad/s^2]", "tyre_force_1 [N]"]);
    // --columns picks by name (with or without the unit).
    let e = evaluate_csv_columns(&p, Weighting::Wk, 0.0, &["acc_seat".to_string()]).unwrap();
    assert_eq!(e.channels.len(), 1);
    let e = evaluate_csv_columns(&p, Weighting::Wk, 0.0, &["tyre_force_1".to_string()])
        .unwrap_err()
        .to_string();
    assert!(e.contains("not an acceleration"), "{e}");
    let e = evaluate_csv_columns(&p, Weighting::Wk, 0.0, &["nope".to_string()])
        .unwrap_err()
        .to_string();
    assert!(e.contains("no column `nope`"), "{e}");
    // simulate's own history.csv: its m, N and rad/s² columns are left alone.
    let out = t.path().join("sim");
    let o = common::ridesweep(&[
        "simulate",
        "configs/paper.toml",
        "--every",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let e = evaluate_csv(&out.join("history.csv"), Weighting::Wk, 1.0).unwrap();
    assert!(!e.channels.is_empty());
    for c in &e.channels {
        assert!(
            c.name.starts_with("acc_") && c.name.ends_with("[m/s^2]"),
            "{}",
            c.name
        );
    }
    assert!(e.skipped.iter().any(|c| c.name.starts_with("tyre_force_1")));
}

#[test]
fn duplicate_or_empty_names_and_infinite_results_are_refused() {
    let t = tempfile::tempdir().unwrap();
    let body: String = (0..1000)
        .map(|n| format!("{:.3},1.0,2.0\n", n as f64 / 1000.0))
        .collect();
    let e = evaluate_csv(
        &csv(t.path(), "dup.csv", &format!("t,seat,seat\n{body}")),
        Weighting::Wk,
        0.0,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("line 1") && e.contains("`seat` appears twice"),
        "{e}"
    );
    let e = evaluate_csv(
        &csv(t.path(), "empty.csv", &format!("t,seat,\n{body}")),
        Weighting::Wk,
        0.0,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("column 3 has no name"), "{e}");
    let huge: String = (0..3000)
        .map(|n| {
            format!(
                "{:.3},{}\n",
                n as f64 / 1000.0,
                if n % 2 == 0 { 1e80 } else { -1e80 }
            )
        })
        .collect();
    let e = evaluate_csv(
        &csv(t.path(), "huge.csv", &format!("t,seat\n{huge}")),
        Weighting::Wk,
        0.0,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("`seat`") && e.contains("inf"), "{e}");
}

#[test]
fn messages_help() {
    let t = tempfile::tempdir().unwrap();
    let p = csv(t.path(), "semi.csv", "t;seat\n0;1\n0.001;2\n");
    let e = evaluate_csv(&p, Weighting::Wk, 0.0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("semicolons"), "{e}");
    // An exponent is part of the number, not the unit.
    let o = common::ridesweep(&["iso2631", "--exposure", "1e9h", "/nonexistent.csv"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains("unknown unit"), "{err}");
    let o = common::ridesweep(&["iso2631", "--exposure", "2e1min", "--help"]);
    assert!(o.status.success());
}
