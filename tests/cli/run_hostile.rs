//! Issue 17, sweeps under hostile use: runs whose every instance diverged and empty shards
//! (item 1), a measured profile edited between parts or named from another folder (item 3),
//! grids and counts beyond the counters (items 5, 8), road grids too large to allocate
//! (item 7), `report` against a folder in use (item 9), resamples beyond memory (item 11),
//! part files of 10⁷ one-instance batches (item 12), a run.json of another run (item 20), a
//! resumed run's timings (item 21), an empty metrics list (item 23) and a road too fast for
//! the step (item 24).

use crate::common::sweep_fake as fake;
use crate::hostile_support;

use fake::*;
use hostile_support::{paper_with, profile_csv, ridesweep, run_limited, s};
use ridesweep::sweep::{self, RunOptions, Shard};
use std::path::Path;

fn opts(out: &Path, shard: Shard, resume: bool) -> RunOptions {
    RunOptions {
        out: out.to_path_buf(),
        shard,
        resume,
        progress: false,
        memory: None,
    }
}

/// A sweep through the fake, then its report, as `run` does.
fn run_fake(cfg: &Path, backend: &Fake, out: &Path, shard: Shard) -> ridesweep::Result<()> {
    let (c, sw) = sweep::load(cfg, None)?;
    sweep::run_sweep(&c, &sw, backend, &opts(out, shard, false))?;
    ridesweep::report::write_report(out)?;
    Ok(())
}

const ONE_SMC: &str = r#"
[sweep]
instances = 6
seed = 3
sampling = "random"
batch = 4
[[sweep.scenario]]
name = "smc"
controller = "sliding_mode"
tau = 0.1
"#;

#[test]
fn item1_a_run_whose_every_instance_diverged_has_a_report_and_diverged_csv() {
    let t = tempfile::tempdir().unwrap();
    let cfg = write_config(t.path(), "s.toml", ONE_SMC);
    let out = t.path().join("out");
    let mut f = Fake::new();
    f.diverge_every = Some(1); // every controlled instance diverges
    run_fake(&cfg, &f, &out, Shard::WHOLE).expect("an all-diverged run finishes");
    let report = read(&out.join("report.md"));
    assert!(report.contains("## Diverged instances"), "{report}");
    let div = read(&out.join("diverged.csv"));
    assert_eq!(div.lines().count(), 1 + 6, "{div}");
    // Each histogram the report links to exists (and says it has nothing to show).
    let hist = read(&out.join("plots/hist_seat_a_w.svg"));
    assert!(hist.contains("no finite values"), "{hist}");
    // `report DIR` writes the same again.
    ridesweep::report::write_report(&out).expect("report DIR of an all-diverged run");
}

#[test]
fn item1_an_empty_shard_finishes_cleanly_and_merges() {
    let t = tempfile::tempdir().unwrap();
    let cfg = write_config(
        t.path(),
        "s.toml",
        &ONE_SMC.replace("instances = 6", "instances = 1"),
    );
    // One instance in three shards: shards 2/3 and 3/3 hold none.
    let dirs: Vec<_> = (1..=3).map(|k| t.path().join(format!("s{k}"))).collect();
    for (k, d) in dirs.iter().enumerate() {
        let shard: Shard = format!("{}/3", k + 1).parse().unwrap();
        run_fake(&cfg, &Fake::new(), d, shard).unwrap_or_else(|e| panic!("shard {shard}: {e}"));
        assert!(d.join("report.md").exists());
    }
    let merged = t.path().join("merged");
    assert_eq!(sweep::merge_runs(&dirs, &merged).unwrap(), 1);
    ridesweep::report::write_report(&merged).expect("the merged report");

    // Through the binary, as the issue found it: `--shard 30/30` of a 24-point sweep.
    let cfg = write_config(
        t.path(),
        "b.toml",
        &ONE_SMC.replace("instances = 6", "instances = 24"),
    );
    let out = t.path().join("b30");
    let o = ridesweep(
        &[
            "run",
            s(&cfg),
            "--out",
            s(&out),
            "--backend",
            "cpu",
            "--shard",
            "30/30",
        ],
        120.0,
    );
    o.ok("run --shard 30/30");
    assert!(out.join("report.md").exists());
    ridesweep(&["report", s(&out)], 60.0).ok("report DIR of an empty shard");
    ridesweep(
        &[
            "run",
            s(&cfg),
            "--out",
            s(&out),
            "--backend",
            "cpu",
            "--shard",
            "30/30",
            "--resume",
        ],
        120.0,
    )
    .ok("--resume of an empty shard");
}

