//! Issue 18's columnar results and bounded-memory statistics (`src/sweep/{columns,
//! aggregate,table_source,budget}.rs`): a Parquet run and a CSV run give the same
//! summary.csv; shards merged from their aggregates equal the single pass; the sketch path
//! of the summary stays within its stated error of the exact quantiles; a torn Parquet
//! part is redone on `--resume`; `[sweep.output] columns` errors name the pattern.

use std::path::Path;

use crate::common::sweep_fake::*;
use ridesweep::sim::synthetic_backend::SyntheticBackend;
use ridesweep::stats::sketch::QuantileSketch;
use ridesweep::sweep::aggregate::AGG_FILE;

/// Two scenarios on 600 points with swept C and speed, batches of 256 (several parts,
/// the last one short), every column kept.
static SWEEP: std::sync::LazyLock<String> = std::sync::LazyLock::new(|| {
    passive_and_smc(
        600,
        1818,
        256,
        &[SPEED_10_30, C_LOG_UNIFORM],
        r#"
[sweep.sensitivity]
outputs = ["seat.a_w"]
"#,
    )
});

/// A memory budget below one column of the runs here (1200 rows × 328 B), so that the
/// summary takes the sketches' quantiles (the CLI refuses less than 1 MiB; the library
/// takes any).
const TINY: u64 = 64 << 10;

fn with_output(format: &str, columns: &str) -> String {
    format!(
        "{}\n[sweep.output]\nformat = \"{format}\"\ncolumns = {columns}\n",
        *SWEEP
    )
}

fn run_synthetic(dir: &Path, name: &str, sweep: &str, memory: Option<u64>) -> std::path::PathBuf {
    let cfg = write_config(dir, &format!("{name}.toml"), sweep);
    let out = dir.join(name);
    let mut args = run_args(&cfg, &out);
    args.memory = memory;
    ridesweep::cli::run_cmd::run_with_backend(&args, &SyntheticBackend).unwrap();
    out
}

#[test]
fn parquet_and_csv_runs_give_byte_identical_summaries() {
    let t = tempfile::tempdir().unwrap();
    let csv = run_synthetic(t.path(), "csv", &with_output("csv", "\"all\""), None);
    let pq = run_synthetic(t.path(), "pq", &with_output("parquet", "\"all\""), None);
    for f in ["summary.csv", "sensitivity.csv", "diverged.csv"] {
        assert_eq!(read(&csv.join(f)), read(&pq.join(f)), "{f}");
    }
    // The Parquet table is a folder of part files (600 × 2 instances in batches of 256:
    // 5 parts), no instances.csv, no parts/ left.
    let parts: Vec<_> = std::fs::read_dir(pq.join("instances")).unwrap().collect();
    assert_eq!(parts.len(), 5);
    assert!(!pq.join("instances.csv").exists() && !pq.join("parts").exists());
    // ≤ 25 % is the target on large runs; a small synthetic one must at least halve it.
    let pq_bytes: u64 = std::fs::read_dir(pq.join("instances"))
        .unwrap()
        .map(|e| e.unwrap().metadata().unwrap().len())
        .sum();
    let csv_bytes = std::fs::metadata(csv.join("instances.csv")).unwrap().len();
    assert!(
        (pq_bytes as f64) < 0.5 * csv_bytes as f64,
        "Parquet {pq_bytes} B, CSV {csv_bytes} B"
    );
    // The report reads either.
    let strip = |p: &Path| {
        read(&p.join("report.md"))
            .lines()
            .filter(|l| !l.starts_with("| backend time"))
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(strip(&csv), strip(&pq));
}

fn aggregates(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&read(&dir.join(AGG_FILE))).unwrap()
}

