//! `--resume` on a FINISHED optimisation folder: every recorded generation (main search and
//! front points) is replayed without simulating a candidate; only the out-of-sample checks
//! run again, and the histories, front.csv and the report (less its Cost section, which
//! says what this command did) come out identical.

use std::sync::atomic::Ordering;

use crate::fake;

use fake::{args, write_config, FakeOpt};
use ridesweep::cli::optimize_cmd::run_with_backend;

#[test]
fn a_finished_optimisation_resumed_replays_everything_and_simulates_only_the_checks() {
    let dir = tempfile::tempdir().unwrap();
    let cons = "[[optimize.constraint]]\nname = \"travel\"\nmetric = \"max_travel.peak\"\nabove = 0.06\np = 0.01\n\n\
                [optimize.front]\ngenerations = 2\nout_of_sample_roads = 30\n";
    let cfg = write_config(dir.path(), "a.toml", "", cons);
    let text = std::fs::read_to_string(&cfg)
        .unwrap()
        .replace("generations = 12", "generations = 3");
    std::fs::write(&cfg, text).unwrap();
    let out = dir.path().join("out");
    let front = || vec!["travel=0.03..0.05:2".parse().unwrap()];
    run_with_backend(&args(&cfg, &out, false, front()), &FakeOpt::default()).unwrap();
    let read = |f: &str| std::fs::read_to_string(out.join(f)).unwrap();
    let files = ["history.csv", "front_history.csv", "front.csv", "best.toml"];
    let before: Vec<String> = files.iter().map(|f| read(f)).collect();
    let report_before = read("report.md");

    let resumed = FakeOpt::default();
    run_with_backend(&args(&cfg, &out, true, front()), &resumed).unwrap();
    for (f, b) in files.iter().zip(&before) {
        assert_eq!(&read(f), b, "{f} differs after resuming a finished folder");
    }
    let body = |r: &str| r.split("## Cost").next().unwrap().to_string();
    assert_eq!(body(&read("report.md")), body(&report_before));
    // Two batches: the main check (start, best, passive on 40 fresh roads) and the fronts'
    // (2 points + passive on 30); no candidate of any search.
    assert_eq!(resumed.calls.load(Ordering::SeqCst), 2);
    assert_eq!(resumed.seen.lock().unwrap().len(), 3 * 40 + 3 * 30);
    let m: serde_json::Value = serde_json::from_str(&read("manifest.json")).unwrap();
    assert_eq!(m["counts"]["candidates_evaluated"], 0);
    assert_eq!(m["counts"]["instances"], 3 * 40 + 3 * 30);
    // The first session's cost is kept: the search's candidates and instances.
    let first = &m["earlier_sessions"][0]["counts"];
    assert_eq!(first["candidates_evaluated"], 3 * 8 + 2 * 2 * 8, "{m}");
    let report = read("report.md");
    assert!(
        report.contains("Session 1 that wrote this folder"),
        "{report}"
    );
    assert!(
        report.contains("This command evaluated 0 candidates"),
        "{report}"
    );
}
