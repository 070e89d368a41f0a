//! The instance table (`instances.csv`): its columns, how a row is written, and how it is
//! read back for statistics, resume and merge.
//!
//! Numbers are written in Rust's shortest round-trip scientific form (`{:e}`, e.g.
//! `3.1415e0`): deterministic, and parsed back to the identical f64, so that statistics
//! computed from the file equal those computed in memory and a merge reproduces the
//! unsharded file byte for byte. Rows never contain a newline (messages are flattened), so
//! a row is a line and its first field is its index.

use std::fmt::Write as _;
use std::sync::Arc;

use crate::error::{Error, Result};
use crate::sim::{metric_names_cached, InstanceOutcome};
use crate::sweep::config::SweepConfig;
use crate::sweep::planning::columns::Layout;
use crate::sweep::planning::plan::Plan;

/// Columns before the metrics.
pub const LEAD_COLUMNS: [&str; 26] = [
    "index",
    "point",
    "scenario",
    "controller",
    "road_index",
    "road_seed",
    "c",
    "class",
    "speed",
    "gamma[0]",
    "gamma[1]",
    "gamma[2]",
    "alpha[0]",
    "alpha[1]",
    "alpha[2]",
    "tau",
    "force_limit",
    "k_susp_scale",
    "b_susp_scale",
    "k_seat_scale",
    "b_seat_scale",
    "status",
    "steps",
    "diverged_step",
    "diverged_time_s",
    "diverged_message",
];

/// Index of the first parameter column (`c`) in [`LEAD_COLUMNS`].
pub const PARAM_START: usize = 6;
/// Index of `gamma[0]`, the first of the 8 controller columns (γ ×3, α ×3, τ, force limit).
pub const CONTROL_START: usize = PARAM_START + 3;
/// Index of `k_susp_scale`, the first of the 4 passive factor columns.
pub const PASSIVE_START: usize = CONTROL_START + 8;
/// Index of `status`; `steps`, `diverged_step`, `diverged_time_s` and `diverged_message`
/// follow it.
pub const STATUS: usize = PASSIVE_START + 4;

// The offsets above name the columns they say they do.
const _: () = {
    const fn eq(a: &str, b: &str) -> bool {
        let (a, b) = (a.as_bytes(), b.as_bytes());
        if a.len() != b.len() {
            return false;
        }
        let mut i = 0;
        while i < a.len() {
            if a[i] != b[i] {
                return false;
            }
            i += 1;
        }
        true
    }
    assert!(eq(LEAD_COLUMNS[PARAM_START], "c"));
    assert!(eq(LEAD_COLUMNS[CONTROL_START], "gamma[0]"));
    assert!(eq(LEAD_COLUMNS[PASSIVE_START], "k_susp_scale"));
    assert!(eq(LEAD_COLUMNS[STATUS], "status"));
    assert!(STATUS + 5 == LEAD_COLUMNS.len());
};

/// The header line (no newline) of a table with every metric column.
pub fn header() -> String {
    header_of(&Layout::all())
}

/// The header line (no newline) of a table keeping the metric columns of `layout`.
pub fn header_of(layout: &Layout) -> String {
    let names = metric_names_cached();
    let mut cols: Vec<&str> = LEAD_COLUMNS.to_vec();
    cols.extend(layout.kept().iter().map(|&k| names[k].as_str()));
    cols.join(",")
}

/// The layout of a table whose header line is `head`; `Err` says why it is not one of
/// this version's tables.
pub fn layout_of_header(head: &str) -> std::result::Result<Layout, String> {
    let f: Vec<&str> = head.split(',').collect();
    if f.len() < LEAD_COLUMNS.len() || f[..LEAD_COLUMNS.len()] != LEAD_COLUMNS {
        return Err(
            "header differs from this version's columns (a table from another version?)".into(),
        );
    }
    Layout::of_names(&f[LEAD_COLUMNS.len()..])
        .map_err(|e| format!("header differs from this version's columns: {e}"))
}

/// One instance's metric values as read from a table: the columns of a layout (those the
/// table keeps, or the reader's projection of them), indexed by their position in
/// `metric_names()` order; a column not held reads as NaN.
#[derive(Clone, Debug, PartialEq)]
pub struct Metrics {
    vals: Vec<f64>,
    layout: Arc<Layout>,
}

static NOT_HELD: f64 = f64::NAN;

