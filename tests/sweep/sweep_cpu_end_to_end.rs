//! End to end with the real CPU backend on a tiny, short sweep: physics in, finite
//! metrics and the standard files out, reproducible byte for byte, and the controller
//! visibly acting on the common roads.

use crate::common::sweep_fake::*;
use ridesweep::cli::run_cmd;

const TINY: &str = r#"
[sweep]
instances = 3
seed = 11
sampling = "random"
batch = 4
[sweep.params]
speed = { dist = "uniform", lo = 15.0, hi = 25.0 }
[[sweep.scenario]]
name = "passive"
controller = "passive"
[[sweep.scenario]]
name = "smc"
controller = "sliding_mode"
tau = 0.05
"#;

#[test]
fn tiny_cpu_sweep_is_reproducible_and_complete() {
    let t = tempfile::tempdir().unwrap();
    // 1.5 s: the metrics window opens after the 0.5 s ramp and the axle delay.
    let cfg = t.path().join("tiny.toml");
    std::fs::write(&cfg, config_text(TINY)).unwrap();
    let mut args = run_args(&cfg, &t.path().join("a"));
    args.backend = run_cmd::BackendArg::Cpu;
    run_cmd::run(&args).unwrap();
    args.out = Some(t.path().join("b"));
    run_cmd::run(&args).unwrap();
    let a = read(&t.path().join("a/instances.csv"));
    assert_eq!(a, read(&t.path().join("b/instances.csv")));
    let lines: Vec<&str> = a.lines().collect();
    assert_eq!(lines.len(), 7);
    let head: Vec<&str> = lines[0].split(',').collect();
    let col = |name: &str| head.iter().position(|h| *h == name).unwrap();
    let (status, aw, steps) = (col("status"), col("seat.a_w"), col("steps"));
    let mut a_w = Vec::new();
    for l in &lines[1..] {
        let f: Vec<&str> = l.split(',').collect();
        assert_eq!(f[status], "ok", "{l}");
        assert_eq!(f[steps], "6000", "1.5 s at 2.5e-4 s");
        let v: f64 = f[aw].parse().unwrap();
        assert!(v.is_finite() && v > 0.0, "seat a_w {v}");
        a_w.push(v);
    }
    // The same road and speed, with and without the controller, give different seats.
    assert!(a_w.chunks(2).all(|p| p[0] != p[1]), "{a_w:?}");
    for f in [
        "summary.csv",
        "manifest.json",
        "report.md",
        "diverged.csv",
        "sensitivity.csv",
    ] {
        assert!(t.path().join("a").join(f).exists(), "{f} missing");
    }
    let manifest: serde_json::Value =
        serde_json::from_str(&read(&t.path().join("a/manifest.json"))).unwrap();
    assert_eq!(manifest["backends"][0]["kind"], "cpu");
    assert_eq!(manifest["counts"]["total"], 6);
    assert!(
        !t.path().join("a/parts").exists(),
        "part files are removed once joined"
    );
}

/// The paper's gains with τ = 0.01 s (linearly unstable, Re λ ≈ +0.61 1/s) over a 400 s
/// drive (issue 28): before the bounds of plausibility this instance finished `ok` with
/// 5·10³ m of travel and the report said "0 diverged".
const UNSTABLE_400_S: &str = r#"
[sweep]
instances = 1
seed = 3
sampling = "random"
[sweep.params]
speed = 20.0
[[sweep.scenario]]
name = "smc_tau_0_01"
controller = "sliding_mode"
tau = 0.01
"#;

#[test]
fn an_instance_beyond_a_bound_of_plausibility_is_counted_diverged_by_the_report() {
    let t = tempfile::tempdir().unwrap();
    let cfg = t.path().join("unstable.toml");
    let text = config_text(UNSTABLE_400_S).replace("duration_s = 1.5", "duration_s = 400.0");
    assert!(text.contains("duration_s = 400.0"));
    std::fs::write(&cfg, text).unwrap();
    let out = t.path().join("run");
    let mut args = run_args(&cfg, &out);
    args.backend = run_cmd::BackendArg::Cpu;
    run_cmd::run(&args).unwrap();
    let diverged = read(&out.join("diverged.csv"));
    assert!(
        diverged.contains("bound of plausibility"),
        "the message names the bound: {diverged}"
    );
    let manifest: serde_json::Value =
        serde_json::from_str(&read(&out.join("manifest.json"))).unwrap();
    assert_eq!(manifest["counts"]["diverged"], 1, "{}", manifest["counts"]);
    assert_eq!(manifest["counts"]["ok"], 0);
    // The report's stability table: one unstable setting, one instance, one diverged.
    let report = read(&out.join("report.md"));
    let head = "| τ (s) | settings | unstable (max Re λ > 0) |";
    let row = report
        .lines()
        .skip_while(|l| !l.starts_with(head))
        .nth(2)
        .unwrap_or_else(|| panic!("no stability table:\n{report}"));
    let cells: Vec<&str> = row.split('|').map(str::trim).collect();
    assert_eq!(
        (cells[2], cells[3], cells[5], cells[6]),
        ("1", "1", "1", "1"),
        "settings, unstable, instances, diverged: {row}"
    );
}
