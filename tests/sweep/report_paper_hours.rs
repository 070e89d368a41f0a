//! The paper report's hour table on two parameter sets: `[sweep.report] compare_with` names
//! a finished run (here the committed printed-occupant study) whose allowed hours stand
//! beside the paper's statements and this run's; a missing run is said, not fatal.

use crate::common;

fn tiny_config(dir: &std::path::Path, compare_with: &str) -> std::path::PathBuf {
    let base = common::repo().join("configs/study_paper_calibrated.toml");
    let text = format!(
        "base = {:?}\n[simulation]\nduration_s = 1.0\n[sweep.report]\ncompare_with = {:?}\n",
        base.to_str().unwrap(),
        compare_with
    );
    let path = dir.join("tiny.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// Runs the tiny sweep into `out` on the CPU backend with `roads` instances; the output.
fn run_tiny(cfg: &std::path::Path, out: &std::path::Path, roads: &str) -> std::process::Output {
    common::ridesweep(&[
        "run",
        cfg.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--backend",
        "cpu",
        "--instances",
        roads,
        "--quiet",
    ])
}

#[test]
fn the_report_tabulates_paper_printed_and_calibrated_hours_per_segment() {
    let printed = common::repo().join("results/study_paper");
    if !printed.join("summary.csv").exists() {
        panic!("results/study_paper/summary.csv is missing: the committed printed study is needed");
    }
    let dir = tempfile::tempdir().unwrap();
    let cfg = tiny_config(dir.path(), printed.to_str().unwrap());
    let out = dir.path().join("run");
    let o = run_tiny(&cfg, &out, "2");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    let table = report
        .split("### The paper's hour statements on both parameter sets")
        .nth(1)
        .expect("the comparison section");
    assert!(table.contains("| segment | paper, passive | paper, controlled | study_paper: passive (h) | study_paper: smc (h) | study_paper: smc_tau005 (h) | this run: passive (h) | this run: smc (h) |"), "{table}");
    // The paper's statements per segment, and the printed set's "≥ 24" allowances.
    assert!(
        table.contains("| pelvis | ≤ 4 h | 6–12 h | ≥ 24 [≥ 24, ≥ 24] |"),
        "{table}"
    );
    assert!(
        table.contains("| lumbar_spine | 4–6 h | 6–12 h |"),
        "{table}"
    );
    assert_eq!(
        table
            .lines()
            .filter(|l| l.starts_with("| ") && l.contains(" h |"))
            .count(),
        11
    );
}

#[test]
fn a_missing_comparison_run_is_reported_not_fatal() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = tiny_config(dir.path(), "no_such_run");
    let out = dir.path().join("run");
    let o = run_tiny(&cfg, &out, "1");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("compare_with"));
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("Not available"), "{report}");
    assert!(report.contains("--resume"));
}
