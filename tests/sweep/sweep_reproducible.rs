//! Same config and seed → the same bytes; shards merged → the unsharded run; an
//! interrupted run resumed → the uninterrupted run, without recomputing finished batches.

use std::sync::atomic::Ordering;

use crate::common::sweep_fake::*;
use ridesweep::cli::{merge_cmd, run_cmd};

#[test]
fn same_config_and_seed_give_identical_files() {
    let t = tempfile::tempdir().unwrap();
    let cfg = write_config(t.path(), "s.toml", TWO_SCENARIOS);
    for out in ["a", "b"] {
        run_cmd::run_with_backend(&run_args(&cfg, &t.path().join(out)), &Fake::new()).unwrap();
    }
    let a = read(&t.path().join("a/instances.csv"));
    assert_eq!(a, read(&t.path().join("b/instances.csv")));
    assert_eq!(
        read(&t.path().join("a/summary.csv")),
        read(&t.path().join("b/summary.csv"))
    );
    // 40 points × 2 scenarios, plus the header.
    assert_eq!(a.lines().count(), 81);
    // A different seed changes the roads.
    let cfg2 = write_config(
        t.path(),
        "s2.toml",
        &TWO_SCENARIOS.replace("seed = 7", "seed = 8"),
    );
    run_cmd::run_with_backend(&run_args(&cfg2, &t.path().join("c")), &Fake::new()).unwrap();
    assert_ne!(a, read(&t.path().join("c/instances.csv")));
}

#[test]
fn three_shards_merged_equal_the_single_run() {
    let t = tempfile::tempdir().unwrap();
    let cfg = write_config(t.path(), "s.toml", TWO_SCENARIOS);
    run_cmd::run_with_backend(&run_args(&cfg, &t.path().join("whole")), &Fake::new()).unwrap();
    let mut dirs = Vec::new();
    // Shards run in reverse order on purpose: the merge must not depend on it.
    for k in [3, 1, 2] {
        let out = t.path().join(format!("shard{k}"));
        let mut a = run_args(&cfg, &out);
        a.shard = format!("{k}/3").parse().unwrap();
        run_cmd::run_with_backend(&a, &Fake::new()).unwrap();
        let rows = read(&out.join("instances.csv")).lines().count() - 1;
        assert!((26..=27).contains(&rows), "shard {k} has {rows} rows");
        dirs.push(out);
    }
    let merged = t.path().join("merged");
    merge_cmd::run(&merge_cmd::MergeArgs {
        dirs: dirs.clone(),
        out: merged.clone(),
        memory: None,
    })
    .unwrap();
    assert_eq!(
        read(&merged.join("instances.csv")),
        read(&t.path().join("whole/instances.csv"))
    );
    assert_eq!(
        read(&merged.join("summary.csv")),
        read(&t.path().join("whole/summary.csv"))
    );
    assert_eq!(
        read(&merged.join("sensitivity.csv")),
        read(&t.path().join("whole/sensitivity.csv"))
    );

    // Missing a shard, or merging into a non-empty folder, is refused.
    let e = merge_cmd::run(&merge_cmd::MergeArgs {
        dirs: dirs[..2].to_vec(),
        out: t.path().join("m2"),
        memory: None,
    })
    .unwrap_err();
    assert!(e.to_string().contains("shard(s) 2/3 missing"), "{e}");
    let e = merge_cmd::run(&merge_cmd::MergeArgs {
        dirs,
        out: merged,
        memory: None,
    })
    .unwrap_err();
    assert!(e.to_string().contains("not empty"), "{e}");
}

#[test]
fn interrupted_run_resumes_to_the_same_result_without_recomputing() {
    let t = tempfile::tempdir().unwrap();
    let cfg = write_config(t.path(), "s.toml", TWO_SCENARIOS);
    run_cmd::run_with_backend(&run_args(&cfg, &t.path().join("whole")), &Fake::new()).unwrap();

    // 80 instances in batches of 16: 5 batches. The backend crashes on its third.
    let out = t.path().join("broken");
    let crashing = Fake {
        fail_after: Some(2),
        ..Fake::new()
    };
    let e = run_cmd::run_with_backend(&run_args(&cfg, &out), &crashing).unwrap_err();
    assert!(e.to_string().contains("simulated crash"), "{e}");
    assert!(
        !out.join("instances.csv").exists(),
        "an interrupted run must not leave a table"
    );
    assert_eq!(
        std::fs::read_dir(out.join("parts"))
            .unwrap()
            .filter(|e| e
                .as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .starts_with("part-")
                && e.as_ref()
                    .unwrap()
                    .path()
                    .extension()
                    .is_some_and(|x| x == "csv"))
            .count(),
        2,
        "two part tables (each with its aggregates, part-NNNNNN.agg.json)"
    );

    // Without --resume the folder is refused; with it, only the 3 missing batches run.
    let e = run_cmd::run_with_backend(&run_args(&cfg, &out), &Fake::new()).unwrap_err();
    assert!(e.to_string().contains("--resume"), "{e}");
    let fresh = Fake::new();
    let mut a = run_args(&cfg, &out);
    a.resume = true;
    run_cmd::run_with_backend(&a, &fresh).unwrap();
    assert_eq!(fresh.instances_run.load(Ordering::SeqCst), 80 - 32);
    assert_eq!(
        read(&out.join("instances.csv")),
        read(&t.path().join("whole/instances.csv"))
    );
    assert_eq!(
        read(&out.join("summary.csv")),
        read(&t.path().join("whole/summary.csv"))
    );

    // Resuming a finished run re-derives the reports and computes nothing.
    let idle = Fake::new();
    run_cmd::run_with_backend(&a, &idle).unwrap();
    assert_eq!(idle.instances_run.load(Ordering::SeqCst), 0);
}

#[test]
fn small_backend_batches_do_not_change_the_result() {
    let t = tempfile::tempdir().unwrap();
    let cfg = write_config(t.path(), "s.toml", TWO_SCENARIOS);
    run_cmd::run_with_backend(&run_args(&cfg, &t.path().join("a")), &Fake::new()).unwrap();
    let small = Fake {
        max_batch: 3,
        ..Fake::new()
    };
    run_cmd::run_with_backend(&run_args(&cfg, &t.path().join("b")), &small).unwrap();
    assert_eq!(
        read(&t.path().join("a/instances.csv")),
        read(&t.path().join("b/instances.csv"))
    );
    // 5 batches of ≤ 16 in pieces of ≤ 3: 6 calls per full batch, 6 for the last 16.
    assert_eq!(small.calls.load(Ordering::SeqCst), 30);
}
