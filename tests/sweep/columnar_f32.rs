//! Issue 18's opt-in f32 metric storage (`[sweep.output] metric_precision = "f32"`,
//! `src/sweep/tables/parquet_table.rs`): the metric columns are Float32 and every other column
//! keeps its type; each stored value is the computed f64 rounded to f32; the CSV export
//! writes those values; quantiles read back lie within 2⁻²⁴ of the f64 run's; counts and
//! exceedances (from the f64 outcomes) are unchanged; the manifest and report state it; a
//! CSV table with f32, or a precision that does not exist, is refused by file, key, line.

use std::fs::File;
use std::path::{Path, PathBuf};

use arrow_schema::DataType;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

use crate::common::sweep_fake::*;
use ridesweep::sim::synthetic_backend::SyntheticBackend;
use ridesweep::sweep::table::LEAD_COLUMNS;

static SWEEP: std::sync::LazyLock<String> = std::sync::LazyLock::new(|| {
    passive_and_smc(
        400,
        3232,
        300,
        &[SPEED_10_30, C_LOG_UNIFORM],
        r#"
[sweep.output]
format = "parquet"
"#,
    )
});

fn run(dir: &Path, name: &str, extra: &str) -> PathBuf {
    let cfg = write_config(dir, &format!("{name}.toml"), &format!("{}{extra}", *SWEEP));
    let out = dir.join(name);
    ridesweep::cli::run_cmd::run_with_backend(&run_args(&cfg, &out), &SyntheticBackend).unwrap();
    out
}

fn export_csv(dir: &Path) -> String {
    ridesweep::cli::export_cmd::run(&ridesweep::cli::export_cmd::ExportArgs {
        dir: dir.to_path_buf(),
        to: ridesweep::cli::export_cmd::TableFormat::Csv,
        out: None,
    })
    .unwrap();
    read(&dir.join("instances.csv"))
}

fn field_types(dir: &Path) -> Vec<(String, DataType)> {
    let f = ridesweep::sweep::table_source::parquet_files(&dir.join("instances")).unwrap();
    let b = ParquetRecordBatchReaderBuilder::try_new(File::open(&f[0]).unwrap()).unwrap();
    b.schema()
        .fields()
        .iter()
        .map(|f| (f.name().clone(), f.data_type().clone()))
        .collect()
}