impl Metrics {
    /// The values `vals` of the columns of `layout`, in its order.
    pub fn new(vals: Vec<f64>, layout: Arc<Layout>) -> Self {
        debug_assert_eq!(vals.len(), layout.kept().len());
        Metrics { vals, layout }
    }

    /// Whether metric `k` is held.
    pub fn holds(&self, k: usize) -> bool {
        self.layout.position(k).is_some()
    }
}

impl std::ops::Index<usize> for Metrics {
    type Output = f64;
    fn index(&self, k: usize) -> &f64 {
        match self.layout.position(k) {
            Some(j) => &self.vals[j],
            None => &NOT_HELD,
        }
    }
}

/// A number in the table's format.
pub fn num(x: f64) -> String {
    format!("{x:e}")
}

/// A text field: commas, quotes and newlines would break the one-line-per-row rule, so
/// they are replaced (the message is for people; its exact punctuation is not data).
pub fn text(s: &str) -> String {
    s.chars()
        .map(|c| match c {
            ',' => ';',
            '"' => '\'',
            '\n' | '\r' => ' ',
            c => c,
        })
        .collect()
}

/// The row (no newline) of outcome `o` of instance `i`, every metric column.
pub fn row(plan: &Plan, sw: &SweepConfig, i: u64, o: &InstanceOutcome) -> Result<String> {
    row_of(plan, sw, i, o, &Layout::all())
}

/// The row (no newline) of outcome `o` of instance `i`, the metric columns of `layout`.
pub fn row_of(
    plan: &Plan,
    sw: &SweepConfig,
    i: u64,
    o: &InstanceOutcome,
    layout: &Layout,
) -> Result<String> {
    let (p, s) = plan.split(i);
    let pt = plan.point(p)?;
    let sc = &plan.scenarios[s];
    let ctl = plan.control_of(sw, &pt.values, s);
    let mut r = String::with_capacity(4096);
    let kind = if ctl.active {
        "sliding_mode"
    } else {
        "passive"
    };
    write!(
        r,
        "{i},{p},{},{kind},{},{},{},{},{}",
        sc.name,
        pt.road_index,
        pt.road_seed,
        num(pt.values.c),
        pt.values.class,
        num(pt.values.speed)
    )
    .expect("write to String");
    for x in ctl.gamma.iter().chain(&ctl.alpha) {
        r.push(',');
        r.push_str(&num(*x));
    }
    write!(r, ",{},{}", num(ctl.tau), num(ctl.force_limit)).expect("write to String");
    for x in pt.values.passive.values() {
        r.push(',');
        r.push_str(&num(x));
    }
    match &o.metrics {
        Ok(m) => {
            write!(r, ",ok,{},,,", o.steps_taken).expect("write to String");
            for &k in layout.kept() {
                r.push(',');
                r.push_str(&num(m[k]));
            }
        }
        Err(d) => {
            write!(
                r,
                ",diverged,{},{},{},{}",
                o.steps_taken,
                d.step,
                num(d.time_s),
                text(&d.message)
            )
            .expect("write to String");
            for _ in layout.kept() {
                r.push(',');
            }
        }
    }
    Ok(r)
}

/// One instance as read back from the table.
#[derive(Clone, Debug, PartialEq)]
pub struct Record {
    /// Instance index.
    pub index: u64,
    /// Point index.
    pub point: usize,
    /// Scenario name.
    pub scenario: String,
    /// Road index.
    pub road_index: u64,
    /// Parameter columns `c` … `force_limit` (class as its letter in `class`).
    pub c: f64,
    /// Class letter.
    pub class: String,
    /// Speed, m/s.
    pub speed: f64,
    /// γ, α, τ, force limit in column order.
    pub control: [f64; 8],
    /// The passive factors `k_susp_scale` … `b_seat_scale` in column order.
    pub passive: [f64; 4],
    /// Metrics, or `None` for a diverged instance.
    pub metrics: Option<Metrics>,
    /// For a diverged instance: (step, time s, message).
    pub divergence: Option<(u64, f64, String)>,
    /// The row's lead fields (index … diverged_message) as written, for `diverged.csv`
    /// (the metric fields are not kept: a record holds only what its reader asked for).
    pub line: String,
}

