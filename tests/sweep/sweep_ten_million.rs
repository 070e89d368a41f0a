//! Issue 18's scale check: a 10⁷-instance synthetic sweep (the kept columns only, CSV, the
//! statistics from the per-part aggregates) completes under `ulimit -v 2000000` (2 GB of
//! address space, the binary's own included), i.e. nothing in run, merge of the parts'
//! aggregates, summary or report holds the table. Measured in a debug test build on this
//! 2-core machine: see the test's comment and results/bench/growth.md.

use std::process::Command;

use crate::common::sweep_fake::*;

const TEN_MILLION: &str = r#"
[sweep]
instances = 10000000
seed = 18
sampling = "random"
batch = 1048576

[[sweep.scenario]]
name = "passive"
controller = "passive"

[sweep.exceedance]
comfort_a_w = 0.315
health_zone = false
fdp_hours = []
travel = 0.1

[sweep.sensitivity]
outputs = []

[sweep.report]
metrics = ["seat.a_w", "seat.vdv"]

[sweep.output]
format = "csv"
columns = ["seat.a_w", "seat.vdv", "seat.a8", "travel_*.peak"]
"#;

#[test]
fn ten_million_synthetic_instances_run_in_two_gigabytes_of_address_space() {
    let t = tempfile::tempdir().unwrap();
    let cfg = write_config(t.path(), "ten_million.toml", TEN_MILLION);
    let out = t.path().join("o");
    let started = std::time::Instant::now();
    // --memory 64M: the statistics take the sketches' quantiles (10⁷ rows of one column are
    // 80 MB), the report its aggregates; the address-space limit is what is tested.
    let o = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -v 2000000 && exec '{}' run '{}' --out '{}' --backend synthetic --quiet --memory 64M",
            env!("CARGO_BIN_EXE_ridesweep"),
            cfg.display(),
            out.display()
        ))
        .output()
        .unwrap();
    let secs = started.elapsed().as_secs_f64();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    eprintln!("10⁷ synthetic instances under ulimit -v 2000000: {secs:.0} s");
    let manifest = read(&out.join("manifest.json"));
    assert!(manifest.contains("\"here\": 10000000"), "{manifest}");
    let summary = read(&out.join("summary.csv"));
    let row = summary
        .lines()
        .find(|l| l.starts_with("passive,metric,seat.a_w,"))
        .unwrap();
    let f: Vec<&str> = row.split(',').collect();
    assert_eq!(f[4], "10000000");
    assert!(f[16].starts_with("ddsketch"), "{row}");
    // The closed form's median seat a_w at the paper's C and speed, passive: A_W_SEAT ·
    // √(C/C_REF · v/V_REF) = 0.3 · √0.9527 = 0.29282 m/s²; the sketch's within 0.5 %, and
    // the sample median of 10⁷ lognormal values within 0.1 % of the population's.
    let median: f64 = f[9].parse().unwrap();
    let expected = 0.3 * (0.9527f64).sqrt();
    assert!(
        (median - expected).abs() < 0.007 * expected,
        "median {median}, closed form {expected}"
    );
}