#[test]
fn shards_merged_from_their_aggregates_equal_the_single_pass() {
    let t = tempfile::tempdir().unwrap();
    let sweep = with_output(
        "parquet",
        "[\"seat.*\", \"head.*\", \"*.fdp_hours\", \"travel_*.peak\", \"road.*\"]",
    );
    let whole = run_synthetic(t.path(), "whole", &sweep, None);
    let cfg = write_config(t.path(), "sh.toml", &sweep);
    let mut dirs = Vec::new();
    for k in 1..=3 {
        let d = t.path().join(format!("s{k}"));
        let mut a = run_args(&cfg, &d);
        a.shard = format!("{k}/3").parse().unwrap();
        ridesweep::cli::run_cmd::run_with_backend(&a, &SyntheticBackend).unwrap();
        dirs.push(d);
    }
    let merged = t.path().join("merged");
    ridesweep::sweep::merge::merge_runs_with(&dirs, &merged, None).unwrap();
    assert_eq!(
        read(&merged.join("summary.csv")),
        read(&whole.join("summary.csv"))
    );
    assert_eq!(
        read(&merged.join("sensitivity.csv")),
        read(&whole.join("sensitivity.csv"))
    );
    // The aggregates themselves: counts, exact sums (so means), events and category
    // counts equal bit for bit; sketches give equal quantiles.
    let (a, b) = (aggregates(&whole), aggregates(&merged));
    assert_eq!(a["columns"], b["columns"]);
    for (sa, sb) in a["scenarios"]
        .as_array()
        .unwrap()
        .iter()
        .zip(b["scenarios"].as_array().unwrap())
    {
        assert_eq!(sa["rows"], sb["rows"]);
        assert_eq!(sa["events"], sb["events"]);
        for (ca, cb) in sa["metrics"]
            .as_array()
            .unwrap()
            .iter()
            .zip(sb["metrics"].as_array().unwrap())
        {
            assert_eq!(ca["sum"], cb["sum"]);
            assert_eq!(ca["moments"]["n"], cb["moments"]["n"]);
            assert_eq!(ca["moments"]["min"], cb["moments"]["min"]);
            assert_eq!(ca["moments"]["max"], cb["moments"]["max"]);
            assert_eq!(ca.get("categories"), cb.get("categories"));
            // The same quantiles at every percentile (the crate's dense store may sit at
            // another offset, and its float sum depends on the order of the additions).
            let sk = |c: &serde_json::Value| {
                QuantileSketch::from_json(&c["sketch"].to_string()).expect("a sketch")
            };
            let (qa, qb) = (sk(ca), sk(cb));
            assert_eq!(qa.count(), qb.count());
            for p in 0..=100 {
                let q = p as f64 / 100.0;
                assert_eq!(qa.quantile(q).unwrap(), qb.quantile(q).unwrap(), "q = {q}");
            }
        }
    }
    // The merged table links the shards' parts (no copy): the same inodes.
    use std::os::unix::fs::MetadataExt;
    for e in std::fs::read_dir(merged.join("instances")).unwrap() {
        let m = e.unwrap().metadata().unwrap();
        assert_eq!(m.nlink(), 2, "a hard link to a shard's part");
    }
    // And the whole run's summary forced through the sketches by a 64 KiB budget (less
    // than one column of 1200 rows): the same counts and means (exact sums).
    let sk = run_synthetic(t.path(), "sk", &sweep, Some(TINY));
    let rows = |p: &Path| -> Vec<Vec<String>> {
        read(&p.join("summary.csv"))
            .lines()
            .map(|l| l.split(',').map(String::from).collect())
            .collect()
    };
    let (exact, sketched) = (rows(&whole), rows(&sk));
    // Paired differences too: from the sketches, in one pass in instance order.
    assert_eq!(exact.len(), sketched.len());
    let mut n_sketched = 0;
    for (e, s) in exact.iter().zip(&sketched).skip(1) {
        // Scenario … excluded exactly; the mean is the exact sum's over n there, the
        // two-pass mean of the sorted values here: the same to a few ulp.
        assert_eq!(e[..6], s[..6], "scenario … excluded: {e:?} vs {s:?}");
        if !e[6].is_empty() {
            let (a, b): (f64, f64) = (e[6].parse().unwrap(), s[6].parse().unwrap());
            assert!((a - b).abs() <= 1e-14 * a.abs(), "mean {a} vs {b}");
        }
        if s[1] == "metric" || s[1] == "paired_difference" {
            assert!(s[16].starts_with("ddsketch"), "{s:?}");
            n_sketched += 1;
        }
    }
    assert!(n_sketched > 100, "{n_sketched}");
    let report = read(&sk.join("report.md"));
    assert!(
        report.contains("**Method.**") && report.contains("DDSketch"),
        "{report}"
    );
}