#[test]
fn an_f32_table_holds_the_f64_run_rounded_and_its_quantiles_stay_within_rounding() {
    let t = tempfile::tempdir().unwrap();
    let f64_run = run(t.path(), "f64", "");
    let f32_run = run(t.path(), "f32", "metric_precision = \"f32\"\n");
    // Types: metric columns Float32, every identity, parameter, integer and category column
    // as in the f64 table.
    let (a, b) = (field_types(&f64_run), field_types(&f32_run));
    assert_eq!(a.len(), b.len());
    assert!(a.len() > LEAD_COLUMNS.len() + 400, "every column kept");
    for (j, ((na, ta), (nb, tb))) in a.iter().zip(&b).enumerate() {
        assert_eq!(na, nb);
        if j < LEAD_COLUMNS.len() {
            assert_eq!(ta, tb, "{na}");
        } else {
            assert_eq!((ta, tb), (&DataType::Float64, &DataType::Float32), "{na}");
        }
    }
    assert!(b.iter().any(|(_, t)| matches!(t, DataType::Dictionary(..))));
    assert!(b.iter().any(|(_, t)| *t == DataType::UInt32));
    // Values, through the CSV export of each: lead fields equal; every metric the f64
    // value rounded to f32 (written as the f64 it widens to); empty where empty.
    let (ea, eb) = (export_csv(&f64_run), export_csv(&f32_run));
    let (la, lb): (Vec<&str>, Vec<&str>) = (ea.lines().collect(), eb.lines().collect());
    assert_eq!(la.len(), 801);
    assert_eq!(la[0], lb[0], "same header");
    let mut rounded = 0;
    for (x, y) in la.iter().zip(&lb).skip(1) {
        let (fx, fy): (Vec<&str>, Vec<&str>) = (x.split(',').collect(), y.split(',').collect());
        assert_eq!(fx[..LEAD_COLUMNS.len()], fy[..LEAD_COLUMNS.len()]);
        for (u, v) in fx.iter().zip(&fy).skip(LEAD_COLUMNS.len()) {
            if u.is_empty() {
                assert!(v.is_empty());
                continue;
            }
            let (u, v): (f64, f64) = (u.parse().unwrap(), v.parse().unwrap());
            if u.is_nan() {
                assert!(v.is_nan());
                continue;
            }
            assert_eq!(v, (u as f32) as f64, "{u} stored as {v}");
            rounded += (u != v) as usize;
        }
    }
    assert!(rounded > 100_000, "the values are rounded: {rounded}");
    // summary.csv: exceedances (counted from the f64 outcomes) the same; metric rows'
    // counts the same and their quantiles and means (read back) within 2⁻²⁴.
    let rows = |d: &Path| -> Vec<Vec<String>> {
        read(&d.join("summary.csv"))
            .lines()
            .map(|l| l.split(',').map(String::from).collect())
            .collect()
    };
    let (sa, sb) = (rows(&f64_run), rows(&f32_run));
    assert_eq!(sa.len(), sb.len());
    let tol = ridesweep::sweep::config::F32_RELATIVE_ROUNDING;
    assert!((tol - 5.96e-8).abs() < 1e-10);
    let mut compared = 0;
    for (x, y) in sa.iter().zip(&sb).skip(1) {
        assert_eq!(x[..6], y[..6], "{x:?} vs {y:?}");
        if x[1] == "exceedance" || x[1].starts_with("category") {
            assert_eq!(x, y);
            continue;
        }
        // A paired difference of two stored values carries both operands' rounding
        // (≤ 2⁻²⁴ (|a| + |b|) absolute), which cancellation makes larger relatively: a
        // looser bound there (the values here differ by ≈ 10⁻⁷ relatively).
        // (A difference that is zero but for f64 rounding may come out as 0 here.)
        let (bound, abs) = if x[1] == "paired_difference" {
            (1e-5, 1e-9)
        } else {
            (tol * (1.0 + 1e-6), 1e-300)
        };
        for j in [6, 8, 9, 10] {
            if x[j].is_empty() {
                continue;
            }
            let (u, v): (f64, f64) = (x[j].parse().unwrap(), y[j].parse().unwrap());
            assert!(
                (u - v).abs() <= bound * u.abs() + abs,
                "{} {} col {j}: {u} (f64) vs {v} (f32)",
                x[0],
                x[2]
            );
            compared += 1;
        }
    }
    assert!(compared > 1000, "{compared}");
    let manifest = read(&f32_run.join("manifest.json"));
    assert!(manifest.contains("\"metric_storage\""), "{manifest}");
    assert!(
        manifest.contains("\"relative_rounding\": 5.960464477539063e-8"),
        "{manifest}"
    );
    assert!(!read(&f64_run.join("manifest.json")).contains("metric_storage"));
    let report = read(&f32_run.join("report.md"));
    assert!(report.contains("IEEE binary32"), "{report}");
}

#[test]
fn f32_for_a_csv_table_and_unknown_precisions_are_refused_by_key_and_line() {
    let t = tempfile::tempdir().unwrap();
    for (text, want) in [
        (
            "[sweep]\ninstances = 4\n[sweep.output]\nmetric_precision = \"f32\"\n",
            "applies to Parquet tables only",
        ),
        (
            "[sweep]\ninstances = 4\n[sweep.output]\nformat = \"parquet\"\nmetric_precision = \"f16\"\n",
            "f16",
        ),
    ] {
        let cfg = write_config(t.path(), "bad.toml", text);
        let out = t.path().join("out");
        let e = ridesweep::cli::run_cmd::run_with_backend(&run_args(&cfg, &out), &SyntheticBackend)
            .unwrap_err();
        let e = format!("{e:#}");
        let line = config_text(text)
            .lines()
            .position(|l| l.starts_with("metric_precision"))
            .unwrap()
            + 1;
        assert!(e.contains("bad.toml"), "{e}");
        assert!(e.contains("metric_precision") && e.contains(want), "{e}");
        assert!(e.contains(&format!("line {line}")), "{e}");
        assert!(!out.exists());
    }
}