impl Record {
    /// The value of a swept parameter by its name (as in `[sweep.params]`).
    pub fn param(&self, name: &str) -> f64 {
        match name {
            "c" => self.c,
            "speed" => self.speed,
            "gamma" | "gamma[0]" => self.control[0],
            "gamma[1]" => self.control[1],
            "gamma[2]" => self.control[2],
            "alpha" | "alpha[0]" => self.control[3],
            "alpha[1]" => self.control[4],
            "alpha[2]" => self.control[5],
            "tau" => self.control[6],
            "force_limit" => self.control[7],
            scale => crate::model::PassiveScales::NAMES
                .iter()
                .position(|n| *n == scale)
                .map_or(f64::NAN, |k| self.passive[k]),
        }
    }
}

fn bad(file: &std::path::Path, line: usize, msg: impl Into<String>) -> Error {
    Error::Input {
        file: file.to_path_buf(),
        line: Some(line),
        message: msg.into(),
    }
}

/// Parses one line (1-based line number `ln` of `file`, for errors) of a table with every
/// metric column.
pub fn parse_row(file: &std::path::Path, ln: usize, line: &str) -> Result<Record> {
    let all = Layout::all();
    parse_row_of(file, ln, line, &all, &all)
}

/// Parses one line of a table whose metric columns are those of `table`, keeping the
/// metric columns of `keep` (a subset of `table`'s; the others are not parsed).
pub fn parse_row_of(
    file: &std::path::Path,
    ln: usize,
    line: &str,
    table: &Layout,
    keep: &Arc<Layout>,
) -> Result<Record> {
    let f: Vec<&str> = line.split(',').collect();
    let n_fields = LEAD_COLUMNS.len() + table.kept().len();
    if f.len() != n_fields {
        return Err(bad(
            file,
            ln,
            format!(
                "{} fields, expected {n_fields} (truncated or from another version?)",
                f.len()
            ),
        ));
    }
    let float = |k: usize| -> Result<f64> {
        f[k].parse::<f64>().map_err(|_| {
            bad(
                file,
                ln,
                format!(
                    "column `{}`: `{}` is not a number",
                    LEAD_COLUMNS.get(k).copied().unwrap_or("metric"),
                    f[k]
                ),
            )
        })
    };
    let int = |k: usize| -> Result<u64> {
        f[k].parse::<u64>().map_err(|_| {
            bad(
                file,
                ln,
                format!("column `{}`: `{}` is not an integer", LEAD_COLUMNS[k], f[k]),
            )
        })
    };
    let mut control = [0.0; 8];
    for (j, c) in control.iter_mut().enumerate() {
        *c = float(CONTROL_START + j)?;
    }
    let mut passive = [0.0; 4];
    for (j, c) in passive.iter_mut().enumerate() {
        *c = float(PASSIVE_START + j)?;
    }
    let status = STATUS;
    let (metrics, divergence) = match f[status] {
        "ok" => {
            let vals = keep
                .kept()
                .iter()
                .map(|&k| {
                    let j = table
                        .position(k)
                        .expect("a projection of the table's columns");
                    float(LEAD_COLUMNS.len() + j)
                })
                .collect::<Result<Vec<_>>>()?;
            (Some(Metrics::new(vals, keep.clone())), None)
        }
        "diverged" => (
            None,
            Some((
                int(status + 2)?,
                float(status + 3)?,
                f[status + 4].to_string(),
            )),
        ),
        other => {
            return Err(bad(
                file,
                ln,
                format!("status `{other}` is neither ok nor diverged"),
            ))
        }
    };
    Ok(Record {
        index: int(0)?,
        point: int(1)? as usize,
        scenario: f[2].to_string(),
        road_index: int(4)?,
        c: float(PARAM_START)?,
        class: f[PARAM_START + 1].to_string(),
        speed: float(PARAM_START + 2)?,
        control,
        passive,
        line: if metrics.is_none() {
            f[..LEAD_COLUMNS.len()].join(",")
        } else {
            String::new()
        },
        metrics,
        divergence,
    })
}

/// Reads a whole table (every column it has), checking its header.
pub fn read_table(file: &std::path::Path) -> Result<Vec<Record>> {
    let text = std::fs::read_to_string(file).map_err(|e| Error::io(file, e))?;
    let mut lines = text.lines();
    let head = lines.next().unwrap_or("");
    let table = Arc::new(layout_of_header(head).map_err(|m| bad(file, 1, m))?);
    lines
        .enumerate()
        .map(|(k, l)| parse_row_of(file, k + 2, l, &table, &table))
        .collect()
}