/// A one-instance sweep on the measured profile `p.csv` beside the config.
fn profile_sweep(dir: &Path) -> std::path::PathBuf {
    profile_csv(dir, "p.csv", 400.0, 1.0);
    let extra = r#"
[sweep]
instances = 1
seed = 5
sampling = "random"
batch = 1
[[sweep.scenario]]
name = "passive"
controller = "passive"
"#;
    let base = hostile_support::repo().join("configs/paper.toml");
    let text = format!(
        "base = \"{}\"\n[road]\nprofile = \"p.csv\"\n[simulation]\nduration_s = 1.5\n{extra}",
        base.display()
    );
    let p = dir.join("s.toml");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn item3_the_identity_is_the_profiles_contents_not_its_path() {
    let t = tempfile::tempdir().unwrap();
    let cfg = profile_sweep(t.path());
    let out = t.path().join("out");
    // Relative paths from the config's own folder…
    let mut c = hostile_support::bin();
    c.current_dir(t.path())
        .args(["run", "s.toml", "--out", "out", "--backend", "cpu"]);
    run_limited(c, None, 300.0).ok("run with a relative profile path");
    // …and the same run resumed from elsewhere with absolute ones: the same run.
    let o = ridesweep(
        &[
            "run",
            s(&cfg),
            "--out",
            s(&out),
            "--backend",
            "cpu",
            "--resume",
        ],
        300.0,
    );
    o.ok("the same run resumed from another working folder");

    // The profile's contents change: another run, refused, naming the profile.
    profile_csv(t.path(), "p.csv", 400.0, 2.0);
    let o = ridesweep(
        &[
            "run",
            s(&cfg),
            "--out",
            s(&out),
            "--backend",
            "cpu",
            "--resume",
        ],
        300.0,
    );
    o.refused_with("resume after the profile changed", &["road.profile"]);
}

#[test]
fn item3_a_profile_edited_between_parts_is_not_mixed_in() {
    let t = tempfile::tempdir().unwrap();
    let cfg = profile_sweep(t.path());
    let text = read(&cfg).replace("instances = 1", "instances = 3");
    std::fs::write(&cfg, text).unwrap();
    let out = t.path().join("out");
    let (c, sw) = sweep::load(&cfg, None).unwrap();
    let mut crash = Fake::new();
    crash.fail_after = Some(1);
    assert!(sweep::run_sweep(&c, &sw, &crash, &opts(&out, Shard::WHOLE, false)).is_err());
    profile_csv(t.path(), "p.csv", 400.0, 3.0);
    let (c, sw) = sweep::load(&cfg, None).unwrap();
    let e = sweep::run_sweep(&c, &sw, &Fake::new(), &opts(&out, Shard::WHOLE, true))
        .expect_err("the edited profile is another run");
    assert!(e.to_string().contains("road.profile"), "{e}");
}

const GRID: &str = r#"
[sweep]
sampling = "grid"
seed = 1
[sweep.params]
speed = { dist = "uniform", lo = 10.0, hi = 30.0, levels = LEVELS }
[[sweep.scenario]]
name = "passive"
controller = "passive"
"#;

#[test]
fn item5_item8_grids_beyond_the_counters_are_refused_before_anything_runs() {
    let t = tempfile::tempdir().unwrap();
    // Item 5: two params of 2³² levels with instances set (the product wrapped to 0).
    let two = GRID.replace("LEVELS", "4294967296").replace(
        "[sweep.params]\n",
        "instances = 4\n[sweep.params]\nc = { dist = \"uniform\", lo = 1e-7, hi = 1e-6, levels = 4294967296 }\n",
    );
    let cfg = write_config(t.path(), "a.toml", &two);
    let out = t.path().join("a");
    ridesweep(
        &["run", s(&cfg), "--out", s(&out), "--backend", "cpu"],
        60.0,
    )
    .refused_with("2³² × 2³² grid", &["sweep.params", "counters"]);
    assert!(!out.exists(), "nothing written");
    // Item 8: 10⁸ levels without `instances`: the counters' limit, not a 10⁸-instance run.
    let cfg = write_config(t.path(), "b.toml", &GRID.replace("LEVELS", "100000000"));
    let out = t.path().join("b");
    ridesweep(
        &["run", s(&cfg), "--out", s(&out), "--backend", "cpu"],
        60.0,
    )
    .refused_with("10⁸ grid levels", &["sweep.params", "counters"]);
    assert!(!out.exists(), "nothing written");
}

#[test]
fn item7_road_grids_too_large_are_refused_before_allocation_on_the_cpu_path() {
    let t = tempfile::tempdir().unwrap();
    let sweep = "[sweep]\ninstances = 1\nsampling = \"random\"\n[[sweep.scenario]]\nname = \"p\"\ncontroller = \"passive\"\n";
    let cases: [(&str, &[(&str, &str)], &str); 4] = [
        (
            "speed 1e8 m/s",
            &[("speed_mps", "speed_mps = 1e8")],
            "simulation.speed_mps",
        ),
        (
            "4e9 samples per wavelength",
            &[(
                "samples_per_min_wavelength",
                "samples_per_min_wavelength = 4000000000",
            )],
            "road.samples_per_min_wavelength",
        ),
        ("l_min 1e-9 m", &[("l_min", "l_min = 1e-9")], "road.l_min"),
        // Every value within its range, but together a grid of 2.5e13 samples.
        (
            "1000 m/s for 600 s on a 0.1 mm grid",
            &[
                ("speed_mps", "speed_mps = 1000.0"),
                ("duration_s", "duration_s = 600.0"),
                ("l_min", "l_min = 1e-4"),
                (
                    "samples_per_min_wavelength",
                    "samples_per_min_wavelength = 4096",
                ),
            ],
            "road samples",
        ),
    ];
    for (what, edits, needle) in cases {
        let cfg = paper_with(t.path(), "c.toml", edits, sweep);
        let out = t.path().join("out");
        ridesweep(
            &["run", s(&cfg), "--out", s(&out), "--backend", "cpu"],
            60.0,
        )
        .refused_with(&format!("run, {what}"), &[needle]);
        assert!(!out.exists(), "{what}: no run.lock or parts/ left behind");
        let sim = t.path().join("sim");
        ridesweep(&["simulate", s(&cfg), "--out", s(&sim)], 60.0)
            .refused_with(&format!("simulate, {what}"), &[needle]);
    }
}

#[test]
fn item9_report_takes_the_folders_lock() {
    let t = tempfile::tempdir().unwrap();
    let cfg = write_config(t.path(), "s.toml", ONE_SMC);
    let out = t.path().join("out");
    run_fake(&cfg, &Fake::new(), &out, Shard::WHOLE).unwrap();
    // Another command (a `run --resume`) holds the folder.
    let held = ridesweep::sweep::lock::FolderLock::acquire(&out).unwrap();
    ridesweep(&["report", s(&out)], 60.0).refused_with("report of a folder in use", &["in use"]);
    drop(held);
    ridesweep(&["report", s(&out)], 60.0).ok("report once the folder is free");
    assert!(!out.join("run.lock").exists(), "report releases the lock");
}

#[test]
fn item11_item23_resamples_beyond_memory_and_an_empty_metrics_list_are_refused() {
    let t = tempfile::tempdir().unwrap();
    let saltelli = r#"
[sweep]
instances = 8
sampling = "saltelli"
[sweep.params]
speed = { dist = "uniform", lo = 10.0, hi = 30.0 }
[[sweep.scenario]]
name = "p"
controller = "passive"
[sweep.sensitivity]
outputs = ["seat.a_w"]
resamples = 100000000
"#;
    let cfg = write_config(t.path(), "a.toml", saltelli);
    let e = sweep::load(&cfg, None).expect_err("10⁸ resamples");
    assert!(e.to_string().contains("sweep.sensitivity.resamples"), "{e}");
    let cfg = write_config(
        t.path(),
        "b.toml",
        &format!("{ONE_SMC}\n[sweep.report]\nmetrics = []\n"),
    );
    let e = sweep::load(&cfg, None).expect_err("metrics = []");
    assert!(e.to_string().contains("sweep.report.metrics"), "{e}");
    let cfg = write_config(
        t.path(),
        "c.toml",
        &format!("{ONE_SMC}\n[sweep.report]\nfdp_curves_h = [-1.0, nan]\n"),
    );
    let e = sweep::load(&cfg, None).expect_err("fdp_curves_h = [-1, nan]");
    assert!(e.to_string().contains("sweep.report.fdp_curves_h"), "{e}");
}

#[test]
fn item12_ten_million_one_instance_batches_start_at_once() {
    let t = tempfile::tempdir().unwrap();
    let cfg = write_config(
        t.path(),
        "s.toml",
        &ONE_SMC
            .replace("instances = 6", "instances = 10000000")
            .replace("batch = 4", "batch = 1"),
    );
    let (c, sw) = sweep::load(&cfg, None).unwrap();
    let out = t.path().join("out");
    let mut f = Fake::new();
    f.fail_after = Some(0); // the first batch fails: the time until then is the start-up
    let t0 = std::time::Instant::now();
    assert!(sweep::run_sweep(&c, &sw, &f, &opts(&out, Shard::WHOLE, false)).is_err());
    let secs = t0.elapsed().as_secs_f64();
    assert_eq!(f.calls.load(std::sync::atomic::Ordering::SeqCst), 1);
    // A stat per batch took 10⁷ system calls before the first batch; one listing is ms.
    assert!(secs < 5.0, "{secs:.1} s before the first batch of 10⁷");
}

#[test]
fn item20_a_run_json_of_another_run_is_an_error_not_an_empty_report() {
    let t = tempfile::tempdir().unwrap();
    let cfg = write_config(t.path(), "s.toml", ONE_SMC);
    let out = t.path().join("out");
    run_fake(&cfg, &Fake::new(), &out, Shard::WHOLE).unwrap();
    let run = out.join("run.json");
    let text = read(&run).replace("name = \\\"smc\\\"", "name = \\\"other\\\"");
    assert!(text.contains("other"), "the scenario's name is in run.json");
    std::fs::write(&run, text).unwrap();
    ridesweep(&["report", s(&out)], 60.0).refused_with(
        "report of a table of another scenario",
        &["instances.csv", "scenario"],
    );
}

#[test]
fn item21_a_resumed_runs_timings_are_of_this_run() {
    let t = tempfile::tempdir().unwrap();
    let cfg = write_config(t.path(), "s.toml", TWO_SCENARIOS);
    let out = t.path().join("out");
    let (c, sw) = sweep::load(&cfg, None).unwrap();
    let mut crash = Fake::new();
    crash.fail_after = Some(2);
    assert!(sweep::run_sweep(&c, &sw, &crash, &opts(&out, Shard::WHOLE, false)).is_err());
    // The interrupted command's journal says its batches took 1000 s each.
    let journal = out.join("journal.jsonl");
    let slow: String = read(&journal)
        .lines()
        .map(|l| {
            let mut v: serde_json::Value = serde_json::from_str(l).unwrap();
            v["seconds"] = serde_json::json!(1000.0);
            format!("{v}\n")
        })
        .collect();
    std::fs::write(&journal, slow).unwrap();
    sweep::run_sweep(&c, &sw, &Fake::new(), &opts(&out, Shard::WHOLE, true)).unwrap();
    ridesweep::report::write_report(&out).unwrap();
    let m: serde_json::Value = serde_json::from_str(&read(&out.join("manifest.json"))).unwrap();
    let compute = m["timings"]["compute_s"].as_f64().unwrap();
    assert!(
        compute < 100.0,
        "backend time {compute} s includes the old journal"
    );
    assert_eq!(m["timings"]["instances_computed"], 80 - 32, "{m}");
    let report = read(&out.join("report.md"));
    let line = report
        .lines()
        .find(|l| l.starts_with("| backend time"))
        .unwrap();
    assert!(
        !line.contains("2000") && line.contains("48 instances"),
        "{line}"
    );
}

#[test]
fn item24_a_road_too_fast_for_the_step_is_warned_of() {
    let t = tempfile::tempdir().unwrap();
    // 100 m/s: the 7.9 cm shortest wavelength passes in 3.1 steps of 0.25 ms.
    let cfg = paper_with(
        t.path(),
        "c.toml",
        &[("speed_mps", "speed_mps = 100.0"), ("duration_s", "duration_s = 1.0")],
        "[sweep]\ninstances = 1\nsampling = \"random\"\n[[sweep.scenario]]\nname = \"p\"\ncontroller = \"passive\"\n",
    );
    let sim = t.path().join("sim");
    let o = ridesweep(&["simulate", s(&cfg), "--out", s(&sim)], 300.0);
    o.ok("simulate at 100 m/s");
    assert!(
        o.stderr.contains("WARNING") && o.stderr.contains("road.l_min"),
        "{}",
        o.stderr
    );
    let out = t.path().join("run");
    let o = ridesweep(
        &["run", s(&cfg), "--out", s(&out), "--backend", "cpu"],
        300.0,
    );
    o.ok("run at 100 m/s");
    assert!(
        o.stderr.contains("WARNING") && o.stderr.contains("road.l_min"),
        "{}",
        o.stderr
    );
}
