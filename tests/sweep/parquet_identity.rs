//! Issue 31, the Parquet publish and the identity of parts, shards and tables (one named
//! test per item): an interrupted publish (1), tables of two precisions (2), a merge of
//! Parquet shards holding another shard's part (5), a report or resume of a table holding
//! another run's part or one part twice (6), empty shards (10), export row counts and
//! output paths (14), finished runs re-derived with another precision or column selection
//! (15); and the crash-consistency of the publish (a fault at every one of its steps).

use std::path::{Path, PathBuf};

use crate::common::sweep_fake::*;
use ridesweep::cli::export_cmd::{self, ExportArgs, TableFormat};
use ridesweep::cli::run_cmd;
use ridesweep::sim::Backend;

/// `points` points × 2 scenarios, batches of 2, Parquet unless `extra` says otherwise
/// (further `[sweep.output]` lines).
fn sweep(points: u64, seed: u64, extra: &str) -> String {
    passive_and_smc(
        points,
        seed,
        2,
        &[SPEED_10_30, C_LOG_UNIFORM],
        &format!("\n[sweep.output]\nformat = \"parquet\"\n{extra}"),
    )
}

fn run_in(
    cfg: &Path,
    out: &Path,
    shard: &str,
    resume: bool,
    backend: &dyn Backend,
) -> anyhow::Result<()> {
    let mut a = run_args(cfg, out);
    a.shard = shard.parse().unwrap();
    a.resume = resume;
    run_cmd::run_with_backend(&a, backend)
}

fn crashing_at(call: usize) -> Fake {
    Fake {
        fail_after: Some(call),
        ..Fake::new()
    }
}

/// The table of a finished folder as the CSV export writes it (rows in instance order).
fn table_csv(dir: &Path) -> String {
    let to = dir.with_extension("export.csv");
    let _ = std::fs::remove_file(&to);
    export_cmd::run(&ExportArgs {
        dir: dir.to_path_buf(),
        to: TableFormat::Csv,
        out: Some(to.clone()),
    })
    .unwrap_or_else(|e| panic!("export of {}: {e:#}", dir.display()));
    read(&to)
}

fn copy_dir(from: &Path, to: &Path) {
    let st = std::process::Command::new("cp")
        .arg("-a")
        .arg(from)
        .arg(to)
        .status()
        .unwrap();
    assert!(st.success());
}

