//! Issue 17, the fuzz suite that keeps the class of failures away: property-based cases
//! (proptest) through the real binary, each with a time limit.
//!
//! What is generated:
//! - every numeric key of the config schema that `configs/paper.toml` sets (found by walking
//!   it, so a new key is fuzzed without listing it here) and the optional ones it leaves
//!   out, one element of an array at a time, set to 0, −0, negatives, subnormals, 1e±300,
//!   f64::MAX, NaN, ±inf, integers past i64/u32, or a plain value; run through `modes`
//!   (validation, the eigen-solver) and `simulate` (a 1 s drive);
//! - the `[sweep]` keys (counts, seeds, ranges, levels, thresholds, resamples, curves) through
//!   `run --backend cpu` on a 1–2 instance sweep;
//! - every count and size flag: `freq --points/--fmin/--fmax`, `simulate --every/--seed`,
//!   `validate --instances/--duration`, `bench --instances/--scan`, `iso2631
//!   --exposure/--start`, `run --instances/--shard`;
//! - the `[optimize]` table (counts, growth, step size, margin, the objective's q, the
//!   variables' bounds and start, `[optimize.front]`) with a hostile `--front NAME=LO..HI:N`
//!   through `optimize --backend cpu` on 2 candidates × 2 roads (issue 31);
//! - `--memory` values on `report`, `merge` and `run --resume` of a finished run, and
//!   `export --to csv|parquet --out` at hostile targets (missing folders, the run's own
//!   files and table folder, devices, the run folder itself) (issue 31);
//! - malformed CSV files for `iso2631` and for `[road] profile`: cells replaced by NaN, inf,
//!   1e400, words or nothing, rows dropped, doubled or swapped, headers with a BOM, other
//!   separators, doubled or unnamed columns, files cut at a random byte, bytes that are not
//!   UTF-8.
//!
//! The property: exit 0 with finite output (stdout and the result files hold no NaN, and inf
//! only where a column documents it: `force_limit` = none), or exit 2 with a message that
//! names the file or flag; never a panic (exit 101), an abort or other signal, a hang (past
//! [`CASE_LIMIT_S`]), or another exit code.
//!
//! Budget: a fixed seed and a fixed number of cases per property (about a minute in all on
//! the 2-core CI machine). `RIDESWEEP_FUZZ_CASES=N` runs N cases per property instead and
//! `RIDESWEEP_FUZZ_SEED=S` another seed; a failing case is shrunk and printed with the
//! command and the files it ran on, so that it can become a named test (tests/cli/*_hostile.rs).
//! Accepted values that would start long computations (a valid sweep of 10⁷ instances, a
//! GPU validation of 10⁴ s) are not generated: a long run is work, not a hang.

use crate::hostile_support;

use std::path::{Path, PathBuf};

use hostile_support::{bin, repo, run_limited, Outcome};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};

/// Time limit of one case, s: the slowest accepted case (a 2-instance CPU sweep of 1 s in
/// the debug build) takes under 2 s.
const CASE_LIMIT_S: f64 = 30.0;

/// The fixed seed of the CI budget.
const DEFAULT_SEED: u64 = 17;

