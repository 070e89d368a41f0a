//! Issue 31's crash-consistency of the publish (`runner`: the parts' aggregates, the
//! Parquet parts linked into a staging folder renamed to `instances/` in one step, the
//! statistics and manifest, `parts/` removed): an I/O error injected at every step of it
//! (`runner::publish_fault`), then `--resume`. Each time the resume computes nothing (no
//! computed part was lost) and the table and statistics equal the uninterrupted run's.

use std::path::Path;
use std::sync::atomic::Ordering;

use crate::common::sweep_fake::*;
use ridesweep::cli::export_cmd::{self, ExportArgs, TableFormat};
use ridesweep::cli::run_cmd;
use ridesweep::sweep::runner::publish_fault;

fn run(cfg: &Path, out: &Path, resume: bool, backend: &Fake) -> anyhow::Result<()> {
    let mut a = run_args(cfg, out);
    a.resume = resume;
    run_cmd::run_with_backend(&a, backend)
}

/// The table as CSV: a CSV run's own, a Parquet run's exported.
fn table_csv(dir: &Path, name: &str) -> String {
    if dir.join("instances.csv").exists() {
        return read(&dir.join("instances.csv"));
    }
    let to = dir.parent().unwrap().join(name);
    let _ = std::fs::remove_file(&to);
    export_cmd::run(&ExportArgs {
        dir: dir.to_path_buf(),
        to: TableFormat::Csv,
        out: Some(to.clone()),
    })
    .unwrap();
    read(&to)
}

fn crash_at_every_step(format: &str, steps_at_least: usize) {
    let t = tempfile::tempdir().unwrap();
    let text = passive_and_smc(
        6,
        3131,
        2,
        &[SPEED_10_30, C_LOG_UNIFORM],
        &format!("\n[sweep.output]\nformat = \"{format}\"\n"),
    );
    let cfg = write_config(t.path(), "c.toml", &text);
    let whole = t.path().join("whole");
    run(&cfg, &whole, false, &Fake::new()).unwrap();
    let (table, summary) = (
        table_csv(&whole, "whole.csv"),
        read(&whole.join("summary.csv")),
    );
    let mut step = 0;
    loop {
        let out = t.path().join(format!("cut{step}"));
        publish_fault::arm(Some(step));
        let first = run(&cfg, &out, false, &Fake::new());
        publish_fault::arm(None);
        let Err(e) = first else {
            break; // past the publish's last step: the run finished
        };
        assert!(format!("{e:#}").contains("injected fault"), "{e:#}");
        let fake = Fake::new();
        run(&cfg, &out, true, &fake).unwrap_or_else(|e| panic!("step {step}: {e:#}"));
        assert_eq!(fake.instances_run.load(Ordering::SeqCst), 0, "step {step}");
        assert_eq!(table_csv(&out, "cut.csv"), table, "step {step}");
        assert_eq!(read(&out.join("summary.csv")), summary, "step {step}");
        assert!(!out.join("parts").exists() && !out.join("instances.publishing").exists());
        step += 1;
    }
    assert!(step >= steps_at_least, "{format}: only {step} steps");
}

#[test]
fn a_parquet_publish_cut_at_any_step_resumes_to_the_uninterrupted_table() {
    // aggregates, staging, 6 links, sync, rename, statistics, parts/ removed
    crash_at_every_step("parquet", 12);
}

#[test]
fn a_csv_publish_cut_at_any_step_resumes_to_the_uninterrupted_table() {
    crash_at_every_step("csv", 4);
}
