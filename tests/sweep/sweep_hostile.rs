//! Issue 10, the sweep's bookkeeping under hostile use (with the fake backend): damaged
//! part files (item 5), failed writes (item 5), a resume with another backend (item 8),
//! resume refusals that name the differing settings and a batch size outside the identity
//! (item 14), drives too short to evaluate (item 6) and step-limit errors that describe
//! the scenario (item 12).

use crate::common::sweep_fake::*;
use ridesweep::sim::{Backend, BackendInfo, InstanceOutcome, InstanceParams, Scenario};
use ridesweep::sweep::{self, RunOptions, Shard};

fn opts(out: &std::path::Path, resume: bool) -> RunOptions {
    RunOptions {
        out: out.to_path_buf(),
        shard: Shard::WHOLE,
        resume,
        progress: false,
        memory: None,
    }
}

fn run(
    cfg: &std::path::Path,
    backend: &dyn Backend,
    out: &std::path::Path,
    resume: bool,
) -> ridesweep::Result<sweep::RunReport> {
    let (c, sw) = sweep::load(cfg, None)?;
    let r = sweep::run_sweep(&c, &sw, backend, &opts(out, resume))?;
    // The report layer writes report.md and plots/ from the finished folder, as `run` does.
    ridesweep::report::write_report(out)?;
    Ok(r)
}

/// The fake under another name: what a GPU would be to a CPU run.
struct Renamed(Fake);

impl Backend for Renamed {
    fn info(&self) -> BackendInfo {
        BackendInfo {
            kind: "other".into(),
            device: "elsewhere".into(),
        }
    }
    fn max_batch(&self, scn: &Scenario) -> usize {
        self.0.max_batch(scn)
    }
    fn run_batch(
        &self,
        scn: &Scenario,
        batch: &[InstanceParams],
        progress: &(dyn Fn(u64) + Sync),
    ) -> ridesweep::Result<Vec<InstanceOutcome>> {
        self.0.run_batch(scn, batch, progress)
    }
}

fn crashing_at(batch: usize) -> Fake {
    let mut f = Fake::new();
    f.fail_after = Some(batch);
    f
}

#[test]
fn a_damaged_part_file_is_found_when_resuming_starts_and_recomputed() {
    let t = tempfile::tempdir().unwrap();
    let cfg = write_config(t.path(), "s.toml", TWO_SCENARIOS);
    let clean = t.path().join("clean");
    run(&cfg, &Fake::new(), &clean, false).unwrap();
    let out = t.path().join("out");
    // 80 instances in batches of 16: the crash comes at batch 3, parts 0–2 are done.
    assert!(run(&cfg, &crashing_at(3), &out, false).is_err());
    let part = out.join("parts/part-000001.csv");
    let text = read(&part);
    std::fs::write(&part, &text[..text.len() - 40]).unwrap();
    let fresh = Fake::new();
    let r = run(&cfg, &fresh, &out, true).unwrap();
    assert_eq!((r.computed_batches, r.resumed_batches), (3, 2), "{r:?}");
    assert_eq!(
        fresh
            .instances_run
            .load(std::sync::atomic::Ordering::SeqCst),
        48,
        "the damaged batch and the two never computed"
    );
    assert_eq!(
        read(&out.join("instances.csv")),
        read(&clean.join("instances.csv"))
    );
}

#[test]
fn a_failed_write_leaves_no_temporary_file_and_the_old_file_intact() {
    use ridesweep::sweep::fsio::{write_atomic, write_atomic_with};
    let t = tempfile::tempdir().unwrap();
    // Renaming over a folder fails after the temporary file was written.
    let target = t.path().join("report.md");
    std::fs::create_dir(&target).unwrap();
    assert!(write_atomic(&target, b"text").is_err());
    // A writer (a plot) that fails half-way.
    let plot = t.path().join("plot.svg");
    std::fs::write(&plot, "old plot").unwrap();
    let e = write_atomic_with(&plot, |tmp| {
        std::fs::write(tmp, "<svg half").unwrap();
        Err(ridesweep::Error::Other("disk full".into()))
    });
    assert!(e.is_err());
    assert_eq!(read(&plot), "old plot");
    let left: Vec<String> = std::fs::read_dir(t.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    let mut left = left;
    left.sort();
    assert_eq!(
        left,
        ["plot.svg", "report.md"],
        "temporary files left behind"
    );
    // The report's plots go through it: a complete run leaves no `.tmp` anywhere.
    let cfg = write_config(t.path(), "s.toml", TWO_SCENARIOS);
    let out = t.path().join("out");
    run(&cfg, &Fake::new(), &out, false).unwrap();
    for dir in [out.clone(), out.join("plots")] {
        for e in std::fs::read_dir(&dir).unwrap() {
            let n = e.unwrap().file_name().to_string_lossy().into_owned();
            assert!(!n.ends_with(".tmp"), "{n} left in {}", dir.display());
        }
    }
}

#[test]
fn a_resume_with_another_backend_is_refused() {
    let t = tempfile::tempdir().unwrap();
    let cfg = write_config(t.path(), "s.toml", TWO_SCENARIOS);
    let out = t.path().join("out");
    assert!(run(&cfg, &crashing_at(2), &out, false).is_err());
    let parts = std::fs::read_dir(out.join("parts")).unwrap().count();
    let e = run(&cfg, &Renamed(Fake::new()), &out, true)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("computed by the fake backend") && e.contains("--backend fake"),
        "{e}"
    );
    assert_eq!(std::fs::read_dir(out.join("parts")).unwrap().count(), parts);
    // The journal records the backend of every batch.
    for l in read(&out.join("journal.jsonl")).lines() {
        assert!(l.contains("\"backend\":\"fake\""), "{l}");
    }
    // With the backend the run started with, it completes.
    run(&cfg, &Fake::new(), &out, true).unwrap();
}

