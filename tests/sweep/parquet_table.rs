//! `sweep::parquet_table` and `ridesweep export` (`src/cli/export_cmd.rs`): a run's
//! instance table through Parquet and back gives the CSV's bytes, with every column's type
//! and categories as documented and the run's identity in the file's metadata.

use std::path::Path;

use crate::common::sweep_fake::*;
use ridesweep::cli::export_cmd::{self, ExportArgs, TableFormat};
use ridesweep::cli::run_cmd::{self, BackendArg};
use ridesweep::sweep::parquet_table::{
    column_kind, read_metadata, schema, ColumnKind, PARQUET_FILE,
};

fn export(dir: &Path, to: TableFormat, out: Option<&Path>) -> anyhow::Result<()> {
    export_cmd::run(&ExportArgs {
        dir: dir.to_path_buf(),
        to,
        out: out.map(Path::to_path_buf),
    })
}

/// CSV → Parquet → CSV of run folder `dir`: the same bytes; returns (CSV, Parquet) sizes.
fn round_trip(dir: &Path) -> (u64, u64) {
    export(dir, TableFormat::Parquet, None).unwrap();
    let back = dir.join("back.csv");
    export(dir, TableFormat::Csv, Some(&back)).unwrap();
    let (a, b) = (read(&dir.join("instances.csv")), read(&back));
    assert_eq!(a.lines().count(), b.lines().count());
    for (k, (x, y)) in a.lines().zip(b.lines()).enumerate() {
        assert_eq!(x, y, "line {} differs after the round trip", k + 1);
    }
    assert_eq!(a, b, "byte for byte");
    let len = |p: &Path| std::fs::metadata(p).unwrap().len();
    (
        len(&dir.join("instances.csv")),
        len(&dir.join(PARQUET_FILE)),
    )
}

/// The file's own schema: every column named as in the CSV header with its documented
/// type, and the categories' values as in the CSV.
fn check_types_and_categories(dir: &Path) {
    use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
    let f = std::fs::File::open(dir.join(PARQUET_FILE)).unwrap();
    let b = ParquetRecordBatchReaderBuilder::try_new(f).unwrap();
    let file_schema = b.schema().clone();
    let header = ridesweep::sweep::table::header();
    let names: Vec<&str> = header.split(',').collect();
    assert_eq!(file_schema.fields().len(), names.len());
    for (f, n) in file_schema.fields().iter().zip(&names) {
        assert_eq!(f.name(), n);
    }
    assert_eq!(file_schema.fields(), schema().fields());
    for (n, t) in [
        ("index", "UInt64"),
        ("road_seed", "UInt32"),
        ("scenario", "Dictionary(Int32, Utf8)"),
        ("status", "Dictionary(Int32, Utf8)"),
        ("c", "Float64"),
        ("seat.a_w", "Float64"),
        ("seat.health_zone", "Float64"),
    ] {
        let f = file_schema.field_with_name(n).unwrap();
        assert_eq!(format!("{:?}", f.data_type()), t, "column {n}");
    }
    assert_eq!(column_kind("diverged_message"), ColumnKind::Category);
    // Categories: the distinct values of the scenario column, read from the file.
    let mut seen = std::collections::BTreeSet::new();
    for batch in b.build().unwrap() {
        let batch = batch.unwrap();
        let col = batch.column_by_name("scenario").unwrap();
        let d = col
            .as_any()
            .downcast_ref::<arrow_array::DictionaryArray<arrow_array::types::Int32Type>>()
            .unwrap();
        let v = d
            .values()
            .as_any()
            .downcast_ref::<arrow_array::StringArray>()
            .unwrap();
        for k in d.keys().iter().flatten() {
            seen.insert(v.value(k as usize).to_string());
        }
    }
    let csv = read(&dir.join("instances.csv"));
    let expected: std::collections::BTreeSet<String> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(2).unwrap().to_string())
        .collect();
    assert_eq!(seen, expected);
}

#[test]
fn parquet_round_trip_of_a_run_with_diverged_rows_equals_the_csv() {
    let t = tempfile::tempdir().unwrap();
    let cfg = write_config(t.path(), "s.toml", TWO_SCENARIOS);
    let out = t.path().join("o");
    let fake = Fake {
        diverge_every: Some(3),
        ..Fake::new()
    };
    run_cmd::run_with_backend(&run_args(&cfg, &out), &fake).unwrap();
    assert!(read(&out.join("instances.csv")).contains(",diverged,"));
    round_trip(&out);
    check_types_and_categories(&out);
    // The run's identity travels in the file.
    let meta = read_metadata(&out.join(PARQUET_FILE)).unwrap();
    let run: serde_json::Value = serde_json::from_str(&read(&out.join("run.json"))).unwrap();
    let get = |k: &str| meta.iter().find(|(m, _)| m == k).map(|(_, v)| v.clone());
    assert_eq!(
        get("ridesweep.config_hash").unwrap(),
        run["config_hash"].as_str().unwrap()
    );
    assert_eq!(get("ridesweep.shard").as_deref(), Some("1/1"));
    assert!(get("ridesweep.backend").unwrap().starts_with("fake on"));
    // Export never replaces a file it did not write.
    let e = export(&out, TableFormat::Parquet, None).unwrap_err();
    assert!(format!("{e:#}").contains("exists"), "{e:#}");
    let e = export(&out, TableFormat::Csv, None).unwrap_err();
    assert!(format!("{e:#}").contains("instances.csv"), "{e:#}");
}