/// Runs `cases` (or `RIDESWEEP_FUZZ_CASES`) cases of `strategy` through `property`; panics
/// with the shrunk failing case and how to reproduce it.
fn fuzz<S: Strategy>(
    name: &str,
    cases: u32,
    strategy: S,
    property: impl Fn(S::Value) -> Result<(), TestCaseError>,
) where
    S::Value: std::fmt::Debug,
{
    let cases = std::env::var("RIDESWEEP_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(cases);
    let seed = std::env::var("RIDESWEEP_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(DEFAULT_SEED);
    let mut seed_bytes = [0u8; 32];
    seed_bytes[..8].copy_from_slice(&seed.to_le_bytes());
    seed_bytes[8..8 + name.len().min(24)].copy_from_slice(&name.as_bytes()[..name.len().min(24)]);
    let config = Config {
        cases,
        failure_persistence: None,
        // Each shrinking step runs the binary again: a bounded search.
        max_shrink_iters: 64,
        max_shrink_time: 120_000,
        ..Config::default()
    };
    let mut runner = TestRunner::new_with_rng(
        config,
        TestRng::from_seed(RngAlgorithm::ChaCha, &seed_bytes),
    );
    let t0 = std::time::Instant::now();
    if let Err(e) = runner.run(&strategy, property) {
        panic!(
            "fuzz `{name}` (seed {seed}, {cases} cases) found a failing case; add it as a named \
             test in tests/cli/*_hostile.rs:\n{e}"
        );
    }
    eprintln!(
        "fuzz `{name}`: {cases} cases passed in {:.1} s",
        t0.elapsed().as_secs_f64()
    );
}

// ------------------------------------------------------------------------------------------
// Values.

/// A number as the fuzz writes it into a TOML file or onto a command line.
#[derive(Clone, Debug)]
enum Num {
    F(f64),
    /// An integer literal (past i64 or u32, negative, zero…), written as is.
    I(&'static str),
}

impl Num {
    fn toml(&self) -> String {
        match self {
            Num::F(v) if v.is_nan() => "nan".into(),
            Num::F(v) if v.is_infinite() => if *v > 0.0 { "inf" } else { "-inf" }.into(),
            Num::F(v) => format!("{v:e}"),
            Num::I(s) => s.to_string(),
        }
    }

    fn cli(&self) -> String {
        match self {
            // As a person types it: 1e300, not 300 digits.
            Num::F(v) if v.is_finite() && *v != 0.0 && !(1e-4..1e6).contains(&v.abs()) => {
                format!("{v:e}")
            }
            Num::F(v) => format!("{v}"),
            Num::I(s) => s.to_string(),
        }
    }
}

/// The hostile numbers of the issue, and ordinary ones beside them.
fn hostile_num() -> impl Strategy<Value = Num> {
    prop_oneof![
        3 => prop::sample::select(vec![
            0.0,
            -0.0,
            -1.0,
            5e-324,
            2.2e-308,
            1e-300,
            1e300,
            -1e300,
            f64::MAX,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            1e-9,
            1e9,
        ])
        .prop_map(Num::F),
        1 => prop::sample::select(vec![
            "0",
            "-1",
            "1",
            "2",
            "4294967296",
            "9223372036854775807",
            "18446744073709551615",
            "100000000",
        ])
        .prop_map(Num::I),
        1 => (-1e4f64..1e4).prop_map(Num::F),
    ]
}

// ------------------------------------------------------------------------------------------
// Checking an outcome.

/// NaN anywhere, or inf outside the columns that document it, in a result file of `dir`.
fn non_finite_in(dir: &Path) -> Option<String> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return None;
    };
    for e in entries.flatten() {
        let p = e.path();
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        let Ok(text) = std::fs::read_to_string(&p) else {
            continue;
        };
        if name.ends_with(".csv") {
            // A CSV reader, not a split at commas: front.csv quotes statuses that hold
            // commas ("infeasible (binds: travel, holding)").
            let mut r = csv::ReaderBuilder::new()
                .flexible(true)
                .from_reader(text.as_bytes());
            let header: Vec<String> = r
                .headers()
                .map(|h| h.iter().map(String::from).collect())
                .unwrap_or_default();
            for (row, rec) in r.records().enumerate() {
                let Ok(rec) = rec else { continue };
                for (k, cell) in rec.iter().enumerate() {
                    let col = header.get(k).map_or("?", String::as_str);
                    let c = cell.trim().to_ascii_lowercase();
                    // ±inf is documented for `force_limit` (none) and for interval bounds
                    // (`*.upper`, `oos_lower`, …: a distribution-free interval has no such
                    // bound on so few roads; optimize/history.rs).
                    let documented =
                        col == "force_limit" || col.ends_with("upper") || col.ends_with("lower");
                    let bad = c == "nan" || ((c == "inf" || c == "-inf") && !documented);
                    if bad {
                        return Some(format!("{name}: row {}: column `{col}` is {cell}", row + 1));
                    }
                }
            }
        } else if name.ends_with(".md") && has_token(&text, &["NaN"]) {
            return Some(format!("{name} holds NaN"));
        }
    }
    None
}

/// Whether `text` holds one of `tokens` as a word of its own.
fn has_token(text: &str, tokens: &[&str]) -> bool {
    text.split(|c: char| !(c.is_alphanumeric() || c == '.' || c == '-'))
        .any(|w| tokens.contains(&w.trim_start_matches('-')))
}

/// The property: exit 0 with finite output, or exit 2 naming one of `names`.
fn judge(o: &Outcome, what: &str, names: &[&str], out_dirs: &[&Path]) -> Result<(), TestCaseError> {
    let fail = |why: String| {
        Err(TestCaseError::fail(format!(
            "{why}\n  case: {what}\n  stderr: {}",
            o.stderr
        )))
    };
    if let Some(c) = o.crashed() {
        return fail(c);
    }
    match o.code {
        Some(0) => {
            if has_token(&o.stdout, &["NaN", "nan", "inf"]) {
                return fail(format!(
                    "exit 0 with a non-finite value on stdout:\n{}",
                    o.stdout
                ));
            }
            for d in out_dirs {
                if let Some(why) = non_finite_in(d) {
                    return fail(format!("exit 0 with {why}"));
                }
            }
            Ok(())
        }
        Some(2) => {
            if !o.stderr.contains("error") || !names.iter().any(|n| o.stderr.contains(n)) {
                return fail(format!("exit 2 without naming any of {names:?}"));
            }
            Ok(())
        }
        other => fail(format!("exit {other:?}, expected 0 or 2")),
    }
}

fn run_case(args: &[String]) -> Outcome {
    let mut c = bin();
    c.args(args);
    run_limited(c, None, CASE_LIMIT_S)
}

fn s(p: &Path) -> String {
    p.to_str().unwrap().to_string()
}

// ------------------------------------------------------------------------------------------
// Config keys.

/// A config key: its `[table]` and name, and the value paper.toml gives it (the element
/// fuzzed of an array; `None` for keys paper.toml leaves out).
#[derive(Clone, Debug)]
struct Key {
    table: String,
    name: String,
    value: Option<toml::Value>,
}

/// Every numeric key paper.toml sets (arrays included) and the optional numeric ones.
fn config_keys() -> Vec<Key> {
    let text = std::fs::read_to_string(repo().join("configs/paper.toml")).unwrap();
    let table: toml::Table = text.parse().unwrap();
    let mut keys = Vec::new();
    for (t, v) in &table {
        let Some(inner) = v.as_table() else { continue };
        for (name, val) in inner {
            let numeric = |v: &toml::Value| v.is_float() || v.is_integer();
            let is_num = numeric(val) || val.as_array().is_some_and(|a| a.iter().all(numeric));
            if is_num {
                keys.push(Key {
                    table: t.clone(),
                    name: name.clone(),
                    value: Some(val.clone()),
                });
            }
        }
    }
    for (t, name) in [
        ("controller", "force_limit"),
        ("simulation", "metrics_start_s"),
        ("assessment.limits", "crest_factor_max"),
        ("assessment.limits", "mtvv_ratio_max"),
        ("assessment.limits", "vdv_ratio_max"),
        ("assessment.limits", "health_lower_8h_ms2"),
        ("assessment.limits", "health_upper_8h_ms2"),
        ("assessment.limits", "motion_sickness_km"),
    ] {
        keys.push(Key {
            table: t.into(),
            name: name.into(),
            value: None,
        });
    }
    keys
}

/// `key = value`, with element `index` of an array replaced.
fn key_line(key: &Key, index: usize, v: &Num) -> String {
    let value = match &key.value {
        Some(toml::Value::Array(a)) => {
            let i = index % a.len();
            let items: Vec<String> = a
                .iter()
                .enumerate()
                .map(|(k, x)| if k == i { v.toml() } else { x.to_string() })
                .collect();
            format!("[{}]", items.join(", "))
        }
        _ => v.toml(),
    };
    format!("{} = {value}", key.name)
}

/// A config building on paper.toml with a 1 s drive and `line` in `[table]`.
fn overlay(dir: &Path, table: &str, line: &str, extra: &str) -> PathBuf {
    let base = repo().join("configs/paper.toml");
    let mut text = format!("base = \"{}\"\n", base.display());
    if table == "simulation" {
        let dur = if line.starts_with("duration_s") {
            ""
        } else {
            "duration_s = 1.0\n"
        };
        text.push_str(&format!("[simulation]\n{dur}{line}\n"));
    } else {
        text.push_str(&format!(
            "[simulation]\nduration_s = 1.0\n[{table}]\n{line}\n"
        ));
    }
    text.push_str(extra);
    let p = dir.join("fuzz.toml");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn fuzz_config_keys_through_modes_and_simulate() {
    let keys = config_keys();
    assert!(keys.len() > 40, "paper.toml's numeric keys: {}", keys.len());
    let strategy = (0..keys.len(), 0usize..16, hostile_num(), any::<bool>());
    fuzz("config keys", 400, strategy, |(k, index, v, simulate)| {
        let t = tempfile::tempdir().unwrap();
        let key = &keys[k];
        let line = key_line(key, index, &v);
        let cfg = overlay(t.path(), &key.table, &line, "");
        let what = format!("[{}] {line}", key.table);
        let o = run_case(&["modes".into(), s(&cfg)]);
        // A refusal names the file that sets the key: this one, or the base it builds on.
        let files = ["fuzz.toml", "paper.toml"];
        judge(&o, &format!("ridesweep modes {what}"), &files, &[])?;
        // A valid drive of 10⁴ s or a step of 1 µs is a long computation, not a hostile
        // input: the time keys are judged by `modes` (validation) alone.
        let long = key.table == "simulation" && matches!(key.name.as_str(), "duration_s" | "dt_s");
        if simulate && !long && o.code == Some(0) {
            let out = t.path().join("sim");
            let o = run_case(&["simulate".into(), s(&cfg), "--out".into(), s(&out)]);
            judge(&o, &format!("ridesweep simulate {what}"), &files, &[&out])?;
        }
        Ok(())
    });
}

#[test]
fn fuzz_sweep_keys_through_run() {
    // Key lines, `{v}` the fuzzed value. The counts are integers in the schema: a float
    // is a type error, and the integers generated are either tiny or past the counters,
    // so no valid 10⁷-instance run is started.
    let templates: &[&str] = &[
        "instances = {v}",
        "seed = {v}",
        "batch = {v}",
        "[sweep.params]\nspeed = {{ dist = \"uniform\", lo = {v}, hi = 30.0 }}",
        "[sweep.params]\nspeed = {{ dist = \"uniform\", lo = 10.0, hi = {v} }}",
        "[sweep.params]\nc = {{ dist = \"log_uniform\", lo = {v}, hi = 4e-6 }}",
        "[sweep.params]\ntau = {{ dist = \"list\", list = [{v}] }}",
        "[sweep.params]\ngamma = {{ dist = \"normal\", mean = 500.0, std = {v} }}",
        "[sweep.exceedance]\nlevel = {v}",
        "[sweep.exceedance]\ncomfort_a_w = {v}",
        "[sweep.exceedance]\nfdp_hours = [{v}]",
        "[sweep.sensitivity]\nresamples = {v}",
        "[sweep.report]\nfdp_curves_h = [{v}]",
    ];
    let strategy = (0..templates.len(), hostile_num(), any::<bool>());
    fuzz("sweep keys", 150, strategy, |(k, v, smc)| {
        let tpl = templates[k];
        // `instances = 100000000` is past the counters (refused); any other valid count
        // generated is 1 or 2.
        let t = tempfile::tempdir().unwrap();
        let line = tpl
            .replace("{v}", &v.toml())
            .replace("{{", "{")
            .replace("}}", "}");
        let (head, tail) = match line.split_once('\n') {
            Some((h, rest)) => (String::new(), format!("{h}\n{rest}")),
            None => (line.clone(), String::new()),
        };
        let instances = if head.starts_with("instances") {
            ""
        } else {
            "instances = 2\n"
        };
        let batch = if head.starts_with("batch") {
            ""
        } else {
            "batch = 1\n"
        };
        let controller = if smc {
            "sliding_mode\"\ntau = 0.1"
        } else {
            "passive\""
        };
        let sweep = format!(
            "[sweep]\n{instances}{batch}{head}\n[[sweep.scenario]]\nname = \"s\"\ncontroller = \"{controller}\n{tail}\n"
        );
        let base = repo().join("configs/paper.toml");
        let text = format!(
            "base = \"{}\"\n[simulation]\nduration_s = 1.0\n{sweep}",
            base.display()
        );
        let cfg = t.path().join("fuzz.toml");
        std::fs::write(&cfg, &text).unwrap();
        let out = t.path().join("out");
        let o = run_case(&[
            "run".into(),
            s(&cfg),
            "--out".into(),
            s(&out),
            "--backend".into(),
            "cpu".into(),
        ]);
        judge(
            &o,
            &format!("ridesweep run on\n{text}"),
            &["fuzz.toml", "paper.toml"],
            &[&out],
        )
    });
}

// ------------------------------------------------------------------------------------------
// Command-line counts and sizes.

/// One command line with a hostile count or size; `names` are what a refusal must name.
fn cli_case(
    which: usize,
    a: &Num,
    b: &Num,
    dir: &Path,
) -> (Vec<String>, Vec<String>, Option<PathBuf>) {
    let cfg = "configs/paper.toml".to_string();
    let out = dir.join("out");
    let csv = hostile_support::sine_csv(dir, "rec.csv", "t,seat", 1000.0, 2.0);
    let v = |n: &Num| n.cli();
    // `--flag=value`, so that a negative value is the flag's value, not another flag.
    let own = |args: &[&str]| {
        let mut out: Vec<String> = Vec::new();
        let mut it = args.iter().peekable();
        while let Some(a) = it.next() {
            match (a.starts_with("--"), it.peek()) {
                (true, Some(v)) if !v.starts_with("--") => {
                    out.push(format!("{a}={}", it.next().unwrap()))
                }
                _ => out.push(a.to_string()),
            }
        }
        out
    };
    match which % 9 {
        0 => (
            own(&["freq", &cfg, "--points", &v(a), "--out", &s(&out)]),
            vec!["--points".into()],
            Some(out),
        ),
        1 => (
            own(&[
                "freq",
                &cfg,
                "--fmin",
                &v(a),
                "--fmax",
                &v(b),
                "--out",
                &s(&out),
            ]),
            vec!["--fmin".into(), "--fmax".into()],
            Some(out),
        ),
        2 => (
            own(&[
                "simulate",
                &cfg,
                "--every",
                &v(a),
                "--seed",
                &v(b),
                "--out",
                &s(&out),
            ]),
            vec!["--every".into(), "--seed".into()],
            Some(out),
        ),
        // validate and bench: only counts that are refused before any GPU work (an
        // accepted one is a GPU run of that size, not a hostile input).
        3 => (
            own(&[
                "validate",
                &cfg,
                "--instances",
                &invalid_count(a),
                "--duration",
                &v(b),
            ]),
            vec!["--instances".into(), "--duration".into()],
            None,
        ),
        4 => (
            own(&["bench", &cfg, "--instances", &invalid_count(a)]),
            vec!["--instances".into()],
            None,
        ),
        5 => (
            // One entry always refused: a valid scan would be a GPU run.
            own(&[
                "bench",
                &cfg,
                "--instances",
                "1",
                "--scan",
                &format!("{},{}", v(a), invalid_count(b)),
            ]),
            vec!["--instances".into(), "--scan".into()],
            None,
        ),
        6 => (
            own(&[
                "iso2631",
                &s(&csv),
                "--exposure",
                &format!("{}h", v(a)),
                "--start",
                &v(b),
            ]),
            vec!["--exposure".into(), "--start".into(), "rec.csv".into()],
            None,
        ),
        7 => (
            own(&["iso2631", &s(&csv), "--exposure", &format!("{}min", v(a))]),
            vec!["--exposure".into()],
            None,
        ),
        _ => {
            let study = dir.join("study.toml");
            let base = repo().join("configs/paper.toml");
            std::fs::write(
                &study,
                format!("base = \"{}\"\n[simulation]\nduration_s = 1.0\n[sweep]\ninstances = 2\nbatch = 1\n[[sweep.scenario]]\nname = \"p\"\ncontroller = \"passive\"\n", base.display()),
            )
            .unwrap();
            (
                own(&[
                    "run",
                    &s(&study),
                    "--out",
                    &s(&out),
                    "--backend",
                    "cpu",
                    "--instances",
                    &invalid_count(a),
                    "--shard",
                    &format!("{}/{}", v(b), v(a)),
                ]),
                vec!["--instances".into(), "--shard".into()],
                Some(out),
            )
        }
    }
}

/// A count that no command may accept: 0, negative, past the counters, or not an integer.
fn invalid_count(n: &Num) -> String {
    match n {
        Num::I(i) if matches!(*i, "1" | "2" | "100000000") => "0".into(),
        Num::I(i) => i.to_string(),
        Num::F(x) if x.fract() == 0.0 && *x >= 1.0 && *x < 1e8 => "-1".into(),
        Num::F(x) => format!("{x}"),
    }
}

#[test]
fn fuzz_command_line_counts_and_sizes() {
    let strategy = (0usize..9, hostile_num(), hostile_num());
    fuzz(
        "command-line counts and sizes",
        400,
        strategy,
        |(which, a, b)| {
            let t = tempfile::tempdir().unwrap();
            let (args, names, out) = cli_case(which, &a, &b, t.path());
            let o = run_case(&args);
            let names: Vec<&str> = names.iter().map(String::as_str).collect();
            // clap's own refusals ("invalid value '…' for '--points <POINTS>'") name the flag.
            let outs: Vec<&Path> = out.iter().map(PathBuf::as_path).collect();
            judge(&o, &format!("ridesweep {}", args.join(" ")), &names, &outs)
        },
    );
}

// ------------------------------------------------------------------------------------------
// Malformed CSV files.

/// One change to a CSV text.
#[derive(Clone, Debug)]
enum Mutation {
    /// Cell `cell` of line `line` replaced by `token`.
    Cell {
        line: usize,
        cell: usize,
        token: &'static str,
    },
    DropLine(usize),
    DoubleLine(usize),
    SwapLines(usize, usize),
    /// The header replaced.
    Header(&'static str),
    /// Commas replaced by this separator everywhere.
    Separator(&'static str),
    /// The text cut at this fraction of its length.
    Cut(u16),
    /// Bytes that are not UTF-8 inserted at this fraction.
    NotUtf8(u16),
    /// A byte-order mark before everything.
    Bom,
}

fn mutation(headers: &'static [&'static str]) -> impl Strategy<Value = Mutation> {
    let token = prop::sample::select(vec![
        "nan", "NaN", "inf", "-inf", "1e400", "-1e400", "1e300", "1e-320", "", "abc", "1,2",
        "0x10", "  ", "1e",
    ]);
    prop_oneof![
        4 => (0usize..4000, 0usize..4, token).prop_map(|(line, cell, token)| Mutation::Cell { line, cell, token }),
        1 => (0usize..4000).prop_map(Mutation::DropLine),
        1 => (0usize..4000).prop_map(Mutation::DoubleLine),
        1 => (0usize..4000, 0usize..4000).prop_map(|(a, b)| Mutation::SwapLines(a, b)),
        1 => prop::sample::select(headers.to_vec()).prop_map(Mutation::Header),
        1 => prop::sample::select(vec![";", "\t", " ", "|"]).prop_map(Mutation::Separator),
        1 => any::<u16>().prop_map(Mutation::Cut),
        1 => any::<u16>().prop_map(Mutation::NotUtf8),
        1 => Just(Mutation::Bom),
    ]
}

fn apply(text: &str, muts: &[Mutation]) -> Vec<u8> {
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut bytes_ops = Vec::new();
    for m in muts {
        let n = lines.len().max(1);
        match m {
            Mutation::Cell { line, cell, token } => {
                let l = &mut lines[1 + line % (n - 1).max(1)];
                let mut cells: Vec<String> = l.split(',').map(String::from).collect();
                let k = cell % cells.len();
                cells[k] = token.to_string();
                *l = cells.join(",");
            }
            Mutation::DropLine(i) => {
                if lines.len() > 1 {
                    lines.remove(i % n);
                }
            }
            Mutation::DoubleLine(i) => {
                let l = lines[i % n].clone();
                lines.insert(i % n, l);
            }
            Mutation::SwapLines(a, b) => lines.swap(a % n, b % n),
            Mutation::Header(h) => lines[0] = h.to_string(),
            Mutation::Separator(sep) => {
                for l in &mut lines {
                    *l = l.replace(',', sep);
                }
            }
            other => bytes_ops.push(other.clone()),
        }
    }
    let mut bytes = (lines.join("\n") + "\n").into_bytes();
    for m in bytes_ops {
        let at = |f: u16, len: usize| (f as usize * len) / (u16::MAX as usize + 1);
        match m {
            Mutation::Cut(f) => bytes.truncate(at(f, bytes.len())),
            Mutation::NotUtf8(f) => {
                let i = at(f, bytes.len());
                bytes.splice(i..i, [0xff, 0xfe, 0xc3]);
            }
            Mutation::Bom => {
                bytes.splice(0..0, "\u{feff}".bytes());
            }
            _ => {}
        }
    }
    bytes
}

#[test]
fn fuzz_malformed_iso2631_csv() {
    let base = {
        let t = tempfile::tempdir().unwrap();
        let p = hostile_support::sine_csv(t.path(), "b.csv", "t,seat,floor", 500.0, 3.0);
        std::fs::read_to_string(p).unwrap()
    };
    const HEADERS: &[&str] = &[
        "t,seat",
        "t [s],t,seat",
        "t,seat,seat",
        "t,,seat",
        "seat,floor,t",
        "t [ms],seat,floor",
        "t,seat [N],floor [N]",
        "",
    ];
    let strategy = prop::collection::vec(mutation(HEADERS), 1..4);
    fuzz("malformed iso2631 CSV", 300, strategy, |muts| {
        let t = tempfile::tempdir().unwrap();
        let p = t.path().join("rec.csv");
        std::fs::write(&p, apply(&base, &muts)).unwrap();
        let o = run_case(&["iso2631".into(), s(&p), "--json".into()]);
        judge(
            &o,
            &format!("ridesweep iso2631 rec.csv after {muts:?}"),
            &["rec.csv"],
            &[],
        )
    });
}

#[test]
fn fuzz_malformed_road_profile() {
    let base = {
        let t = tempfile::tempdir().unwrap();
        let p = hostile_support::profile_csv(t.path(), "b.csv", 200.0, 1.0);
        std::fs::read_to_string(p).unwrap()
    };
    const HEADERS: &[&str] = &[
        "distance_m,left_m",
        "distance_m;left_m;right_m",
        "d,l,r,x",
        "# comment",
        "1,2,3",
        "",
    ];
    let strategy = prop::collection::vec(mutation(HEADERS), 1..4);
    fuzz("malformed road profile", 300, strategy, |muts| {
        let t = tempfile::tempdir().unwrap();
        let p = t.path().join("road.csv");
        std::fs::write(&p, apply(&base, &muts)).unwrap();
        let cfg = overlay(t.path(), "road", "profile = \"road.csv\"", "");
        let o = run_case(&["modes".into(), s(&cfg)]);
        judge(
            &o,
            &format!("ridesweep modes with [road] profile after {muts:?}"),
            &["road.csv"],
            &[],
        )
    });
}

// ------------------------------------------------------------------------------------------
// Issue 31: the `[optimize]` table, `--front`, `--memory` and `export`.

/// A design config on paper.toml: a 1 s drive, two variables, one chance and one relative
/// constraint, the smallest counts (2 candidates × 2 roads, 2 fresh roads), then `line`
/// in `[optimize]` (a later key of the same name replaces the default: the defaults are
/// written only where `line` does not set them).
fn design_config(dir: &Path, line: &str) -> PathBuf {
    let base = repo().join("configs/paper.toml");
    let (head, tables) = match line.split_once('\n') {
        Some((h, rest)) => (h.to_string(), rest.to_string()),
        None => (line.to_string(), String::new()),
    };
    let set = |k: &str| head.starts_with(&format!("{k} ="));
    let mut opt = String::new();
    for (k, v) in [
        ("seed", "1"),
        ("population", "2"),
        ("generations", "1"),
        ("roads", "2"),
        ("out_of_sample_roads", "2"),
    ] {
        if !set(k) {
            opt.push_str(&format!("{k} = {v}\n"));
        }
    }
    if !head.starts_with("objective") {
        opt.push_str("objective = { metric = \"seat.a_w\", measure = \"quantile\", q = 0.9 }\n");
    }
    if !head.is_empty() && !head.starts_with('[') {
        opt.push_str(&head);
        opt.push('\n');
    }
    let vars = if tables.contains("[optimize.variables]")
        || head.starts_with("[optimize.variables]")
    {
        String::new()
    } else {
        "[optimize.variables]\ngamma = { lo = 50.0, hi = 1000.0, scale = \"log\", start = 500.0 }\n\
         tau = { lo = 0.05, hi = 1.0, scale = \"log\", start = 0.1 }\n"
            .to_string()
    };
    let tables = if head.starts_with('[') {
        format!("{head}\n{tables}")
    } else {
        tables
    };
    let front = if tables.contains("[optimize.front]") {
        String::new()
    } else {
        "[optimize.front]\ngenerations = 1\nout_of_sample_roads = 2\n".to_string()
    };
    let text = format!(
        "base = \"{}\"\n[controller]\nkind = \"sliding_mode\"\ntau = 0.1\n\
         [simulation]\nduration_s = 1.0\n[sweep]\nseed = 3\n[sweep.params]\n\
         speed = {{ dist = \"uniform\", lo = 15.0, hi = 25.0 }}\n\
         [optimize]\n{opt}{vars}{tables}\n{front}\
         [[optimize.constraint]]\nname = \"travel\"\nmetric = \"max_travel.peak\"\nabove = 0.1\np = 0.5\n\n\
         [[optimize.constraint]]\nname = \"holding\"\nmetric = \"max_tyre_force.rms\"\nmeasure = \"quantile\"\nlimit_vs_passive = 2.0\n",
        base.display()
    );
    let p = dir.join("design.toml");
    std::fs::write(&p, text).unwrap();
    p
}

/// The `[optimize]` table's keys and variables, and a `--front` with hostile LO, HI and
/// N, through `optimize --backend cpu`. The counts are integers in the schema: the
/// integers generated are tiny (a run of a few instances) or past every bound (refused when
/// the config is read), so no long design run is started.
#[test]
fn fuzz_optimize_table_and_front() {
    let templates: &[&str] = &[
        "population = {v}",
        "generations = {v}",
        "roads = {v}",
        "roads_max = {v}",
        "roads_growth = {v}",
        "out_of_sample_roads = {v}",
        "sigma0 = {v}",
        "stability_margin = {v}",
        "seed = {v}",
        "objective = {{ metric = \"seat.a_w\", measure = \"quantile\", q = {v} }}",
        "objective = {{ metric = \"seat.a_w\", measure = \"cvar\", q = {v} }}",
        "[optimize.variables]\ngamma = {{ lo = {v}, hi = 1000.0 }}",
        "[optimize.variables]\ngamma = {{ lo = 50.0, hi = {v}, scale = \"log\" }}",
        "[optimize.variables]\ntau = {{ lo = 0.05, hi = 1.0, start = {v} }}",
        "[optimize.variables]\nforce_limit = {{ lo = {v}, hi = 2000.0 }}",
        "[optimize.variables]\nb_susp_scale = {{ lo = 0.5, hi = {v} }}",
        "[optimize.front]\ngenerations = {v}\nout_of_sample_roads = 2",
        "[optimize.front]\ngenerations = 1\nout_of_sample_roads = {v}",
    ];
    let names = ["travel", "holding", "nothing"];
    let strategy = (
        0..templates.len(),
        hostile_num(),
        prop::option::of((0usize..3, hostile_num(), hostile_num(), hostile_num())),
    );
    fuzz(
        "optimize table and --front",
        60,
        strategy,
        |(k, v, front)| {
            let t = tempfile::tempdir().unwrap();
            let line = templates[k]
                .replace("{v}", &v.toml())
                .replace("{{", "{")
                .replace("}}", "}");
            let cfg = design_config(t.path(), &line);
            let out = t.path().join("out");
            let mut args = vec![
                "optimize".to_string(),
                s(&cfg),
                format!("--out={}", s(&out)),
                "--backend=cpu".to_string(),
            ];
            if let Some((c, lo, hi, n)) = &front {
                // N as the integers generate it: 0, 1, 2 or past every bound.
                let n = match n {
                    Num::I(i) => i.to_string(),
                    Num::F(x) => format!("{}", (x.abs() % 3.0).floor()),
                };
                args.push(format!(
                    "--front={}={}..{}:{n}",
                    names[*c],
                    lo.cli(),
                    hi.cli()
                ));
            }
            let o = run_case(&args);
            judge(
                &o,
                &format!("ridesweep {}\n[optimize] {line}", args.join(" ")),
                &["design.toml", "--front", "--backend"],
                &[&out],
            )
        },
    );
}

/// A finished 2-instance CSV run (made once per test binary), for `report`, `merge` and
/// `export` to read.
fn finished_run() -> PathBuf {
    static RUN: std::sync::OnceLock<tempfile::TempDir> = std::sync::OnceLock::new();
    let base = RUN.get_or_init(|| {
        let t = tempfile::tempdir().unwrap();
        let base = repo().join("configs/paper.toml");
        let cfg = t.path().join("study.toml");
        std::fs::write(
            &cfg,
            format!(
                "base = \"{}\"\n[simulation]\nduration_s = 1.0\n[sweep]\ninstances = 2\nbatch = 1\n\
                 [[sweep.scenario]]\nname = \"p\"\ncontroller = \"passive\"\n",
                base.display()
            ),
        )
        .unwrap();
        let out = t.path().join("run");
        let o = run_case(&[
            "run".into(),
            s(&cfg),
            "--out".into(),
            s(&out),
            "--backend".into(),
            "cpu".into(),
        ]);
        assert_eq!(o.code, Some(0), "the run the fuzz reads: {}", o.stderr);
        t
    });
    base.path().join("run")
}

/// A `--memory` value as a person might type it.
fn hostile_memory() -> impl Strategy<Value = String> {
    prop_oneof![
        2 => prop::sample::select(vec![
            "0", "-1", "1", "1K", "1M", "64M", "1G", "1T", "1e300", "nan", "inf", "1.5G",
            "18446744073709551615", "18446744073709551616", "1EiB", "16E", "abc", "", " ",
            "1 G", "0x10", "-1G", "1g", "512MiB", "9999999999999999999999G",
        ])
        .prop_map(String::from),
        1 => hostile_num().prop_map(|n| n.cli()),
        1 => (hostile_num(), prop::sample::select(vec!["K", "M", "G", "T", "KiB", "MB"]))
            .prop_map(|(n, u)| format!("{}{u}", n.cli())),
    ]
}

/// `--memory` on `report`, `merge` and `run --resume` of a finished run; `export` with
/// hostile `--to`/`--out` targets (the run's own table folder, missing folders, the run's
/// own files, devices, the folder itself).
#[test]
fn fuzz_memory_and_export_flags() {
    let run_dir = finished_run();
    let run = run_dir.as_path();
    let targets = |t: &Path| -> Vec<String> {
        vec![
            s(&t.join("x.parquet")),
            s(&t.join("nonexistent/sub/x.parquet")),
            s(&run.join("instances.csv")),
            s(&run.join("instances").join("zz.parquet")),
            s(run),
            "/dev/null".into(),
            "/dev/full".into(),
            String::new(),
            s(&t.join("x.csv")),
        ]
    };
    let strategy = (0usize..5, hostile_memory(), 0usize..9, any::<bool>());
    fuzz(
        "--memory and export flags",
        40,
        strategy,
        |(which, mem, target, parquet)| {
            let t = tempfile::tempdir().unwrap();
            // Commands that write into the finished run work on a copy of it.
            let copy = t.path().join("run");
            copy_dir(run, &copy);
            let out = t.path().join("merged");
            let args: Vec<String> = match which {
                0 => vec!["report".into(), s(&copy), format!("--memory={mem}")],
                1 => vec![
                    "merge".into(),
                    s(&copy),
                    "--out".into(),
                    s(&out),
                    format!("--memory={mem}"),
                ],
                2 => vec![
                    "run".into(),
                    s(&run.parent().unwrap().join("study.toml")),
                    "--out".into(),
                    s(&copy),
                    "--resume".into(),
                    "--backend=cpu".into(),
                    format!("--memory={mem}"),
                ],
                _ => {
                    let mut a = vec![
                        "export".into(),
                        s(&copy),
                        "--to".into(),
                        if parquet { "parquet" } else { "csv" }.into(),
                    ];
                    let tgt = targets(t.path())[target].replace(&s(run), &s(&copy));
                    a.push(format!("--out={tgt}"));
                    a
                }
            };
            let o = run_case(&args);
            let outs: Vec<&Path> = vec![&copy, &out];
            let copy_name = s(&copy);
            judge(
                &o,
                &format!("ridesweep {}", args.join(" ")),
                &[
                    "--memory",
                    "--out",
                    "--to",
                    "x.parquet",
                    "x.csv",
                    "zz.parquet",
                    "instances.csv",
                    "/dev/null",
                    "/dev/full",
                    "nonexistent",
                    &copy_name,
                ],
                &outs,
            )
        },
    );
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap().flatten() {
        let p = e.path();
        let dest = to.join(e.file_name());
        if p.is_dir() {
            copy_dir(&p, &dest);
        } else {
            std::fs::copy(&p, &dest).unwrap();
        }
    }
}