/// Type-7-free order statistics of a column of the CSV table, per scenario.
fn column(dir: &Path, scenario: &str, name: &str) -> Vec<f64> {
    let text = read(&dir.join("instances.csv"));
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let k = head.iter().position(|h| *h == name).unwrap();
    let status = head.iter().position(|h| *h == "status").unwrap();
    let mut v: Vec<f64> = lines
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|f| f[2] == scenario && f[status] == "ok")
        .map(|f| f[k].parse().unwrap())
        .collect();
    v.sort_by(f64::total_cmp);
    v
}

#[test]
fn sketched_quantiles_stay_within_their_stated_error() {
    use ridesweep::stats::sketch::RELATIVE_ERROR;
    let t = tempfile::tempdir().unwrap();
    let sk = run_synthetic(t.path(), "sk", &with_output("csv", "\"all\""), Some(TINY));
    let summary = read(&sk.join("summary.csv"));
    let mut checked = 0;
    for (scenario, metric) in [
        ("passive", "seat.a_w"),
        ("smc", "seat.a_w"),
        ("passive", "head.vdv"),
        ("smc", "travel_1.peak"),
    ] {
        let v = column(&sk, scenario, metric);
        let row: Vec<&str> = summary
            .lines()
            .map(|l| l.split(',').collect::<Vec<_>>())
            .find(|f| f[0] == scenario && f[2] == metric)
            .unwrap();
        assert!(
            row[16].starts_with("ddsketch"),
            "the sketch's quantiles: {row:?}"
        );
        for (q, col) in [(0.05, 8), (0.5, 9), (0.95, 10)] {
            let got: f64 = row[col].parse().unwrap();
            let r = (q * (v.len() - 1) as f64).floor() as usize;
            let x = v[r];
            assert!(
                (got - x).abs() <= RELATIVE_ERROR * x.abs() * (1.0 + 1e-9),
                "{scenario} {metric} q = {q}: sketch {got}, order statistic {x}"
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 12);
}

#[test]
fn resume_redoes_a_torn_parquet_part() {
    let t = tempfile::tempdir().unwrap();
    let sweep = with_output("parquet", "\"all\"");
    let clean = run_synthetic(t.path(), "clean", &sweep, None);
    let cfg = write_config(t.path(), "r.toml", &sweep);
    let out = t.path().join("r");
    // Fake's third batch fails: parts 0 and 1 are written, then the run stops.
    let fake = Fake {
        fail_after: Some(2),
        max_batch: 256,
        ..Fake::new()
    };
    let a = run_args(&cfg, &out);
    assert!(ridesweep::cli::run_cmd::run_with_backend(&a, &fake).is_err());
    let part = out.join("parts/part-000001.parquet");
    let bytes = std::fs::read(&part).unwrap();
    std::fs::write(&part, &bytes[..bytes.len() / 2]).unwrap();
    // Resume with the fake (same backend kind): part 1 is redone, part 0 kept.
    let mut a = run_args(&cfg, &out);
    a.resume = true;
    let fake = Fake {
        max_batch: 256,
        ..Fake::new()
    };
    ridesweep::cli::run_cmd::run_with_backend(&a, &fake).unwrap();
    assert_eq!(
        fake.instances_run.load(std::sync::atomic::Ordering::SeqCst),
        1200 - 256
    );
    // The same statistics as an uninterrupted run of the fake.
    let whole = t.path().join("whole");
    let a = run_args(&cfg, &whole);
    ridesweep::cli::run_cmd::run_with_backend(&a, &Fake::new()).unwrap();
    assert_eq!(
        read(&out.join("summary.csv")),
        read(&whole.join("summary.csv"))
    );
    assert!(clean.join("instances").is_dir());
    assert_eq!(
        aggregates(&out),
        aggregates(&whole),
        "aggregates of the resumed run"
    );
}

#[test]
fn column_selections_that_match_nothing_or_drop_what_is_read_are_refused() {
    let t = tempfile::tempdir().unwrap();
    let load = |name: &str, columns: &str| {
        let p = write_config(t.path(), name, &with_output("parquet", columns));
        ridesweep::sweep::load(&p, None)
            .map(|_| ())
            .unwrap_err()
            .to_string()
    };
    let e = load("a.toml", "[\"seat.*\", \"max_travel.peak\"]");
    assert!(
        e.contains("sweep.output.columns")
            && e.contains("`max_travel.peak` matches no metric column"),
        "{e}"
    );
    assert!(e.contains("line"), "names the line: {e}");
    let e = load("b.toml", "[\"seat.*\"]");
    assert!(
        e.contains("drops `") && e.contains("sweep.exceedance"),
        "the default exceedances read pelvis … head FDP hours and travel peaks: {e}"
    );
    let e = load("c.toml", "\"some\"");
    assert!(e.contains("only word allowed is \"all\""), "{e}");
    let e = load("d.toml", "[]");
    assert!(e.contains("keeps no metric column"), "{e}");
}

/// Parquet parts written by the runner carry the passive factor columns (`k_susp_scale` …
/// `b_seat_scale`, between `force_limit` and `status`) where the CSV has them: a Parquet run
/// with swept factors, exported to CSV, is the CSV run's instances.csv byte for byte.
#[test]
fn a_parquet_run_with_swept_passive_factors_exports_to_the_csv_run_s_table() {
    use ridesweep::cli::export_cmd::{self, ExportArgs, TableFormat};
    let t = tempfile::tempdir().unwrap();
    let sweep = SWEEP.replace(
        "[[sweep.scenario]]\nname = \"passive\"",
        "b_susp_scale = { dist = \"uniform\", lo = 0.7, hi = 1.5 }\n\
         k_seat_scale = { list = [0.8, 1.2] }\n\n[[sweep.scenario]]\nname = \"passive\"",
    );
    assert!(sweep.contains("b_susp_scale"));
    let csv = run_synthetic(
        t.path(),
        "csv",
        &format!("{sweep}\n[sweep.output]\nformat = \"csv\"\n"),
        None,
    );
    let pq = run_synthetic(
        t.path(),
        "pq",
        &format!("{sweep}\n[sweep.output]\nformat = \"parquet\"\n"),
        None,
    );
    let back = t.path().join("back.csv");
    export_cmd::run(&ExportArgs {
        dir: pq.clone(),
        to: TableFormat::Csv,
        out: Some(back.clone()),
    })
    .unwrap();
    let (a, b) = (read(&csv.join("instances.csv")), read(&back));
    let head: Vec<&str> = a.lines().next().unwrap().split(',').collect();
    let k = head.iter().position(|h| *h == "b_susp_scale").unwrap();
    // The factor really varies between points (rows 1 and 2 are one point's two scenarios),
    // so a shifted column could not pass.
    let first: Vec<&str> = a
        .lines()
        .skip(1)
        .take(3)
        .map(|l| l.split(',').nth(k).unwrap())
        .collect();
    assert!(
        first.iter().all(|v| *v != "1e0") && first[0] != first[2],
        "{first:?}"
    );
    assert_eq!(a.lines().count(), b.lines().count());
    for (n, (x, y)) in a.lines().zip(b.lines()).enumerate() {
        assert_eq!(x, y, "line {} differs", n + 1);
    }
    assert_eq!(
        read(&csv.join("summary.csv")),
        read(&pq.join("summary.csv"))
    );
}
