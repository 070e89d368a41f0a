//! Issue 10 item 17, "units everywhere a number is shown": every Markdown table of a
//! generated report (summary, exceedance, sensitivity, grid, IRI, the paper's comparison
//! and hours tables, diverged instances) is parsed, and every column of numbers must say
//! its unit: in its header as `name (unit)` (`(-)` for a dimensionless quantity, the
//! convention of summary.csv's unit column), through a `unit` column, or in each cell
//! (`≤ 4 h`). Counts of things (`n`, `instances`, …) are labelled by their noun. A
//! two-way grid, whose column headers are the levels themselves, names its cells'
//! quantity and unit in the corner cell (`median seat.a_w (m/s²): road \ speed (m/s)`).
//! Thresholds inside event names carry their unit (`P(seat.a_w > 0.315 m/s²)`).

use std::path::Path;

use crate::common::sweep_fake::*;
use ridesweep::sweep::{self, RunOptions, Shard};

/// A class × speed grid on two scenarios with every report section this test checks:
/// exceedances of every kind, sensitivity, the paper's comparison and divergences.
const GRID: &str = r#"
[sweep]
instances = 20
seed = 11
sampling = "grid"
batch = 64
[sweep.params]
c = { classes = ["A", "C"] }
speed = { dist = "uniform", lo = 10.0, hi = 30.0, levels = 2 }
[[sweep.scenario]]
name = "passive"
controller = "passive"
[[sweep.scenario]]
name = "smc"
controller = "sliding_mode"
tau = 0.05
[sweep.exceedance]
comfort_a_w = 0.315
health_zone = true
fdp_hours = [8.0]
actuator_force = 3000.0
travel = 0.1
[sweep.sensitivity]
outputs = ["seat.a_w"]
[sweep.report]
metrics = ["seat.a_w", "seat.vdv", "road.iri_left", "seat.comfort_index", "pelvis.fdp_hours", "pelvis.fdp_ratio_24h"]
paper = true
"#;

/// A one-parameter grid (a 1-D grid table) on one scenario, compared with the first run's
/// allowed hours (the paper hours table).
const LINE: &str = r#"
[sweep]
instances = 6
seed = 12
sampling = "grid"
batch = 64
[sweep.params]
speed = { dist = "uniform", lo = 10.0, hi = 30.0, levels = 3 }
[[sweep.scenario]]
name = "smc"
controller = "sliding_mode"
[sweep.report]
metrics = ["seat.a_w", "head.fdp_hours"]
paper = true
compare_with = "grid_out"
"#;

fn run(dir: &Path, name: &str, text: &str, out: &str, fake: &Fake) -> String {
    let cfg = write_config(dir, name, text);
    let out = dir.join(out);
    let (c, sw) = sweep::load(&cfg, None).unwrap();
    let opts = RunOptions {
        out: out.clone(),
        shard: Shard::WHOLE,
        resume: false,
        progress: false,
        memory: None,
    };
    sweep::run_sweep(&c, &sw, fake, &opts).unwrap();
    ridesweep::report::write_report(&out).unwrap();
    read(&out.join("report.md"))
}

/// Headers that count things: a count has no unit, its noun says what is counted.
const COUNTS: &[&str] = &[
    "n",
    "excl.",
    "instances",
    "settings",
    "diverged",
    "index",
    "road seed",
    "unstable (max Re λ > 0)",
    "master seed",
    "sample points",
    "in this folder",
];

fn cells(line: &str) -> Vec<String> {
    let t = line.trim();
    let t = t.strip_prefix('|').unwrap_or(t);
    let t = t.strip_suffix('|').unwrap_or(t);
    t.split(" | ").map(|c| c.trim().to_string()).collect()
}

/// The number a cell starts with (after a bound sign or an array's bracket), and what
/// follows it.
fn leading_number(cell: &str) -> Option<(f64, &str)> {
    let t = cell
        .trim_start_matches(['≥', '≤', '>', '<', '[', ' '])
        .trim_start();
    let end = t
        .find(|c: char| !(c.is_ascii_digit() || "+-.e".contains(c)))
        .unwrap_or(t.len());
    let v = t[..end].parse::<f64>().ok()?;
    Some((v, &t[end..]))
}

