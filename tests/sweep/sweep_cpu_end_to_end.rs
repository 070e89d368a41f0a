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
