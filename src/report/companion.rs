//! This run beside a companion: a finished run of the same sweep (the same plan, seed and
//! roads) under other settings, named by `[sweep.report] compare_with` — for example the
//! calibrated road-class study with unilateral tyres beside the same study with the
//! paper's linear tyres (issue 28). Per scenario and grid cell: the median seat a_w and
//! hours to the EU action value in both runs, the largest dynamic load coefficient and
//! airborne share in both, and the diverged instances of each.
//!
//! A companion that is missing, unreadable or of another plan does not stop the report:
//! the section says so and how to re-derive it. In a paper report (`paper = true`), where
//! `compare_with` names a run of another parameter set for the hour table (`paper_hours`),
//! the section is written only for a run of the same plan.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::grid_report::GridCells;
use crate::sim::metric_names;
use crate::sim::regime::VALIDITY_COLUMNS;
use crate::stats;
use crate::sweep::columns::{Layout, COMPANION_COLUMNS};
use crate::sweep::finished::FinishedRun;
use crate::sweep::number::fmt;
use crate::sweep::output::Derived;
use crate::sweep::summary::of_scenario;
use crate::sweep::table::Record;

macro_rules! w {
    ($s:expr, $($t:tt)*) => { writeln!($s, $($t)*).expect("write to String") };
}

/// Most config differences the section names one by one.
const DIFFERENCES_NAMED: usize = 6;

/// The companion's folder: resolved by `sweep::load` when the run started; a report
/// regenerated from the run folder alone (`ridesweep report DIR`) reads the resolved path
/// from run.json.
pub fn companion_dir(d: &Derived) -> Option<PathBuf> {
    (d.sw.report.compare_with_dir.clone())
        .or_else(|| d.sw.report.compare_with.as_ref().map(PathBuf::from))
}

/// `dir` with its `a/../` steps taken out, for people (`configs/../results/x` → `results/x`).
fn tidy(dir: &Path) -> PathBuf {
    use std::path::Component;
    let mut out = PathBuf::new();
    for c in dir.components() {
        match c {
            Component::ParentDir
                if matches!(out.components().next_back(), Some(Component::Normal(_))) =>
            {
                out.pop();
            }
            c => out.push(c),
        }
    }
    out
}

/// The companion's config and rows (the validity and companion columns it keeps).
fn load(dir: &Path) -> Result<(FinishedRun, Vec<Record>), String> {
    let run = FinishedRun::load(dir).map_err(|e| e.to_string())?;
    let names = metric_names();
    let want: Vec<usize> = VALIDITY_COLUMNS
        .iter()
        .chain(COMPANION_COLUMNS.iter())
        .filter_map(|m| names.iter().position(|n| n == m))
        .collect();
    let layout = run.table.layout().map_err(|e| e.to_string())?;
    let keep = Arc::new(layout.intersect(&Layout::of_indices(want)));
    let records = run.table.read(&keep).map_err(|e| e.to_string())?;
    Ok((run, records))
}

/// Why the companion's instances are not this run's (None: the same plan).
fn not_comparable(d: &Derived, other: &FinishedRun) -> Option<String> {
    let names = |p: &crate::sweep::plan::Plan| {
        p.scenarios
            .iter()
            .map(|s| s.name.clone())
            .collect::<Vec<_>>()
    };
    if other.plan.len() != d.plan.len() {
        return Some(format!(
            "it holds {} instances, this run {}",
            other.plan.len(),
            d.plan.len()
        ));
    }
    if names(&other.plan) != names(d.plan) {
        return Some(format!(
            "its scenarios are {:?}, this run's {:?}",
            names(&other.plan),
            names(d.plan)
        ));
    }
    if other.sw.seed != d.sw.seed
        || other.plan.grid != d.plan.grid
        || other.plan.dims != d.plan.dims
    {
        return Some(
            "its seed or swept parameters differ: its instances are other roads".to_string(),
        );
    }
    None
}