#[test]
fn resume_refusals_name_the_settings_and_the_batch_size_is_not_identity() {
    let t = tempfile::tempdir().unwrap();
    let cfg = write_config(t.path(), "s.toml", TWO_SCENARIOS);
    let out = t.path().join("out");
    assert!(run(&cfg, &crashing_at(2), &out, false).is_err());
    let other = write_config(
        t.path(),
        "s.toml",
        &TWO_SCENARIOS
            .replace("seed = 7", "seed = 8")
            .replace("hi = 30.0", "hi = 31.0"),
    );
    let e = run(&other, &Fake::new(), &out, true)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("sweep.seed") && e.contains("sweep.params.speed"),
        "{e}"
    );
    assert!(!e.contains("sweep.params.c"), "{e}");
    // Another batch size: the same run, resumed in the batches it started with.
    let rebatched = write_config(
        t.path(),
        "s.toml",
        &TWO_SCENARIOS.replace("batch = 16", "batch = 5"),
    );
    let r = run(&rebatched, &Fake::new(), &out, true).unwrap();
    assert_eq!((r.resumed_batches, r.computed_batches), (2, 3), "{r:?}");
    let clean = t.path().join("clean");
    run(&cfg, &Fake::new(), &clean, false).unwrap();
    assert_eq!(
        read(&out.join("instances.csv")),
        read(&clean.join("instances.csv"))
    );
    let hash = |d: &std::path::Path| {
        serde_json::from_str::<serde_json::Value>(&read(&d.join("manifest.json"))).unwrap()
            ["config_hash"]
            .clone()
    };
    assert_eq!(hash(&out), hash(&clean));
}

#[test]
fn a_drive_shorter_than_the_metrics_start_is_refused_not_zeros() {
    let t = tempfile::tempdir().unwrap();
    let p = t.path().join("short.toml");
    std::fs::write(
        &p,
        config_text(TWO_SCENARIOS).replace("duration_s = 1.5", "duration_s = 0.5"),
    )
    .unwrap();
    let out = t.path().join("out");
    let e = run(&p, &Fake::new(), &out, false).unwrap_err().to_string();
    assert!(
        e.contains("simulation.duration_s") && e.contains("no samples") && e.contains("slowest"),
        "{e}"
    );
    assert!(!out.exists());
    // A window under 1 s (MTVV's running window) runs, and the report says so loudly.
    std::fs::write(
        &p,
        config_text(TWO_SCENARIOS).replace("duration_s = 1.5", "duration_s = 1.2"),
    )
    .unwrap();
    run(&p, &Fake::new(), &out, false).unwrap();
    let report = read(&out.join("report.md"));
    assert!(
        report.contains("WARNING: the evaluation window is only"),
        "{report}"
    );
    // The evaluator itself refuses too (the path validate and bench take).
    let mut cfg =
        ridesweep::config::load_config(&ridesweep_repo().join("configs/paper.toml")).unwrap();
    cfg.simulation.duration_s = 0.5;
    let scn = Scenario::new(cfg).unwrap();
    let p = scn.base_instance(1).unwrap();
    assert!(ridesweep::sim::evaluate::evaluator_design(&scn, &p).is_err());
    let o = ridesweep::sim::cpu_backend::run_instance_cpu(&scn, &p, 0);
    assert!(o.metrics.is_err(), "a_w = 0 from an empty window");
}

fn ridesweep_repo() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn step_limit_errors_describe_the_scenario_and_count_the_instances() {
    let t = tempfile::tempdir().unwrap();
    let p = t.path().join("dt.toml");
    std::fs::write(
        &p,
        config_text("[sweep]\ninstances = 6\n").replace("dt_s = 2.5e-4", "dt_s = 4.0e-4"),
    )
    .unwrap();
    let e = run(&p, &Fake::new(), &t.path().join("o"), false)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("6 of 6 instances") && e.contains("passive"),
        "{e}"
    );
    assert!(!e.contains("γ = [0.0") && !e.contains("τ = 1 s"), "{e}");
    assert!(!e.contains("≤ 3.37"), "{e}");
}