/// A number followed by a unit word (`4 h`, `5 s at …`), not by a bracket or nothing.
fn cell_has_unit(cell: &str) -> bool {
    match leading_number(cell) {
        Some((_, rest)) => {
            let rest = rest.trim_start_matches(['–', ' ']);
            let rest = leading_number(rest).map_or(rest, |(_, r)| r).trim_start();
            rest.chars()
                .next()
                .is_some_and(|c| !(c.is_ascii_digit() || "([,|".contains(c)))
        }
        None => true,
    }
}

/// `name (unit)`, optionally followed by an interval level (`S (-) [95 %]`).
fn header_has_unit(h: &str) -> bool {
    let h = match h.rfind(" [") {
        Some(i) if h.ends_with(']') => &h[..i],
        _ => h,
    };
    h.ends_with(')') && h.rfind(" (").is_some_and(|i| h.len() - i > 3)
}

/// Every offence against the rule in `report`, one line each.
fn offences(report: &str) -> Vec<String> {
    let mut bad = Vec::new();
    let lines: Vec<&str> = report.lines().collect();
    let mut i = 0;
    while i < lines.len() {
        if !lines[i].starts_with('|') {
            i += 1;
            continue;
        }
        let start = i;
        while i < lines.len() && lines[i].starts_with('|') {
            i += 1;
        }
        let table = &lines[start..i];
        let head = cells(table[0]);
        let body: Vec<Vec<String>> = table[2..].iter().map(|l| cells(l)).collect();
        let has_unit_column = head.iter().any(|h| h == "unit");
        let key_value = head.iter().all(|h| h.is_empty());
        for (k, h) in head.iter().enumerate() {
            let numeric: Vec<(&str, &str)> = body
                .iter()
                .filter_map(|r| r.get(k).map(|c| (r[0].as_str(), c.as_str())))
                .filter(|(_, c)| leading_number(c).is_some())
                .collect();
            let level = leading_number(h).is_some_and(|(_, rest)| rest.is_empty());
            if numeric.is_empty() && !level {
                continue;
            }
            if key_value {
                // `| key | value |`: each value names its unit, or the key is a count.
                for (key, c) in &numeric {
                    if k > 0 && !COUNTS.contains(key) && !cell_has_unit(c) {
                        bad.push(format!("`{key}` = `{c}`: no unit ({})", table[0]));
                    }
                }
                continue;
            }
            if level {
                // A grid: the header is a level; the corner names the cells' unit.
                let corner = &head[0];
                let ok = corner
                    .split_once(':')
                    .is_some_and(|(q, _)| header_has_unit(q));
                if !ok {
                    bad.push(format!("grid corner `{corner}` names no unit of its cells"));
                }
                break;
            }
            let ok = header_has_unit(h)
                || COUNTS.contains(&h.as_str())
                || has_unit_column
                || numeric.iter().all(|(_, c)| cell_has_unit(c));
            if !ok {
                bad.push(format!(
                    "column `{h}` (e.g. `{}`) has no unit: {}",
                    numeric[0].1, table[0]
                ));
            }
        }
    }
    // Thresholds in event names: `> 0.315)` is a number without its unit.
    for line in &lines {
        for op in ["> ", "< ", "≥ ", "≤ "] {
            for (at, _) in line.match_indices(op) {
                let rest = &line[at + op.len()..];
                if let Some((v, after)) = leading_number(rest) {
                    if after.starts_with(')') && v != 0.0 {
                        bad.push(format!("threshold without unit: {line}"));
                    }
                }
            }
        }
    }
    bad.sort();
    bad.dedup();
    bad
}

