//! `ridesweep report DIR`: the report of a finished run folder written again from its
//! results alone — byte for byte the report the run wrote, with nothing else touched —
//! and clear refusals of folders it cannot read.

use std::collections::BTreeMap;
use std::path::Path;

use crate::common::sweep_fake::*;
use ridesweep::cli::{merge_cmd, report_cmd, run_cmd};

/// Every file of `dir` (recursively) with its bytes.
fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let rel = p.strip_prefix(dir).unwrap().display().to_string();
                out.insert(rel, std::fs::read(&p).unwrap());
            }
        }
    }
    out
}

fn report(dir: &Path) -> anyhow::Result<()> {
    report_cmd::run(&report_cmd::ReportArgs {
        dir: dir.to_path_buf(),
        memory: None,
    })
}

/// A finished run whose report covers the sensitivity, stability and scenario sections.
fn finished_run(t: &Path) -> std::path::PathBuf {
    let cfg = write_config(t, "s.toml", TWO_SCENARIOS);
    let out = t.join("run");
    run_cmd::run_with_backend(&run_args(&cfg, &out), &Fake::new()).unwrap();
    out
}

#[test]
fn report_rewrites_the_runs_report_byte_for_byte_and_nothing_else() {
    let t = tempfile::tempdir().unwrap();
    let out = finished_run(t.path());
    let before = files(&out);
    let svgs = before.keys().filter(|k| k.starts_with("plots/")).count();
    assert!(svgs >= 3, "the report has figures to regenerate ({svgs})");
    // The report and its figures gone, then written again from the folder alone.
    std::fs::remove_file(out.join("report.md")).unwrap();
    std::fs::remove_dir_all(out.join("plots")).unwrap();
    report(&out).unwrap();
    let after = files(&out);
    assert_eq!(
        before.keys().collect::<Vec<_>>(),
        after.keys().collect::<Vec<_>>(),
        "the same files"
    );
    for (name, bytes) in &before {
        assert!(after[name] == *bytes, "{name} differs after `report`");
    }
    // The report names the build that computed the run (its manifest's), not the one
    // that wrote the report: regenerating with a newer build keeps that line.
    let manifest: serde_json::Value =
        serde_json::from_str(&read(&out.join("manifest.json"))).unwrap();
    let commit = manifest["git_commit"].as_str().unwrap();
    assert!(read(&out.join("report.md")).contains(&format!("(commit `{commit}`)")));
}

#[test]
fn a_merged_folders_report_is_regenerated_too() {
    let t = tempfile::tempdir().unwrap();
    let cfg = write_config(t.path(), "s.toml", TWO_SCENARIOS);
    let mut dirs = Vec::new();
    for k in 1..=2 {
        let out = t.path().join(format!("shard{k}"));
        let mut a = run_args(&cfg, &out);
        a.shard = format!("{k}/2").parse().unwrap();
        run_cmd::run_with_backend(&a, &Fake::new()).unwrap();
        dirs.push(out);
    }
    let merged = t.path().join("merged");
    merge_cmd::run(&merge_cmd::MergeArgs {
        dirs,
        out: merged.clone(),
        memory: None,
    })
    .unwrap();
    let text = read(&merged.join("report.md"));
    assert!(
        text.contains("shards 1/2, 2/2"),
        "the merged report lists its shards"
    );
    std::fs::remove_file(merged.join("report.md")).unwrap();
    report(&merged).unwrap();
    assert_eq!(read(&merged.join("report.md")), text);
}

#[test]
fn folders_that_cannot_give_a_report_are_refused_by_name() {
    let t = tempfile::tempdir().unwrap();
    let e = report(t.path()).unwrap_err().to_string();
    assert!(e.contains("run.json missing"), "{e}");

    let out = finished_run(t.path());
    let table = std::fs::read(out.join("instances.csv")).unwrap();
    std::fs::remove_file(out.join("instances.csv")).unwrap();
    let e = report(&out).unwrap_err().to_string();
    assert!(e.contains("instances.csv") && e.contains("missing"), "{e}");
    std::fs::write(out.join("instances.csv"), &table).unwrap();

    std::fs::rename(out.join("manifest.json"), out.join("m.json")).unwrap();
    let e = report(&out).unwrap_err().to_string();
    assert!(e.contains("not finished"), "{e}");
    std::fs::rename(out.join("m.json"), out.join("manifest.json")).unwrap();

    // A table that lost rows is not the run the manifest describes.
    let text = String::from_utf8(table).unwrap();
    let short: Vec<&str> = text.lines().take(10).collect();
    std::fs::write(out.join("instances.csv"), short.join("\n") + "\n").unwrap();
    let e = report(&out).unwrap_err().to_string();
    assert!(e.contains("holds 9 instances, its manifest 80"), "{e}");
}

#[test]
fn the_binary_exits_2_on_a_folder_that_is_no_run() {
    let t = tempfile::tempdir().unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_ridesweep"))
        .arg("report")
        .arg(t.path())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("run.json missing"));
}
