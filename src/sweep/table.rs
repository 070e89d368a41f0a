//! The instance table (`instances.csv`): its columns, how a row is written, and how it is
//! read back for statistics, resume and merge.
//!
//! Numbers are written in Rust's shortest round-trip scientific form (`{:e}`, e.g.
//! `3.1415e0`): deterministic, and parsed back to the identical f64, so that statistics
//! computed from the file equal those computed in memory and a merge reproduces the
//! unsharded file byte for byte. Rows never contain a newline (messages are flattened), so
//! a row is a line and its first field is its index.

use std::fmt::Write as _;

use super::config::SweepConfig;
use super::plan::Plan;
use crate::error::{Error, Result};
use crate::sim::{metric_names, InstanceOutcome};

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
const PARAM_START: usize = 6;

/// The header line (no newline).
pub fn header() -> String {
    let mut cols: Vec<String> = LEAD_COLUMNS.iter().map(|s| s.to_string()).collect();
    cols.extend(metric_names());
    cols.join(",")
}

/// A number in the table's format.
pub fn num(x: f64) -> String {
    format!("{x:e}")
}

/// A text field: commas, quotes and newlines would break the one-line-per-row rule, so
/// they are replaced (the message is for people; its exact punctuation is not data).
fn text(s: &str) -> String {
    s.chars()
        .map(|c| match c {
            ',' => ';',
            '"' => '\'',
            '\n' | '\r' => ' ',
            c => c,
        })
        .collect()
}

/// The row (no newline) of outcome `o` of instance `i`.
pub fn row(plan: &Plan, sw: &SweepConfig, i: u64, o: &InstanceOutcome) -> Result<String> {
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
            for x in m {
                r.push(',');
                r.push_str(&num(*x));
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
            for _ in 0..metric_names().len() {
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
    pub metrics: Option<Vec<f64>>,
    /// For a diverged instance: (step, time s, message).
    pub divergence: Option<(u64, f64, String)>,
    /// The line as written (kept verbatim for merges).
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

/// Parses one line (1-based line number `ln` of `file`, for errors).
pub fn parse_row(file: &std::path::Path, ln: usize, line: &str) -> Result<Record> {
    let f: Vec<&str> = line.split(',').collect();
    let n_metrics = metric_names().len();
    if f.len() != LEAD_COLUMNS.len() + n_metrics {
        return Err(bad(
            file,
            ln,
            format!(
                "{} fields, expected {} (truncated or from another version?)",
                f.len(),
                LEAD_COLUMNS.len() + n_metrics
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
        *c = float(PARAM_START + 3 + j)?;
    }
    let mut passive = [0.0; 4];
    for (j, c) in passive.iter_mut().enumerate() {
        *c = float(PARAM_START + 11 + j)?;
    }
    let status = PARAM_START + 15;
    let (metrics, divergence) = match f[status] {
        "ok" => {
            let m = (0..n_metrics)
                .map(|k| float(LEAD_COLUMNS.len() + k))
                .collect::<Result<Vec<_>>>()?;
            (Some(m), None)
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
        metrics,
        divergence,
        line: line.to_string(),
    })
}

/// Reads a whole table, checking its header.
pub fn read_table(file: &std::path::Path) -> Result<Vec<Record>> {
    let text = std::fs::read_to_string(file).map_err(|e| Error::io(file, e))?;
    let mut lines = text.lines();
    let head = lines.next().unwrap_or("");
    if head != header() {
        return Err(bad(
            file,
            1,
            "header differs from this version's columns (a table from another version?)",
        ));
    }
    lines
        .enumerate()
        .map(|(k, l)| parse_row(file, k + 2, l))
        .collect()
}

/// Reads the rows of a part file (no header).
pub fn read_rows(file: &std::path::Path) -> Result<Vec<Record>> {
    let text = std::fs::read_to_string(file).map_err(|e| Error::io(file, e))?;
    text.lines()
        .enumerate()
        .map(|(k, l)| parse_row(file, k + 1, l))
        .collect()
}
