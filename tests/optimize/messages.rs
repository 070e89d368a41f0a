//! Issue 31 item 17, the design run's messages: no NaN in the report of a smooth road, a
//! label for any q, the refusals that name what is wrong (a stepped factor ≤ 0, an empty
//! history, a foreign folder without a `--force` optimize does not have), and no front
//! files left from an earlier session beside a manifest that does not name them.

use crate::fake;

use fake::{args, write_config, FakeOpt};
use ridesweep::cli::optimize_cmd::run_with_backend;
use ridesweep::sim::{metric_names, Backend, BackendInfo, InstanceOutcome, InstanceParams};

/// A backend of a perfectly smooth road (`c = 0`): every metric 0, for every design.
struct Smooth;

impl Backend for Smooth {
    fn info(&self) -> BackendInfo {
        BackendInfo {
            kind: "fake".into(),
            device: "smooth road".into(),
        }
    }
    fn max_batch(&self, _scn: &ridesweep::sim::Scenario) -> usize {
        100_000
    }
    fn run_batch(
        &self,
        scn: &ridesweep::sim::Scenario,
        batch: &[InstanceParams],
        _progress: &(dyn Fn(u64) + Sync),
    ) -> ridesweep::Result<Vec<InstanceOutcome>> {
        Ok(batch
            .iter()
            .map(|p| InstanceOutcome {
                params: *p,
                steps_taken: scn.steps,
                metrics: Ok(vec![0.0; metric_names().len()]),
            })
            .collect())
    }
}

fn config(dir: &std::path::Path) -> std::path::PathBuf {
    let cons = "[[optimize.constraint]]\nname = \"travel\"\nmetric = \"max_travel.peak\"\nabove = 0.06\np = 0.01\n\n\
                [[optimize.constraint]]\nname = \"holding\"\nmetric = \"max_tyre_force.rms\"\nmeasure = \"quantile\"\nlimit_vs_passive = 1.5\n\n\
                [optimize.front]\ngenerations = 1\nout_of_sample_roads = 30\n";
    let cfg = write_config(dir, "a.toml", "", cons);
    let text = std::fs::read_to_string(&cfg)
        .unwrap()
        .replace("generations = 12", "generations = 1");
    std::fs::write(&cfg, text).unwrap();
    cfg
}

#[test]
fn a_smooth_road_reports_no_nan_percentages() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = config(dir.path());
    let out = dir.path().join("out");
    let front = vec!["travel=0.03..0.05:2".parse().unwrap()];
    run_with_backend(&args(&cfg, &out, false, front), &Smooth).unwrap();
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(!report.contains("NaN"), "{report}");
    assert!(
        report.contains("Against the passive car: — (the reference is 0: no relative change)"),
        "{report}"
    );
}

#[test]
fn design_messages_name_what_is_wrong() {
    // q = 1e-300 is a valid level; its label read "P0".
    let spec = ridesweep::config::optimize::RiskSpec {
        metric: "seat.a_w".into(),
        measure: ridesweep::config::optimize::Measure::Quantile,
        q: Some(1e-300),
    };
    assert_eq!(spec.label(), "P1e-298 seat.a_w");
    let p95 = ridesweep::config::optimize::RiskSpec {
        q: Some(0.95),
        ..spec.clone()
    };
    assert_eq!(p95.label(), "P95 seat.a_w");

    let dir = tempfile::tempdir().unwrap();
    let cfg = config(dir.path());
    let out = dir.path().join("out");
    // A multiple of the passive car's value stepped to −1 and 0 was accepted.
    let bad = vec!["holding=-1..0:2".parse().unwrap()];
    let e = run_with_backend(&args(&cfg, &out, false, bad), &FakeOpt::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("--front") && e.contains("holding=-1..0:2") && e.contains("must be > 0"),
        "{e}"
    );

    // An empty history.csv was "the header differs".
    run_with_backend(&args(&cfg, &out, false, Vec::new()), &FakeOpt::default()).unwrap();
    std::fs::write(out.join("history.csv"), "").unwrap();
    let e = run_with_backend(&args(&cfg, &out, true, Vec::new()), &FakeOpt::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("history.csv") && e.contains("is empty") && !e.contains("header differs"),
        "{e}"
    );

    // A folder of other files: no "--force", which optimize does not have.
    let foreign = dir.path().join("foreign");
    std::fs::create_dir(&foreign).unwrap();
    std::fs::write(foreign.join("notes.txt"), "mine").unwrap();
    let e = run_with_backend(
        &args(&cfg, &foreign, false, Vec::new()),
        &FakeOpt::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("notes.txt") && e.contains("nothing was overwritten") && !e.contains("--force"),
        "{e}"
    );
}

#[test]
fn a_finished_design_resumed_without_its_fronts_keeps_no_stale_front_files() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = config(dir.path());
    let out = dir.path().join("out");
    let front = vec!["travel=0.03..0.05:2".parse().unwrap()];
    run_with_backend(&args(&cfg, &out, false, front), &FakeOpt::default()).unwrap();
    assert!(out.join("front.csv").exists() && out.join("front_travel.svg").exists());
    run_with_backend(&args(&cfg, &out, true, Vec::new()), &FakeOpt::default()).unwrap();
    assert!(
        !out.join("front.csv").exists(),
        "front.csv of the first session"
    );
    assert!(!out.join("front_travel.svg").exists());
    // The rows stay: a resume with the front replays them.
    assert!(std::fs::read_to_string(out.join("front_history.csv"))
        .unwrap()
        .contains("front:travel=0.05,"));
    let m = std::fs::read_to_string(out.join("manifest.json")).unwrap();
    assert!(!m.contains("front:travel"), "{m}");
}