#[test]
fn parquet_round_trip_of_a_cpu_run_and_its_size() {
    let t = tempfile::tempdir().unwrap();
    let sweep = TWO_SCENARIOS
        .replace("instances = 40", "instances = 3")
        .replace("batch = 16", "batch = 4");
    let cfg = write_config(t.path(), "s.toml", &sweep);
    let out = t.path().join("o");
    run_cmd::run_with_backend(
        &run_args(&cfg, &out),
        &ridesweep::sim::CpuBackend::default(),
    )
    .unwrap();
    let (csv, pq) = round_trip(&out);
    check_types_and_categories(&out);
    // Six rows: the file's fixed cost (465 columns' schema, statistics and footer) is larger
    // than the rows; the size is printed, not judged (the synthetic run below is).
    eprintln!(
        "CPU run, 6 instances: instances.csv {csv} B, instances.parquet {pq} B ({:.1} %)",
        100.0 * pq as f64 / csv as f64
    );
}

#[test]
fn parquet_size_of_a_synthetic_run() {
    let t = tempfile::tempdir().unwrap();
    let sweep = TWO_SCENARIOS
        .replace("instances = 40", "instances = 2000")
        .replace("batch = 16", "batch = 1000");
    let cfg = write_config(t.path(), "s.toml", &sweep);
    let out = t.path().join("o");
    let mut args = run_args(&cfg, &out);
    args.backend = BackendArg::Synthetic;
    run_cmd::run_with_factory(&args, run_cmd::default_backend).unwrap();
    let (csv, pq) = round_trip(&out);
    eprintln!(
        "synthetic run, 4000 instances: instances.csv {csv} B, instances.parquet {pq} B ({:.1} %)",
        100.0 * pq as f64 / csv as f64
    );
    assert!(pq < csv);
}

#[test]
fn a_bad_table_is_refused_with_its_line() {
    let t = tempfile::tempdir().unwrap();
    let cfg = write_config(t.path(), "s.toml", TWO_SCENARIOS);
    let out = t.path().join("o");
    run_cmd::run_with_backend(&run_args(&cfg, &out), &Fake::new()).unwrap();
    let p = out.join("instances.csv");
    let text = read(&p);
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    // line 4's road_index column (after scenario and controller) made non-numeric
    let mut f: Vec<String> = lines[3].split(',').map(String::from).collect();
    f[4] = "seven".into();
    lines[3] = f.join(",");
    std::fs::write(&p, lines.join("\n") + "\n").unwrap();
    let e = export(&out, TableFormat::Parquet, None).unwrap_err();
    let msg = format!("{e:#}");
    assert!(
        msg.contains("line 4") && msg.contains("road_index") && msg.contains("seven"),
        "{msg}"
    );
    assert!(!out.join(PARQUET_FILE).exists(), "nothing left behind");
}

/// A run folder whose table is only `instances.parquet` (exported, the CSV removed).
fn parquet_only(dir: &Path) {
    export(dir, TableFormat::Parquet, None).unwrap();
    std::fs::remove_file(dir.join("instances.csv")).unwrap();
}

#[test]
fn report_and_merge_read_a_parquet_table() {
    let t = tempfile::tempdir().unwrap();
    let cfg = write_config(t.path(), "s.toml", TWO_SCENARIOS);
    // The whole run: its report, then the same report from its Parquet table alone.
    let whole = t.path().join("whole");
    run_cmd::run_with_backend(&run_args(&cfg, &whole), &Fake::new()).unwrap();
    let report = read(&whole.join("report.md"));
    let csv = read(&whole.join("instances.csv"));
    parquet_only(&whole);
    ridesweep::report::write_report(&whole).unwrap();
    assert_eq!(
        read(&whole.join("report.md")),
        report,
        "report from the Parquet table"
    );
    // Two shards, one of them as Parquet: the merge equals the unsharded CSV.
    let mut dirs = Vec::new();
    for k in 1..=2 {
        let d = t.path().join(format!("s{k}"));
        let mut a = run_args(&cfg, &d);
        a.shard = format!("{k}/2").parse().unwrap();
        run_cmd::run_with_backend(&a, &Fake::new()).unwrap();
        if k == 2 {
            parquet_only(&d);
        }
        dirs.push(d);
    }
    let merged = t.path().join("merged");
    ridesweep::sweep::merge_runs(&dirs, &merged).unwrap();
    assert_eq!(
        read(&merged.join("instances.csv")),
        csv,
        "merge from a Parquet shard"
    );
}