fn part(dir: &Path, folder: &str, k: usize) -> PathBuf {
    dir.join(folder).join(format!("part-{k:06}.parquet"))
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map(|r| {
            r.map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

fn manifest_here(dir: &Path) -> u64 {
    let m: serde_json::Value = serde_json::from_str(&read(&dir.join("manifest.json"))).unwrap();
    m["counts"]["here"].as_u64().unwrap()
}

#[test]
fn an_interrupted_parquet_publish_is_completed_from_its_parts_not_finished_with_part_of_the_table()
{
    let t = tempfile::tempdir().unwrap();
    let cfg = write_config(t.path(), "p.toml", &sweep(12, 31, ""));
    let whole = t.path().join("whole");
    run_in(&cfg, &whole, "1/1", false, &Fake::new()).unwrap();
    // 24 instances in 12 parts; the run stops before its last batch, then what a kill -9
    // between two renames of a publish leaves: instances/ with the first parts, parts/
    // with the others.
    let cut = t.path().join("cut");
    assert!(run_in(&cfg, &cut, "1/1", false, &crashing_at(11)).is_err());
    std::fs::create_dir(cut.join("instances")).unwrap();
    for k in 0..5 {
        std::fs::rename(part(&cut, "parts", k), part(&cut, "instances", k)).unwrap();
    }
    // The same with parts/ gone as well (a folder of the old publish's resume).
    let gone = t.path().join("gone");
    copy_dir(&cut, &gone);
    std::fs::remove_dir_all(gone.join("parts")).unwrap();
    for dir in [&cut, &gone] {
        run_in(&cfg, dir, "1/1", true, &Fake::new())
            .unwrap_or_else(|e| panic!("{}: {e:#}", dir.display()));
        assert_eq!(manifest_here(dir), 24, "{}", dir.display());
        assert_eq!(table_csv(dir), table_csv(&whole), "{}", dir.display());
        assert_eq!(
            read(&dir.join("summary.csv")),
            read(&whole.join("summary.csv"))
        );
        assert_eq!(files_in(&dir.join("instances")).len(), 12);
    }
}

#[test]
fn a_resume_or_merge_with_another_metric_precision_is_refused_and_a_part_of_another_type_redone() {
    let t = tempfile::tempdir().unwrap();
    let f64_cfg = write_config(t.path(), "a.toml", &sweep(12, 32, ""));
    let f32_cfg = write_config(
        t.path(),
        "b.toml",
        &sweep(12, 32, "metric_precision = \"f32\"\n"),
    );
    let cut = t.path().join("cut");
    assert!(run_in(&f64_cfg, &cut, "1/1", false, &crashing_at(5)).is_err());
    let e = run_in(&f32_cfg, &cut, "1/1", true, &Fake::new()).unwrap_err();
    assert!(
        format!("{e:#}").contains("sweep.output.metric_precision"),
        "{e:#}"
    );
    assert_eq!(files_in(&cut.join("parts")).len(), 10, "nothing removed");
    // A part of the f32 run (its aggregates beside it) put into the f64 run's parts/:
    // redone, so that every file of the table is Float64.
    let other = t.path().join("other");
    assert!(run_in(&f32_cfg, &other, "1/1", false, &crashing_at(5)).is_err());
    for name in ["part-000001.parquet", "part-000001.agg.json"] {
        std::fs::copy(other.join("parts").join(name), cut.join("parts").join(name)).unwrap();
    }
    run_in(&f64_cfg, &cut, "1/1", true, &Fake::new()).unwrap();
    for f in files_in(&cut.join("instances")) {
        let file = std::fs::File::open(cut.join("instances").join(&f)).unwrap();
        let b =
            parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(file).unwrap();
        let last = b.schema().fields().last().unwrap().data_type().clone();
        assert_eq!(last, arrow_schema::DataType::Float64, "{f}");
    }
    // Shards of the two precisions are not merged.
    let (s1, s2) = (t.path().join("s1"), t.path().join("s2"));
    run_in(&f64_cfg, &s1, "1/2", false, &Fake::new()).unwrap();
    run_in(&f32_cfg, &s2, "2/2", false, &Fake::new()).unwrap();
    let e = ridesweep::sweep::merge::merge_runs(&[s1, s2], &t.path().join("m")).unwrap_err();
    assert!(e.to_string().contains("metric_precision"), "{e}");
}

#[test]
fn merge_refuses_a_parquet_part_that_holds_another_shard_s_rows() {
    let t = tempfile::tempdir().unwrap();
    let cfg = write_config(t.path(), "m.toml", &sweep(6, 35, ""));
    let dirs: Vec<PathBuf> = (1..=3).map(|k| t.path().join(format!("s{k}"))).collect();
    for (k, d) in dirs.iter().enumerate() {
        run_in(&cfg, d, &format!("{}/3", k + 1), false, &Fake::new()).unwrap();
    }
    // Shard 1's first part (instances 0, 3) copied over shard 3's (instances 2, 5).
    let bad = part(&dirs[2], "instances", 0);
    std::fs::copy(part(&dirs[0], "instances", 0), &bad).unwrap();
    let e = ridesweep::sweep::merge::merge_runs(&dirs, &t.path().join("m")).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains(&bad.display().to_string()), "{msg}");
    assert!(msg.contains("shard 3/3"), "{msg}");
}

#[test]
fn report_and_resume_refuse_a_part_of_another_run_or_a_part_twice() {
    let t = tempfile::tempdir().unwrap();
    let (ca, cb) = (
        write_config(t.path(), "a.toml", &sweep(6, 36, "")),
        write_config(t.path(), "b.toml", &sweep(6, 37, "")),
    );
    let (a, b) = (t.path().join("a"), t.path().join("b"));
    run_in(&ca, &a, "1/1", false, &Fake::new()).unwrap();
    run_in(&cb, &b, "1/1", false, &Fake::new()).unwrap();
    let summary = read(&a.join("summary.csv"));
    // Another run's part (another seed: other roads and parameters), and part 0 again.
    let foreign = t.path().join("foreign");
    copy_dir(&a, &foreign);
    std::fs::copy(part(&b, "instances", 1), part(&foreign, "instances", 1)).unwrap();
    let twice = t.path().join("twice");
    copy_dir(&a, &twice);
    std::fs::copy(part(&a, "instances", 0), part(&twice, "instances", 1)).unwrap();
    for (dir, needle) in [(&foreign, "config hash"), (&twice, "instance")] {
        let bad = part(dir, "instances", 1).display().to_string();
        let e = ridesweep::report::write_report(dir).unwrap_err();
        assert!(e.to_string().contains(&bad), "{e}");
        assert!(e.to_string().contains(needle), "{e}");
        let e = run_in(&ca, dir, "1/1", true, &Fake::new()).unwrap_err();
        assert!(format!("{e:#}").contains(&bad), "{e:#}");
        assert_eq!(read(&dir.join("summary.csv")), summary, "not rewritten");
    }
    // A CSV table with instance 4 twice and instance 5 missing.
    let cc = write_config(
        t.path(),
        "c.toml",
        &sweep(6, 36, "").replace("parquet", "csv"),
    );
    let c = t.path().join("c");
    run_in(&cc, &c, "1/1", false, &Fake::new()).unwrap();
    let text = read(&c.join("instances.csv"));
    let mut lines: Vec<&str> = text.lines().collect();
    lines[6] = lines[5];
    std::fs::write(c.join("instances.csv"), lines.join("\n") + "\n").unwrap();
    let e = ridesweep::report::write_report(&c).unwrap_err();
    assert!(e.to_string().contains("instance 5"), "{e}");
    let e = run_in(&cc, &c, "1/1", true, &Fake::new()).unwrap_err();
    assert!(format!("{e:#}").contains("instance 5"), "{e:#}");
}

#[test]
fn an_empty_parquet_shard_finishes_and_merges_and_an_empty_instances_folder_resumes() {
    let t = tempfile::tempdir().unwrap();
    // 3 points × 2 scenarios = 6 instances in 8 shards: shards 7/8 and 8/8 hold none.
    let cfg = write_config(t.path(), "e.toml", &sweep(3, 40, ""));
    let whole = t.path().join("whole");
    run_in(&cfg, &whole, "1/1", false, &Fake::new()).unwrap();
    let dirs: Vec<PathBuf> = (1..=8).map(|k| t.path().join(format!("s{k}"))).collect();
    for (k, d) in dirs.iter().enumerate() {
        run_in(&cfg, d, &format!("{}/8", k + 1), false, &Fake::new())
            .unwrap_or_else(|e| panic!("shard {}/8: {e:#}", k + 1));
    }
    assert_eq!(manifest_here(&dirs[7]), 0);
    let merged = t.path().join("merged");
    ridesweep::sweep::merge::merge_runs(&dirs, &merged).unwrap();
    ridesweep::report::write_report(&merged).unwrap();
    assert_eq!(
        read(&merged.join("summary.csv")),
        read(&whole.join("summary.csv"))
    );
    assert_eq!(table_csv(&merged), table_csv(&whole));
    // A kill right after instances/ was created (empty), parts/ whole but the last batch.
    let cut = t.path().join("cut");
    assert!(run_in(&cfg, &cut, "1/1", false, &crashing_at(2)).is_err());
    std::fs::create_dir(cut.join("instances")).unwrap();
    run_in(&cfg, &cut, "1/1", true, &Fake::new()).unwrap();
    assert_eq!(table_csv(&cut), table_csv(&whole));
}

#[test]
fn export_compares_its_rows_with_the_manifest_and_never_writes_into_a_run_s_table() {
    let t = tempfile::tempdir().unwrap();
    let cfg = write_config(t.path(), "x.toml", &sweep(6, 41, ""));
    let p = t.path().join("p");
    run_in(&cfg, &p, "1/1", false, &Fake::new()).unwrap();
    let export = |dir: &Path, to: TableFormat, out: Option<PathBuf>| {
        export_cmd::run(&ExportArgs {
            dir: dir.to_path_buf(),
            to,
            out,
        })
    };
    // One part of six removed: 10 of the manifest's 12 rows.
    let lost = t.path().join("lost");
    copy_dir(&p, &lost);
    std::fs::remove_file(part(&lost, "instances", 2)).unwrap();
    let e = export(&lost, TableFormat::Csv, None).unwrap_err();
    assert!(format!("{e:#}").contains("10"), "{e:#}");
    assert!(format!("{e:#}").contains("manifest"), "{e:#}");
    assert!(!lost.join("instances.csv").exists());
    // A CSV table cut to 7 of its 12 rows.
    let cc = write_config(
        t.path(),
        "c.toml",
        &sweep(6, 41, "").replace("parquet", "csv"),
    );
    let c = t.path().join("c");
    run_in(&cc, &c, "1/1", false, &Fake::new()).unwrap();
    let text = read(&c.join("instances.csv"));
    let kept: Vec<&str> = text.lines().take(8).collect();
    std::fs::write(c.join("instances.csv"), kept.join("\n") + "\n").unwrap();
    let e = export(&c, TableFormat::Parquet, None).unwrap_err();
    assert!(format!("{e:#}").contains("7"), "{e:#}");
    assert!(format!("{e:#}").contains("manifest"), "{e:#}");
    assert!(!c.join("instances.parquet").exists());
    // --out inside the run's own table folder is refused, whatever the format.
    export(&p, TableFormat::Csv, None).unwrap();
    for (to, name) in [
        (TableFormat::Parquet, "zz.parquet"),
        (TableFormat::Csv, "zz.csv"),
    ] {
        let out = p.join("instances").join(name);
        let e = export(&p, to, Some(out.clone())).unwrap_err();
        assert!(format!("{e:#}").contains("instances"), "{e:#}");
        assert!(!out.exists());
    }
    assert_eq!(files_in(&p.join("instances")).len(), 6);
}

#[test]
fn a_finished_run_re_derived_with_another_precision_or_column_selection_is_refused() {
    let t = tempfile::tempdir().unwrap();
    let f32_cfg = write_config(
        t.path(),
        "a.toml",
        &sweep(6, 42, "metric_precision = \"f32\"\n"),
    );
    let f64_cfg = write_config(t.path(), "b.toml", &sweep(6, 42, ""));
    let a = t.path().join("a");
    run_in(&f32_cfg, &a, "1/1", false, &Fake::new()).unwrap();
    let e = run_in(&f64_cfg, &a, "1/1", true, &Fake::new()).unwrap_err();
    assert!(
        format!("{e:#}").contains("sweep.output.metric_precision"),
        "{e:#}"
    );
    assert!(read(&a.join("manifest.json")).contains("\"metric_storage\""));
    let sel = "[\"seat.*\", \"head.*\", \"*.fdp_hours\", \"travel_*.peak\", \"road.*\"]";
    let fewer = "[\"seat.*\", \"*.fdp_hours\", \"travel_*.peak\", \"road.*\"]";
    let c1 = write_config(
        t.path(),
        "c1.toml",
        &sweep(6, 42, &format!("columns = {sel}\n")),
    );
    let c2 = write_config(
        t.path(),
        "c2.toml",
        &sweep(6, 42, &format!("columns = {fewer}\n")),
    );
    let c = t.path().join("c");
    run_in(&c1, &c, "1/1", false, &Fake::new()).unwrap();
    let e = run_in(&c2, &c, "1/1", true, &Fake::new()).unwrap_err();
    assert!(format!("{e:#}").contains("sweep.output.columns"), "{e:#}");
}
