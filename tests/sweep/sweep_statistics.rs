//! The sweep's bookkeeping of statistics: common random roads, diverged instances counted
//! and excluded, exceedance counts and intervals, Sobol' indices on a Saltelli design, and
//! grids of classes × speeds. (The estimators themselves are tested in the stats library.)

use crate::common::sweep_fake::*;
use ridesweep::cli::run_cmd;
use ridesweep::road::rng::{hash32, Stream};

/// Rows of a CSV file as maps column → value.
fn rows(p: &std::path::Path) -> Vec<std::collections::HashMap<String, String>> {
    let text = read(p);
    let mut lines = text.lines();
    let head: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    lines
        .map(|l| {
            head.iter()
                .cloned()
                .zip(l.split(',').map(String::from))
                .collect()
        })
        .collect()
}

fn summary_value(dir: &std::path::Path, scenario: &str, name: &str, col: &str) -> String {
    rows(&dir.join("summary.csv"))
        .into_iter()
        .find(|r| r["scenario"] == scenario && r["name"] == name)
        .unwrap_or_else(|| panic!("no summary row {scenario} {name}"))[col]
        .clone()
}

#[test]
fn scenarios_share_roads_and_parameters_and_divergence_is_excluded() {
    let t = tempfile::tempdir().unwrap();
    let cfg = write_config(t.path(), "s.toml", TWO_SCENARIOS);
    let out = t.path().join("o");
    let fake = Fake {
        diverge_every: Some(3),
        ..Fake::new()
    };
    run_cmd::run_with_backend(&run_args(&cfg, &out), &fake).unwrap();
    let inst = rows(&out.join("instances.csv"));
    assert_eq!(inst.len(), 80);
    for pair in inst.chunks(2) {
        let (p, s) = (&pair[0], &pair[1]);
        assert_eq!(
            (p["scenario"].as_str(), s["scenario"].as_str()),
            ("passive", "smc")
        );
        for col in ["point", "road_index", "road_seed", "c", "speed", "tau"] {
            assert_eq!(
                p[col], s[col],
                "column {col} differs between scenarios of one point"
            );
        }
        let ri: u32 = p["road_index"].parse().unwrap();
        assert_eq!(
            p["road_seed"],
            hash32(7, Stream::RoadSeed as u32, ri).to_string()
        );
    }
    let seeds: std::collections::HashSet<&str> =
        inst.iter().map(|r| r["road_seed"].as_str()).collect();
    assert_eq!(seeds.len(), 40, "every point has its own road");

    let diverged: Vec<_> = inst.iter().filter(|r| r["status"] == "diverged").collect();
    let expected = inst
        .iter()
        .filter(|r| r["scenario"] == "smc" && r["road_seed"].parse::<u32>().unwrap() % 3 == 0)
        .count();
    assert!(expected > 0);
    assert_eq!(diverged.len(), expected);
    assert_eq!(rows(&out.join("diverged.csv")).len(), expected);
    let manifest: serde_json::Value =
        serde_json::from_str(&read(&out.join("manifest.json"))).unwrap();
    assert_eq!(manifest["counts"]["diverged"], expected as u64);
    assert_eq!(manifest["counts"]["ok"], 80 - expected as u64);
    assert_eq!(manifest["generator"], ridesweep::road::rng::GENERATOR_NAME);
    assert_eq!(manifest["master_seed"], 7);
    assert!(read(&out.join("report.md")).contains(&format!("| diverged | {expected} (excluded")));

    // The smc mean of seat.a_w is that of its non-diverged rows only.
    let ok: Vec<f64> = inst
        .iter()
        .filter(|r| r["scenario"] == "smc" && r["status"] == "ok")
        .map(|r| r["seat.a_w"].parse().unwrap())
        .collect();
    let mean = ok.iter().sum::<f64>() / ok.len() as f64;
    let n: usize = summary_value(&out, "smc", "seat.a_w", "n").parse().unwrap();
    let excluded: usize = summary_value(&out, "smc", "seat.a_w", "excluded")
        .parse()
        .unwrap();
    let m: f64 = summary_value(&out, "smc", "seat.a_w", "mean")
        .parse()
        .unwrap();
    assert_eq!((n, excluded), (ok.len(), expected));
    assert!((m - mean).abs() < 1e-12 * mean, "{m} vs {mean}");

    // The exceedance count is the count of the table.
    let over = inst
        .iter()
        .filter(|r| r["scenario"] == "passive" && r["seat.a_w"].parse::<f64>().unwrap() > 0.315)
        .count();
    let name = "seat.a_w > 0.315";
    assert_eq!(
        summary_value(&out, "passive", name, "count"),
        over.to_string()
    );
    assert_eq!(summary_value(&out, "passive", name, "n"), "40");
    let lo: f64 = summary_value(&out, "passive", name, "lower")
        .parse()
        .unwrap();
    let hi: f64 = summary_value(&out, "passive", name, "upper")
        .parse()
        .unwrap();
    let p = over as f64 / 40.0;
    assert!(lo < p && p < hi, "{lo} < {p} < {hi}");
    assert_eq!(summary_value(&out, "passive", name, "method"), "wilson");
}

