//! Issue 18's paired differences and sensitivities beyond the memory budget
//! (`src/sweep/results/paired_stream.rs`, `output::sensitivity_by_output`): the paired rows of
//! summary.csv are still there, with the exact counts and exclusions, exact means and
//! sketch quantiles within the stated error of the differences' order statistics; shards
//! that hold no pair at all (4 shards of 2 scenarios) merge to the same rows; the
//! sensitivities, read one output column at a time, equal the single pass's.

use std::path::{Path, PathBuf};

use crate::common::sweep_fake::*;
use ridesweep::sim::synthetic_backend::SyntheticBackend;
use ridesweep::stats::sketch::RELATIVE_ERROR;

/// Two scenarios on 700 points with swept C and speed, batches of 96 (parts that cut
/// points in two: 96 is even, but the sharded runs' batches hold every 4th instance).
static SWEEP: std::sync::LazyLock<String> = std::sync::LazyLock::new(|| {
    passive_and_smc(
        700,
        2718,
        96,
        &[SPEED_10_30, C_LOG_UNIFORM],
        r#"
[sweep.sensitivity]
outputs = ["seat.a_w", "head.vdv"]

[sweep.report]
metrics = ["seat.a_w", "head.vdv", "seat.a8"]
"#,
    )
});

/// Below one column of these runs (1400 rows × 328 B): every quantile from the sketches.
const TINY: u64 = 64 << 10;

fn sweep(format: &str) -> String {
    format!("{}\n[sweep.output]\nformat = \"{format}\"\n", *SWEEP)
}

fn run(dir: &Path, name: &str, text: &str, shard: Option<&str>, memory: Option<u64>) -> PathBuf {
    let cfg = write_config(dir, &format!("{name}.toml"), text);
    let out = dir.join(name);
    let mut args = run_args(&cfg, &out);
    args.memory = memory;
    if let Some(s) = shard {
        args.shard = s.parse().unwrap();
    }
    ridesweep::cli::run_cmd::run_with_backend(&args, &SyntheticBackend).unwrap();
    out
}

fn rows_of(summary: &str, kind: &str) -> Vec<Vec<String>> {
    summary
        .lines()
        .map(|l| l.split(',').map(String::from).collect::<Vec<_>>())
        .filter(|r| r[1] == kind)
        .collect()
}

/// smc − passive of `metric` per point, from a CSV table (None: either diverged).
fn differences(dir: &Path, metric: &str) -> Vec<Option<f64>> {
    let text = read(&dir.join("instances.csv"));
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let k = head.iter().position(|h| *h == metric).unwrap();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    rows.chunks(2)
        .map(|pair| {
            assert_eq!((pair[0][2], pair[1][2]), ("passive", "smc"));
            let v = |r: &[&str]| r[k].parse::<f64>().ok();
            Some(v(&pair[1])? - v(&pair[0])?)
        })
        .collect()
}

