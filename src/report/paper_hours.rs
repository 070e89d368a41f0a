//! The paper's exposure-hour statements beside two finished runs of the same study on two
//! parameter sets (issue 8: the printed occupant and the calibrated one), per segment.
//!
//! The other run is named in the config by `[sweep.report] compare_with` (a folder, relative
//! to the config file, e.g. `"../results/study_paper"`); its `summary.csv` gives the allowed
//! hours (`{segment}.fdp_hours`: median and 5 %/95 % across roads) of each of its scenarios,
//! its `run.json` which scenarios are passive. A missing or unreadable folder does not stop
//! the sweep: the section says what is missing and how to re-derive it (`--resume`).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use super::paper_statements::{paper_hours, range_text};
use crate::config::ControllerKind;
use crate::sweep::identity::read_identity;
use crate::sweep::output::Derived;
use crate::sweep::summary::segments;

/// (scenario, is passive) → segment → (p05, p50, p95) hours.
type Table = Vec<(String, bool, BTreeMap<String, [f64; 3]>)>;

fn hours(x: f64) -> String {
    // Allowances are clamped to the FDP table's longest duration, 24 h.
    if x >= 24.0 {
        "≥ 24".into()
    } else if x.is_nan() {
        "–".into()
    } else {
        format!("{x:.1}")
    }
}

fn cell(q: Option<&[f64; 3]>) -> String {
    match q {
        Some(q) => format!("{} [{}, {}]", hours(q[1]), hours(q[0]), hours(q[2])),
        None => "–".into(),
    }
}

/// Reads the allowed hours of every scenario of the finished run in `dir`.
fn read_other(dir: &Path) -> Result<Table, String> {
    let id = read_identity(dir)
        .map_err(|e| e.to_string())?
        .ok_or_else(|| {
            format!(
                "{}: no run.json (not a finished ridesweep run)",
                dir.display()
            )
        })?;
    let cfg = id.config().map_err(|e| e.to_string())?;
    let scenarios = cfg
        .sweep
        .as_ref()
        .map(|s| s.scenario.clone())
        .unwrap_or_default();
    let path = dir.join("summary.csv");
    let mut rd = csv::Reader::from_path(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    // Columns by their header names, so that a column added to summary.csv (the unit)
    // cannot shift what is read.
    let headers = rd
        .headers()
        .map_err(|e| format!("{}: {e}", path.display()))?
        .clone();
    let col = |h: &str| {
        headers
            .iter()
            .position(|x| x == h)
            .ok_or_else(|| format!("{}: no column `{h}`", path.display()))
    };
    let (c_scn, c_kind, c_name) = (col("scenario")?, col("kind")?, col("name")?);
    let quantiles = [col("p05")?, col("p50")?, col("p95")?];
    let mut table: Table = scenarios
        .iter()
        .map(|s| {
            let passive = s.controller.unwrap_or(cfg.controller.kind) == ControllerKind::Passive;
            (s.name.clone(), passive, BTreeMap::new())
        })
        .collect();
    for row in rd.records() {
        let row = row.map_err(|e| format!("{}: {e}", path.display()))?;
        let (scenario, kind, name) = (&row[c_scn], &row[c_kind], &row[c_name]);
        let Some(seg) = name.strip_suffix(".fdp_hours") else {
            continue;
        };
        if kind != "metric" {
            continue;
        }
        let num = |i: usize| row[i].parse::<f64>().unwrap_or(f64::NAN);
        if let Some(t) = table.iter_mut().find(|t| t.0 == scenario) {
            t.2.insert(seg.to_string(), quantiles.map(num));
        }
    }
    Ok(table)
}

/// This run's allowed hours per scenario.
fn this_run(d: &Derived) -> Table {
    d.plan
        .scenarios
        .iter()
        .map(|sc| {
            let m = d
                .summaries
                .iter()
                .filter(|s| s.scenario == sc.name && !s.paired)
                .filter_map(|s| {
                    let seg = s.name.strip_suffix(".fdp_hours")?;
                    let q = s.summary.as_ref()?;
                    Some((seg.to_string(), [q.p05, q.p50, q.p95]))
                })
                .collect();
            (sc.name.clone(), sc.kind == ControllerKind::Passive, m)
        })
        .collect()
}

/// Appends the comparison section for the run in `other` (the resolved `compare_with`),
/// whose columns are labelled with the folder's name.
pub fn hours_table(s: &mut String, d: &Derived, other: &Path) {
    let label = other
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| other.display().to_string());
    let _ = writeln!(
        s,
        "\n### The paper's hour statements on both parameter sets\n"
    );
    let theirs = match read_other(other) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("WARNING: compare_with: {e}");
            let _ = writeln!(
                s,
                "Not available: {e}. Run that study first, then re-derive this report with \
                 `ridesweep run <this config> --out <this folder> --resume`."
            );
            return;
        }
    };
    let ours = this_run(d);
    let _ = writeln!(
        s,
        "Allowed exposure by the FDP boundary (`{{segment}}.fdp_hours`), median [5 %, 95 %] \
         across roads, h: the paper's statements (section 5), the run `{label}` and this run. \
         Its passive statement is the one to read against passive scenarios, its controlled \
         one against sliding-mode scenarios.\n"
    );
    let mut head = String::from("| segment | paper, passive | paper, controlled |");
    let mut rule = String::from("|---|---|---|");
    for (name, _, _) in &theirs {
        let _ = write!(head, " {label}: {name} (h) |");
        rule.push_str("---|");
    }
    for (name, _, _) in &ours {
        let _ = write!(head, " this run: {name} (h) |");
        rule.push_str("---|");
    }
    let _ = writeln!(s, "{head}\n{rule}");
    for seg in segments() {
        let (passive, controlled) = paper_hours(seg);
        let mut row = format!(
            "| {seg} | {} | {} |",
            range_text(passive),
            range_text(controlled)
        );
        for t in theirs.iter().chain(&ours) {
            let _ = write!(row, " {} |", cell(t.2.get(seg)));
        }
        let _ = writeln!(s, "{row}");
    }
}
