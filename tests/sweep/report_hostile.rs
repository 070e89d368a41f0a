//! Issue 10 item 17, reports a reader can trust: units in summary.csv, the report's
//! tables and plot axes; FDP allowances at the table's end shown as "> 24 h"; categories
//! counted, not averaged; names as the config spells them; Sobol' indices from too few
//! samples flagged.

use crate::common::sweep_fake::*;
use ridesweep::sweep::{self, RunOptions, Shard};

const SMALL_SALTELLI: &str = r#"
[sweep]
instances = 8
seed = 3
sampling = "saltelli"
batch = 64
[sweep.params]
speed = { dist = "uniform", lo = 10.0, hi = 30.0 }
c = { dist = "log_uniform", lo = 1e-7, hi = 4e-6 }
[[sweep.scenario]]
name = "smc"
controller = "sliding_mode"
[sweep.sensitivity]
outputs = ["seat.a_w"]
resamples = 100
"#;

#[test]
fn the_report_carries_units_counts_and_flags() {
    let t = tempfile::tempdir().unwrap();
    let cfg = write_config(t.path(), "s.toml", SMALL_SALTELLI);
    let out = t.path().join("out");
    let (c, sw) = sweep::load(&cfg, None).unwrap();
    let opts = RunOptions {
        out: out.clone(),
        shard: Shard::WHOLE,
        resume: false,
        progress: false,
        memory: None,
    };
    sweep::run_sweep(&c, &sw, &Fake::new(), &opts).unwrap();
    ridesweep::report::write_report(&out).unwrap();

    // summary.csv: a unit column, one value per header column, categories counted.
    let summary = read(&out.join("summary.csv"));
    let mut lines = summary.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(&header[..4], ["scenario", "kind", "name", "unit"]);
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    for r in &rows {
        assert_eq!(r.len(), header.len(), "{r:?}");
    }
    let row = |kind: &str, name: &str| {
        rows.iter()
            .find(|r| r[1] == kind && r[2] == name)
            .unwrap_or_else(|| panic!("no {kind} row {name}"))
    };
    assert_eq!(row("metric", "seat.a_w")[3], "m/s²");
    assert_eq!(row("metric", "seat.vdv")[3], "m/s^1.75");
    assert_eq!(row("metric", "pelvis.fdp_hours")[3], "h");
    assert_eq!(row("metric", "travel_1.rms")[3], "m");
    assert_eq!(row("metric", "tyre_force_1.peak")[3], "N");
    let zone = row("category", "seat.health_zone");
    assert_eq!(zone[6], "", "a category has no mean");
    let n: u64 = zone[4].parse().unwrap();
    let counts: u64 = rows
        .iter()
        .filter(|r| r[1] == "category_count" && r[2].starts_with("seat.health_zone="))
        .map(|r| r[12].parse::<u64>().unwrap())
        .sum();
    assert_eq!(counts, n, "every instance in one zone");
    assert!(rows
        .iter()
        .all(|r| r[1] != "metric" || r[2] != "seat.comfort_index"));

    // report.md: units, counts, names, flags.
    let report = read(&out.join("report.md"));
    assert!(
        report.contains("| metric | unit | scenario |"),
        "no unit column"
    );
    assert!(report.contains("| seat.a_w | m/s² | smc |"), "{report}");
    assert!(report.contains("### Categories"));
    assert!(
        !report.contains("| seat.health_zone | category"),
        "zones averaged"
    );
    assert!(report.contains("| smc | sliding_mode |"), "controller name");
    assert!(!report.contains("SlidingMode") && !report.contains("Wilson"));
    assert!(!report.contains("1 scenarios") && !report.contains("-0 "));
    assert!(
        report.contains("⚠ unreliable"),
        "Sobol' from n = 8 presented as a result"
    );
    let fdp_p95: f64 = row("metric", "pelvis.fdp_hours")[10].parse().unwrap();
    if fdp_p95 >= 24.0 {
        assert!(report.contains("> 24 h |"), "{report}");
    }
    // Plot axes carry the unit.
    let svg = read(&out.join("plots/hist_seat_a_w.svg"));
    assert!(
        svg.contains("seat.a_w (m/s²)"),
        "histogram axis without unit"
    );
}

#[test]
fn iso2631_help_cites_no_missing_file() {
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_ridesweep"))
        .args(["iso2631", "--help"])
        .output()
        .unwrap();
    let help = String::from_utf8_lossy(&o.stdout);
    assert!(help.contains("--limits"));
    for word in help.split_whitespace() {
        let w =
            word.trim_matches(|c: char| !c.is_alphanumeric() && c != '/' && c != '.' && c != '_');
        if w.contains('/') && w.ends_with(".md") {
            let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(w);
            assert!(
                p.exists(),
                "--help cites {w}, which the repository does not hold"
            );
        }
    }
}