#[test]
fn paired_differences_beyond_the_budget_come_from_sketches_within_their_error() {
    let t = tempfile::tempdir().unwrap();
    let exact = run(t.path(), "exact", &sweep("csv"), None, None);
    let sk = run(t.path(), "sk", &sweep("csv"), None, Some(TINY));
    let (e_rows, s_rows) = (
        rows_of(&read(&exact.join("summary.csv")), "paired_difference"),
        rows_of(&read(&sk.join("summary.csv")), "paired_difference"),
    );
    assert_eq!(e_rows.len(), 3, "one per report metric");
    assert_eq!(s_rows.len(), 3);
    for (e, s) in e_rows.iter().zip(&s_rows) {
        // scenario, kind, name, unit, n, excluded: the same.
        assert_eq!(e[..6], s[..6], "{e:?} vs {s:?}");
        assert!(e[16].is_empty(), "the exact row names no method: {e:?}");
        assert!(s[16].starts_with("ddsketch"), "{s:?}");
        let metric = s[2].split(':').next().unwrap();
        let d = differences(&sk, metric);
        let mut finite: Vec<f64> = d
            .iter()
            .flatten()
            .copied()
            .filter(|x| x.is_finite())
            .collect();
        assert_eq!(s[4], finite.len().to_string());
        assert_eq!(s[5], (d.len() - finite.len()).to_string());
        finite.sort_by(f64::total_cmp);
        let n = finite.len();
        let mean: f64 = s[6].parse().unwrap();
        let direct = finite.iter().sum::<f64>() / n as f64;
        assert!(
            (mean - direct).abs() <= 1e-12 * direct.abs(),
            "{mean} vs {direct}"
        );
        // Differences change sign here (some roads favour either scenario): the sketch's
        // negative half is exercised.
        assert!(
            finite[0] < 0.0 || metric == "seat.a8",
            "{metric}: {}",
            finite[0]
        );
        for (col, q) in [(8, 0.05), (9, 0.5), (10, 0.95)] {
            let x: f64 = s[col].parse().unwrap();
            let r = (q * (n - 1) as f64).floor() as usize;
            let want = finite[r];
            assert!(
                (x - want).abs() <= RELATIVE_ERROR * want.abs() + 1e-15,
                "{metric} q = {q}: sketch {x}, order statistic {want}"
            );
        }
    }
    let report = read(&sk.join("report.md"));
    assert!(
        report.contains("### Paired differences on common roads"),
        "{report}"
    );
    assert!(report.contains("seat.a_w: smc − passive"), "{report}");
}

#[test]
fn shards_without_a_single_pair_merge_to_the_single_pass_paired_rows() {
    let t = tempfile::tempdir().unwrap();
    let text = sweep("parquet");
    let whole = run(t.path(), "whole", &text, None, Some(TINY));
    // 4 shards of 2 scenarios: shard K holds scenario (K − 1) mod 2 only.
    let dirs: Vec<PathBuf> = (1..=4)
        .map(|k| {
            let d = run(
                t.path(),
                &format!("s{k}"),
                &text,
                Some(&format!("{k}/4")),
                Some(TINY),
            );
            let rows = rows_of(&read(&d.join("summary.csv")), "paired_difference");
            for r in &rows {
                assert_eq!(r[4], "0", "shard {k} holds no pair: {r:?}");
            }
            d
        })
        .collect();
    let merged = t.path().join("merged");
    ridesweep::sweep::merge::merge_runs_with(&dirs, &merged, Some(TINY)).unwrap();
    let (a, b) = (
        rows_of(&read(&whole.join("summary.csv")), "paired_difference"),
        rows_of(&read(&merged.join("summary.csv")), "paired_difference"),
    );
    assert_eq!(a.len(), 3);
    // The same differences added in the same (instance) order: every field equal.
    assert_eq!(a, b);
    assert_eq!(a[0][4], "700", "{:?}", a[0]);
}

#[test]
fn sensitivities_read_one_output_at_a_time_equal_the_single_pass() {
    let t = tempfile::tempdir().unwrap();
    let full = run(t.path(), "full", &sweep("parquet"), None, None);
    // 1400 rows: one output's rows (≈ 1400 × 392 B = 549 kB) fit, the report's rows
    // (dozens of columns) do not.
    let mid = run(t.path(), "mid", &sweep("parquet"), None, Some(600_000));
    let report = read(&mid.join("report.md"));
    assert!(
        report.contains("sensitivities are computed one output column at a time"),
        "{report}"
    );
    let sens = read(&full.join("sensitivity.csv"));
    assert!(sens.lines().count() > 4, "{sens}");
    assert_eq!(read(&mid.join("sensitivity.csv")), sens);
    assert!(report.contains("## Sensitivity"), "{report}");
    // Below one output's rows: left out, and said.
    let sk = run(t.path(), "sk", &sweep("parquet"), None, Some(TINY));
    assert_eq!(read(&sk.join("sensitivity.csv")).lines().count(), 1);
    let report = read(&sk.join("report.md"));
    assert!(report.contains("sensitivities not computed"), "{report}");
}
