//! Issue 18's streamed joins (`src/sweep/tables/index_order.rs`): `ridesweep merge` of CSV shards
//! and `ridesweep export DIR --to csv` of a merged Parquet run write the unsharded run's
//! `instances.csv` byte for byte, by a k-way merge by index that holds a chunk of rows
//! per shard, run as the binary under an address-space limit below what holding the
//! rows would take.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::common::sweep_fake::*;

/// Two scenarios on 2500 points, every column (≈ 9 kB of CSV per instance: 45 MB), batches
/// of 700 (parts that end mid-point).
static SWEEP: std::sync::LazyLock<String> =
    std::sync::LazyLock::new(|| passive_and_smc(2500, 4242, 700, &[SPEED_10_30], ""));

/// The binary with `args`, under `ulimit -v` of `kib` KiB; its stderr on failure.
fn ridesweep(kib: u64, args: &[&str]) {
    let quoted: Vec<String> = args.iter().map(|a| format!("'{a}'")).collect();
    let o = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -v {kib} && exec '{}' {}",
            env!("CARGO_BIN_EXE_ridesweep"),
            quoted.join(" ")
        ))
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "ridesweep {args:?} under ulimit -v {kib}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

fn run(dir: &Path, name: &str, format: &str, shard: Option<String>) -> PathBuf {
    let text = format!("{}\n[sweep.output]\nformat = \"{format}\"\n", *SWEEP);
    let cfg = write_config(dir, &format!("{name}.toml"), &text);
    let out = dir.join(name);
    let mut args = run_args(&cfg, &out);
    if let Some(s) = shard {
        args.shard = s.parse().unwrap();
    }
    ridesweep::cli::run_cmd::run_with_backend(
        &args,
        &ridesweep::sim::synthetic_backend::SyntheticBackend,
    )
    .unwrap();
    out
}

/// Address space for merge and export (KiB): the binary's own mappings (≈ 300 MB of
/// address space before any row) and the bounded buffers fit with room for more cores'
/// threads. It is a guard, not the measurement: at this test's 45 MB table the old join
/// (every row held as a string, then the joined text) also fits; at 4 shards of 363 MB the
/// old merge needed more than 600 MB of address space and this one runs in 450 MB
/// (results/bench/growth.md).
const LIMIT_KIB: u64 = 1_000_000;

#[test]
fn merged_csv_shards_and_the_csv_export_of_merged_parquet_shards_are_the_whole_table() {
    let t = tempfile::tempdir().unwrap();
    let whole = run(t.path(), "whole", "csv", None);
    let expected = std::fs::read(whole.join("instances.csv")).unwrap();
    for format in ["csv", "parquet"] {
        let dirs: Vec<String> = (1..=5)
            .map(|k| {
                let d = run(
                    t.path(),
                    &format!("{format}{k}"),
                    format,
                    Some(format!("{k}/5")),
                );
                d.display().to_string()
            })
            .collect();
        let merged = t.path().join(format!("merged-{format}"));
        let mut args = vec!["merge"];
        args.extend(dirs.iter().map(String::as_str));
        let out = merged.display().to_string();
        args.extend(["--out", &out]);
        ridesweep(LIMIT_KIB, &args);
        if format == "parquet" {
            assert!(!merged.join("instances.csv").exists());
            ridesweep(LIMIT_KIB, &["export", &out, "--to", "csv"]);
        }
        let got = std::fs::read(merged.join("instances.csv")).unwrap();
        assert_eq!(got.len(), expected.len(), "{format}");
        assert!(
            got == expected,
            "{format}: the merged table differs from the whole run's"
        );
    }
}