/// The values of the keys a config file leaves out of its serialised form when they hold
/// their defaults (`skip_serializing_if`), so that a difference names the default.
fn unserialised_defaults() -> serde_json::Value {
    serde_json::json!({
        "model": { "tyre_contact": crate::model::TyreContact::default() },
        "sweep": { "output": crate::config::sweep_schema::OutputConfig::default() },
    })
}

/// The config keys whose values differ (`sweep.report` left out), with both values.
fn differences(a: &crate::config::Config, b: &crate::config::Config) -> Vec<String> {
    fn walk(
        defaults: &serde_json::Value,
        path: &str,
        a: &serde_json::Value,
        b: &serde_json::Value,
        out: &mut Vec<String>,
    ) {
        use serde_json::Value::Object;
        // A key one config leaves out holds its default (`unserialised_defaults`).
        let default = defaults
            .pointer(&format!("/{}", path.replace('.', "/")))
            .cloned();
        let filled = |v: &serde_json::Value| match (v, &default) {
            (serde_json::Value::Null, Some(d)) => d.clone(),
            (v, _) => v.clone(),
        };
        let (a, b) = (&filled(a), &filled(b));
        if path == "sweep.report" || a == b {
            return;
        }
        // A table left out of one config (all its defaults) is compared key by key.
        let empty = serde_json::Map::new();
        let table = |v: &'_ serde_json::Value| match v {
            Object(x) => Some(x.clone()),
            serde_json::Value::Null => Some(empty.clone()),
            _ => None,
        };
        let tables = (a.is_object() || b.is_object())
            .then(|| table(a).zip(table(b)))
            .flatten();
        if let Some((x, y)) = tables {
            let keys: std::collections::BTreeSet<&String> = x.keys().chain(y.keys()).collect();
            let null = serde_json::Value::Null;
            for k in keys {
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                walk(
                    defaults,
                    &p,
                    x.get(k).unwrap_or(&null),
                    y.get(k).unwrap_or(&null),
                    out,
                );
            }
        } else {
            let show = |v: &serde_json::Value| match v {
                serde_json::Value::Null => "the default".to_string(),
                serde_json::Value::String(s) => s.clone(),
                v => v.to_string(),
            };
            out.push(format!("`{path}` ({} here, {} there)", show(a), show(b)));
        }
    }
    let (Ok(a), Ok(b)) = (serde_json::to_value(a), serde_json::to_value(b)) else {
        return vec!["(the configs could not be compared)".into()];
    };
    let mut out = Vec::new();
    walk(&unserialised_defaults(), "", &a, &b, &mut out);
    out
}

/// One group's figures: median seat a_w and hours (NaN where the column is not kept or no
/// instance finished), largest DLC and airborne share, and the diverged count.
fn figures(records: &[&Record], cols: &[Option<usize>; 4]) -> ([f64; 4], usize) {
    let ok: Vec<&crate::sweep::table::Metrics> =
        records.iter().filter_map(|r| r.metrics.as_ref()).collect();
    let values = |k: Option<usize>| -> Vec<f64> {
        k.map(|k| ok.iter().map(|m| m[k]).filter(|x| !x.is_nan()).collect())
            .unwrap_or_default()
    };
    let median = |k| {
        let mut v = values(k);
        v.sort_by(f64::total_cmp);
        stats::quantile_sorted(&v, 0.5).unwrap_or(f64::NAN)
    };
    let largest = |k| values(k).into_iter().fold(f64::NAN, f64::max);
    (
        [
            median(cols[0]),
            median(cols[1]),
            largest(cols[2]),
            largest(cols[3]),
        ],
        records.len() - ok.len(),
    )
}

/// A row's cells: both runs' figures side by side.
fn row_cells(here: &([f64; 4], usize), there: &([f64; 4], usize)) -> String {
    let (h, t) = (&here.0, &there.0);
    let change = 100.0 * (h[0] / t[0] - 1.0);
    let change = if change.is_finite() {
        format!("{change:+.1}")
    } else {
        "–".into()
    };
    format!(
        "{} | {} | {change} | {} | {} | {} | {} | {} | {} | {} / {}",
        fmt(h[0]),
        fmt(t[0]),
        fmt(h[1]),
        fmt(t[1]),
        fmt(h[2]),
        fmt(t[2]),
        fmt(100.0 * h[3]),
        fmt(100.0 * t[3]),
        here.1,
        there.1
    )
}

