//! A report beside a companion run (`[sweep.report] compare_with`, issue 28): the same grid
//! sweep on the real CPU path with linear and with unilateral tyres, the second's report
//! tabulating both per scenario and cell, naming the setting that differs; the regimes per
//! grid cell; a companion of another plan refused in words, not compared.

use std::path::{Path, PathBuf};

use crate::common::sweep_fake::*;
use ridesweep::cli::run_cmd;

/// Two classes × two speeds, two roads per cell, the passive car (1.5 s drives).
const GRID: &str = r#"
[sweep]
instances = 8
seed = 21
sampling = "grid"
[sweep.params]
c = { classes = ["A", "E"] }
speed = { dist = "uniform", lo = 15.0, hi = 30.0, levels = 2 }
[[sweep.scenario]]
name = "passive"
controller = "passive"
"#;

fn run_cpu(cfg: &Path, out: &Path) {
    let mut args = run_args(cfg, out);
    args.backend = run_cmd::BackendArg::Cpu;
    run_cmd::run(&args).unwrap();
}

/// The unilateral twin of the config in `linear`, comparing itself with `companion`
/// (relative to the config's folder).
fn unilateral_config(dir: &Path, linear: &Path, companion: &str) -> PathBuf {
    let p = dir.join(format!("uni_{}.toml", companion.replace('/', "_")));
    let text = format!(
        "base = {:?}\n[model]\ntyre_contact = \"unilateral\"\n[sweep.report]\ncompare_with = {companion:?}\n",
        linear.file_name().unwrap().to_str().unwrap()
    );
    std::fs::write(&p, text).unwrap();
    p
}

/// The lines of the report's table that follows `heading`, past its header.
fn table_after<'a>(report: &'a str, heading: &str) -> Vec<&'a str> {
    let rest = report
        .split(heading)
        .nth(1)
        .unwrap_or_else(|| panic!("no `{heading}`:\n{report}"));
    rest.lines()
        .skip_while(|l| !l.starts_with('|'))
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .collect()
}

#[test]
fn the_report_tabulates_a_companion_run_of_other_tyres_per_grid_cell() {
    let t = tempfile::tempdir().unwrap();
    let linear = write_config(t.path(), "linear.toml", GRID);
    run_cpu(&linear, &t.path().join("linear_run"));
    let uni = unilateral_config(t.path(), &linear, "linear_run");
    let out = t.path().join("uni_run");
    run_cpu(&uni, &out);
    let report = read(&out.join("report.md"));
    let intro = report
        .split("## Against `")
        .nth(1)
        .unwrap_or_else(|| panic!("no companion section:\n{report}"));
    assert!(
        intro.contains("`model.tyre_contact` (unilateral here, linear there)"),
        "{intro}"
    );
    let rows = table_after(&report, "## Against `");
    assert_eq!(rows.len(), 4, "one row per cell: {rows:#?}");
    for row in &rows {
        let c: Vec<&str> = row.split('|').map(str::trim).collect();
        // | scenario | class | speed | a_w here | there | change | … | diverged |
        assert_eq!(c[1], "passive", "{row}");
        assert!(c[2] == "A" || c[2] == "E", "{row}");
        assert_eq!(c[13], "0 / 0", "{row}");
        if c[2] == "A" {
            // No wheel leaves a class A road: both tyre laws give the same bits.
            assert_eq!(c[4], c[5], "{row}");
            assert_eq!(c[6], "+0.0", "{row}");
        }
    }
    // A class E road at 30 m/s lifts a wheel, with either tyre law.
    let e30 = rows
        .iter()
        .find(|r| r.contains("| E | 30"))
        .expect("class E at 30 m/s");
    let c: Vec<&str> = e30.split('|').map(str::trim).collect();
    let (here, there): (f64, f64) = (c[11].parse().unwrap(), c[12].parse().unwrap());
    assert!(
        here > 0.0 && there > 0.0,
        "airborne shares {here} / {there} %: {e30}"
    );
    // The regimes per grid cell, in the validity section.
    let cells = table_after(&report, "Per grid cell");
    assert_eq!(cells.len(), 4, "{cells:#?}");
    // `ridesweep report DIR` writes the same section again from the folder alone.
    std::fs::remove_file(out.join("report.md")).unwrap();
    ridesweep::report::write_report(&out).unwrap();
    assert_eq!(read(&out.join("report.md")), report);
}

#[test]
fn a_companion_of_another_plan_or_none_is_said_not_compared() {
    let t = tempfile::tempdir().unwrap();
    let linear = write_config(t.path(), "linear.toml", GRID);
    let other = write_config(
        t.path(),
        "other.toml",
        &GRID.replace("seed = 21", "seed = 22"),
    );
    run_cpu(&other, &t.path().join("other_run"));
    let uni = unilateral_config(t.path(), &linear, "other_run");
    run_cpu(&uni, &t.path().join("a"));
    let report = read(&t.path().join("a/report.md"));
    assert!(
        report.contains("Not compared: that run is not this sweep under other settings (its seed or swept parameters differ"),
        "{report}"
    );
    let uni = unilateral_config(t.path(), &linear, "no_such_run");
    run_cpu(&uni, &t.path().join("b"));
    let report = read(&t.path().join("b/report.md"));
    let section = report.split("## Against `").nth(1).expect("the section");
    assert!(section.contains("Not available:"), "{section}");
}