#[test]
fn every_number_in_the_report_tables_carries_its_unit() {
    let t = tempfile::tempdir().unwrap();
    let fake = Fake {
        diverge_every: Some(4),
        ..Fake::new()
    };
    let grid = run(t.path(), "grid.toml", GRID, "grid_out", &fake);
    let line = run(t.path(), "line.toml", LINE, "line_out", &Fake::new());
    // The sections under test are there (so that a passing check is not an empty one).
    for (report, section) in [
        (&grid, "## Exceedance probabilities"),
        (&grid, "## Sensitivity"),
        (&grid, "## Grid:"),
        (&grid, "## Road roughness (IRI)"),
        (&grid, "### Allowed exposure per segment"),
        (&grid, "## Diverged instances\n\nExcluded"),
        (
            &line,
            "### The paper's hour statements on both parameter sets",
        ),
        (&line, "## Grid:"),
    ] {
        assert!(report.contains(section), "no `{section}` in\n{report}");
    }
    assert!(
        !line.contains("Not available"),
        "compare_with not read:\n{line}"
    );
    let mut bad = offences(&grid);
    bad.extend(offences(&line));
    assert!(bad.is_empty(), "numbers without units:\n{}", bad.join("\n"));
    // Spot checks of the wording the rule accepts.
    assert!(grid.contains("| P(seat.a_w > 0.315 m/s²) |"), "{grid}");
    assert!(grid.contains("median seat.a_w (m/s²): road"), "{grid}");
    // A median allowance beyond the FDP table (the fake's 2/a_w² h) is "> 24", not 67.66.
    let fdp = grid
        .split("**passive — median pelvis.fdp_hours (h)**")
        .nth(1)
        .expect("fdp grid table");
    let fdp = &fdp[..fdp.find("![").unwrap()];
    assert!(fdp.contains("| > 24 |"), "{fdp}");
    // A category's median is a category, named: `1 (a little uncomfortable)`, never 0.5.
    let cat = grid
        .split("**passive — median seat.comfort_index (category)**")
        .nth(1)
        .expect("comfort grid table");
    let cat = &cat[..cat.find("![").unwrap()];
    let body: Vec<&str> = cat
        .lines()
        .filter(|l| l.starts_with("| "))
        .skip(1)
        .collect();
    assert!(!body.is_empty(), "{cat}");
    for row in body {
        for c in cells(row).iter().skip(1) {
            let (n, label) = c
                .split_once(" (")
                .unwrap_or_else(|| panic!("`{c}` in {cat}"));
            assert!(
                n.parse::<usize>().is_ok() && label.ends_with(')'),
                "`{c}` in {cat}"
            );
        }
    }
}

/// The checker itself: it catches what the report used to print.
#[test]
fn the_unit_checker_catches_bare_numbers() {
    let old_grid = "| road (C in m³, or ISO 8608 class) \\ speed (m/s) | 10.00 | 15.00 |\n|---|---|---|\n| A | 0.04598 | 0.05626 |\n";
    assert_eq!(offences(old_grid).len(), 1, "{:?}", offences(old_grid));
    let old_iri =
        "| road | C (m³) | n | IRI left median |\n|---|---|---|---|\n| A | 1e-6 | 100 | 1.969 |\n";
    assert_eq!(offences(old_iri).len(), 1);
    let old_event =
        "| event | passive |\n|---|---|\n| P(seat.a_w > 0.315) | 0.4 [0.3, 0.5] (2/5) |\n";
    assert_eq!(offences(old_event).len(), 2, "{:?}", offences(old_event));
    let fine = "| segment | paper (passive) | sweep, passive (h) | n |\n|---|---|---|---|\n| pelvis | ≤ 4 h | 3.1 [2, ≥ 24] | 10 |\n";
    assert!(offences(fine).is_empty(), "{:?}", offences(fine));
}

/// The column headers of `modes` and `biodynamics` (split on runs of spaces): every
/// numeric column says its unit, `(-)` for a ratio; only the labels' columns do not.
#[test]
fn command_tables_name_their_units() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let cfg = repo.join("configs/paper.toml");
    let out = tempfile::tempdir().unwrap();
    let mut headers = Vec::new();
    for args in [
        vec!["modes".to_string(), cfg.display().to_string()],
        vec![
            "biodynamics".to_string(),
            cfg.display().to_string(),
            "--out".to_string(),
            out.path().join("b").display().to_string(),
        ],
    ] {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_ridesweep"))
            .args(&args)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let text = String::from_utf8_lossy(&o.stdout).into_owned();
        for l in text.lines() {
            let t = l.trim_start();
            if t.starts_with("# ") || t.starts_with("Re λ") || t.starts_with("link ") {
                headers.push(l.to_string());
            }
        }
    }
    assert!(headers.len() >= 4, "headers not found: {headers:?}");
    for h in &headers {
        for col in h.split("  ").map(str::trim).filter(|c| !c.is_empty()) {
            if ["#", "dominant", "link"].contains(&col) {
                continue;
            }
            assert!(header_has_unit(col), "`{col}` names no unit in\n{h}");
        }
    }
}