/// Appends the section for the companion in `dir`.
pub fn companion_section(s: &mut String, d: &Derived, dir: &Path) {
    let start = s.len();
    w!(s, "\n## Against `{}`\n", tidy(dir).display());
    let (other, theirs) = match load(dir) {
        Ok(x) => x,
        Err(_) if d.sw.report.paper => {
            // The paper's hour table says what is missing (`paper_hours`).
            s.truncate(start);
            return;
        }
        Err(e) => {
            eprintln!("WARNING: compare_with: {e}");
            w!(s, "Not available: {e}. Run that sweep first, then re-derive this report with `ridesweep report <this folder>`.");
            return;
        }
    };
    if let Some(why) = not_comparable(d, &other) {
        if d.sw.report.paper {
            // `compare_with` of a paper report names a run of another parameter set for the
            // hour table (`paper_hours`), not necessarily the same sweep.
            s.truncate(start);
            return;
        }
        w!(
            s,
            "Not compared: that run is not this sweep under other settings ({why})."
        );
        return;
    }
    let diff = differences(d.cfg, &other.cfg);
    let named: Vec<&str> = diff
        .iter()
        .take(DIFFERENCES_NAMED)
        .map(String::as_str)
        .collect();
    let more = diff.len().saturating_sub(DIFFERENCES_NAMED);
    w!(s, "The same instances on the same roads (that run: {} instances, commit {}), under other settings: {}{}.\n",
        other.plan.len(), other.manifest.git_commit.chars().take(7).collect::<String>(),
        if named.is_empty() { "none".to_string() } else { named.join(", ") },
        if more > 0 { format!(", and {more} more") } else { String::new() });
    w!(s, "Medians across a group's roads (seat a_w, hours to the EU exposure action value); DLC and airborne share: the largest among them. Change: this run's median seat a_w against that run's. Diverged instances are left out and counted.\n");
    comparison_table(s, d, &theirs);
}

/// The table: per scenario and grid cell (or per scenario), both runs' figures.
fn comparison_table(s: &mut String, d: &Derived, theirs: &[Record]) {
    let names = metric_names();
    let pos = |m: &str| names.iter().position(|n| n == m);
    let cols = [
        pos("seat.a_w"),
        pos("seat.hours_to_eav"),
        pos("regime.dlc_max"),
        pos("regime.airborne_share_max"),
    ];
    let grid = GridCells::of(d);
    let lead = grid.as_ref().map_or("scenario".to_string(), |g| {
        format!("scenario | {}", g.header_cells())
    });
    let leading = grid
        .as_ref()
        .map_or(1, |g| if g.yname.is_empty() { 2 } else { 3 });
    w!(s, "| {lead} | seat a_w here (m/s²) | there (m/s²) | change (%) | hours to EAV here (h) | there (h) | largest DLC here (-) | there (-) | largest airborne share here (%) | there (%) | diverged here / there |\n|{}", "---|".repeat(leading + 10));
    for sc in &d.plan.scenarios {
        match &grid {
            Some(g) => {
                let (mine, other) = (g.split(&d.records, &sc.name), g.split(theirs, &sc.name));
                for cell in 0..g.cells {
                    let (h, t) = (figures(&mine[cell], &cols), figures(&other[cell], &cols));
                    w!(
                        s,
                        "| {} | {} | {} |",
                        sc.name,
                        g.label_cells(cell),
                        row_cells(&h, &t)
                    );
                }
            }
            None => {
                let (h, t) = (
                    figures(&of_scenario(&d.records, &sc.name), &cols),
                    figures(&of_scenario(theirs, &sc.name), &cols),
                );
                w!(s, "| {} | {} |", sc.name, row_cells(&h, &t));
            }
        }
    }
}
