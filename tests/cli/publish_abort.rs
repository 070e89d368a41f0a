//! Issue 31's crash-consistency of the Parquet publish with a real crash: the binary
//! aborted (SIGABRT, nothing cleaned up, as after a kill -9) at every step of the publish
//! (`RIDESWEEP_PUBLISH_ABORT_AT=N`, `sweep::runner::publish_fault`), then `run --resume`:
//! nothing is computed again and the table and summary are the uninterrupted run's.

use std::path::Path;

use crate::common::sweep_fake::*;
use crate::hostile_support::{bin, run_limited, s};

fn run(
    cfg: &Path,
    out: &Path,
    resume: bool,
    abort_at: Option<usize>,
) -> crate::hostile_support::Outcome {
    let mut c = bin();
    c.args([
        "run",
        s(cfg),
        "--out",
        s(out),
        "--backend",
        "synthetic",
        "--quiet",
    ]);
    if resume {
        c.arg("--resume");
    }
    if let Some(n) = abort_at {
        c.env("RIDESWEEP_PUBLISH_ABORT_AT", n.to_string());
    }
    run_limited(c, None, 120.0)
}

fn table(dir: &Path, name: &str) -> String {
    let to = dir.parent().unwrap().join(name);
    let _ = std::fs::remove_file(&to);
    let mut c = bin();
    c.args(["export", s(dir), "--to", "csv", "--out", s(&to)]);
    run_limited(c, None, 60.0).ok("export");
    read(&to)
}

#[test]
fn a_parquet_publish_aborted_at_any_step_resumes_to_the_uninterrupted_table() {
    let t = tempfile::tempdir().unwrap();
    let cfg = write_config(
        t.path(),
        "c.toml",
        &passive_and_smc(
            6,
            3132,
            2,
            &[SPEED_10_30, C_LOG_UNIFORM],
            "\n[sweep.output]\nformat = \"parquet\"\n",
        ),
    );
    let whole = t.path().join("whole");
    run(&cfg, &whole, false, None).ok("uninterrupted run");
    let (want, summary) = (table(&whole, "whole.csv"), read(&whole.join("summary.csv")));
    let mut step = 0;
    loop {
        let out = t.path().join(format!("cut{step}"));
        let first = run(&cfg, &out, false, Some(step));
        if first.code == Some(0) {
            break; // past the last step
        }
        assert_eq!(first.signal, Some(6), "step {step}: {first:?}");
        let r = run(&cfg, &out, true, None);
        r.ok(&format!("resume after an abort at step {step}"));
        assert!(
            r.stderr.contains("0 batches computed, 6 resumed"),
            "step {step}: {}",
            r.stderr
        );
        assert_eq!(table(&out, "cut.csv"), want, "step {step}");
        assert_eq!(read(&out.join("summary.csv")), summary, "step {step}");
        step += 1;
    }
    assert!(step >= 12, "only {step} steps");
}