#[test]
fn zero_counts_get_the_rule_of_three() {
    let t = tempfile::tempdir().unwrap();
    let sweep = TWO_SCENARIOS.replace(
        "batch = 16",
        "batch = 16\n[sweep.exceedance]\ncomfort_a_w = 100.0",
    );
    let cfg = write_config(t.path(), "s.toml", &sweep);
    let out = t.path().join("o");
    run_cmd::run_with_backend(&run_args(&cfg, &out), &Fake::new()).unwrap();
    let name = "seat.a_w > 100";
    assert_eq!(summary_value(&out, "passive", name, "count"), "0");
    assert_eq!(
        summary_value(&out, "passive", name, "method"),
        "rule_of_three"
    );
    let hi: f64 = summary_value(&out, "passive", name, "upper")
        .parse()
        .unwrap();
    assert!((hi - 3.0 / 40.0).abs() < 1e-15, "{hi}");
}

#[test]
fn saltelli_design_gives_sobol_indices_of_the_right_parameters() {
    let t = tempfile::tempdir().unwrap();
    let sweep = r#"
[sweep]
instances = 256
seed = 3
sampling = "saltelli"
batch = 512
[sweep.params]
speed = { dist = "uniform", lo = 10.0, hi = 30.0 }
c = { dist = "uniform", lo = 1e-7, hi = 4e-6 }
tau = { dist = "uniform", lo = 0.02, hi = 0.2 }
[[sweep.scenario]]
name = "passive"
controller = "passive"
[sweep.sensitivity]
outputs = ["seat.a_w"]
resamples = 200
"#;
    let cfg = write_config(t.path(), "s.toml", sweep);
    let out = t.path().join("o");
    run_cmd::run_with_backend(&run_args(&cfg, &out), &Fake::new()).unwrap();
    // n·(d + 2) = 256 · 5 points.
    assert_eq!(read(&out.join("instances.csv")).lines().count() - 1, 1280);
    let sens = rows(&out.join("sensitivity.csv"));
    let get = |p: &str, c: &str| -> f64 {
        sens.iter().find(|r| r["parameter"] == p).unwrap()[c]
            .parse()
            .unwrap()
    };
    // The passive fake ignores τ entirely: both its indices vanish (up to estimator noise).
    assert!(
        get("tau", "sobol_first").abs() < 0.03 && get("tau", "sobol_total").abs() < 0.03,
        "{sens:?}"
    );
    // Speed and C both matter, and the road (never swapped) keeps a share: Σ S < 1.
    for p in ["speed", "c"] {
        assert!(
            get(p, "sobol_first") > 0.15 && get(p, "sobol_total") > 0.15,
            "{p}: {sens:?}"
        );
        assert!(
            get(p, "first_lower") <= get(p, "sobol_first")
                && get(p, "sobol_first") <= get(p, "first_upper")
        );
    }
    assert!(get("speed", "sobol_first") + get("c", "sobol_first") < 0.98);
    assert!(out.join("plots/sensitivity_passive_seat_a_w.svg").exists());
}

#[test]
fn class_by_speed_grid_runs_every_cell_on_common_roads() {
    let t = tempfile::tempdir().unwrap();
    let sweep = r#"
[sweep]
instances = 18
sampling = "grid"
[sweep.params]
c = { classes = ["A", "B", "C"] }
speed = { dist = "uniform", lo = 10.0, hi = 30.0, levels = 3 }
[[sweep.scenario]]
name = "passive"
controller = "passive"
"#;
    let cfg = write_config(t.path(), "g.toml", sweep);
    let out = t.path().join("o");
    run_cmd::run_with_backend(&run_args(&cfg, &out), &Fake::new()).unwrap();
    let inst = rows(&out.join("instances.csv"));
    // 9 cells × 2 roads.
    assert_eq!(inst.len(), 18);
    let cells: std::collections::BTreeSet<(String, String)> = inst
        .iter()
        .map(|r| (r["class"].clone(), r["speed"].clone()))
        .collect();
    assert_eq!(cells.len(), 9);
    assert!(
        cells.contains(&("C".into(), "3e1".into())) && cells.contains(&("A".into(), "1e1".into()))
    );
    let roads: std::collections::BTreeSet<&str> =
        inst.iter().map(|r| r["road_seed"].as_str()).collect();
    assert_eq!(roads.len(), 2, "replicate r of every cell runs on road r");
    let c_b: f64 = inst.iter().find(|r| r["class"] == "B").unwrap()["c"]
        .parse()
        .unwrap();
    assert!((c_b - ridesweep::road::spectrum::c_of_class("B", 2.0).unwrap()).abs() < 1e-20);
    assert!(out.join("plots/grid_passive_median_seat_a_w.svg").exists());
    assert!(read(&out.join("report.md"))
        .contains("## Grid: road (C in m³, or ISO 8608 class) × speed (m/s)"));
}
