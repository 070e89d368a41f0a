//! `history.csv`: every candidate the search evaluated, one row each, written atomically
//! after every generation, and read back by `--resume` to replay the optimiser.
//!
//! Numbers are Rust's shortest round-trip form (`sweep::table::num`), so a replayed point
//! equals the recorded one bit for bit. A risk constraint's `upper` may be `inf`: the
//! distribution-free interval of a quantile has no upper bound on so few roads (2 roads
//! for a 95 % quantile); a bound, not a failed number.

use std::path::Path;

use crate::config::optimize::ConstraintSpec;
use crate::error::{Error, Result};
use crate::sweep::fsio::write_atomic;
use crate::sweep::table::num;

use super::evaluate::{ConstraintValue, Judgement, Stability};

/// One evaluated candidate.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluated {
    /// Which search: `main`, or the front point's label.
    pub search: String,
    /// Generation (0-based).
    pub generation: usize,
    /// Candidate within the generation (the optimiser's order).
    pub candidate: usize,
    /// Roads it drove.
    pub roads: usize,
    /// The optimiser's point.
    pub x: Vec<f64>,
    /// The design values (variable units).
    pub values: Vec<f64>,
    /// The stability filter's verdict.
    pub stability: Stability,
    /// The judgement (None: rejected as unstable, never simulated).
    pub judgement: Option<Judgement>,
    /// The fitness the optimiser was told.
    pub fitness: f64,
}

impl Evaluated {
    /// Simulated, nothing diverged and every constraint holds on its estimate.
    pub fn feasible_estimate(&self) -> bool {
        self.judgement
            .as_ref()
            .is_some_and(|j| j.feasible_estimate())
    }

    /// The objective (NaN when not simulated).
    pub fn objective(&self) -> f64 {
        self.judgement.as_ref().map_or(f64::NAN, |j| j.objective)
    }
}

/// The header: names of the variables with their units, then the constraints' columns.
pub fn header(vars: &[String], units: &[&str], cons: &[ConstraintSpec]) -> String {
    let mut h: Vec<String> = ["search", "generation", "candidate", "roads"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    h.extend((0..vars.len()).map(|j| format!("x{j}")));
    h.extend(
        vars.iter()
            .zip(units)
            .map(|(v, u)| format!("{v} ({u})").replace(',', ";")),
    );
    h.extend(
        [
            "max_re_per_s",
            "rk4_limit_s",
            "stable",
            "simulated",
            "diverged",
            "objective",
        ]
        .map(String::from),
    );
    for c in cons {
        for s in ["value", "upper", "limit", "holds"] {
            h.push(format!("{}.{s}", c.name));
        }
    }
    h.extend(["feasible_estimate", "feasible", "fitness"].map(String::from));
    h.join(",")
}

fn b(x: bool) -> &'static str {
    if x {
        "1"
    } else {
        "0"
    }
}

/// One row.
pub fn row(e: &Evaluated, n_cons: usize) -> String {
    let mut r = vec![
        e.search.clone(),
        e.generation.to_string(),
        e.candidate.to_string(),
        e.roads.to_string(),
    ];
    r.extend(e.x.iter().map(|&v| num(v)));
    r.extend(e.values.iter().map(|&v| num(v)));
    r.push(num(e.stability.max_re));
    r.push(num(e.stability.step_limit));
    r.push(b(e.stability.stable).into());
    r.push(b(e.judgement.is_some()).into());
    match &e.judgement {
        Some(j) => {
            r.push(j.diverged.to_string());
            r.push(num(j.objective));
            for c in &j.constraints {
                r.extend([num(c.value), num(c.upper), num(c.limit), b(c.holds).into()]);
            }
            r.push(b(j.feasible_estimate()).into());
            r.push(b(j.feasible()).into());
        }
        None => {
            r.push("0".into());
            r.push(String::new());
            for _ in 0..n_cons {
                r.extend([String::new(), String::new(), String::new(), "0".into()]);
            }
            r.extend(["0".to_string(), "0".to_string()]);
        }
    }
    r.push(num(e.fitness));
    r.join(",")
}

/// Writes the whole history atomically.
pub fn write(path: &Path, header: &str, rows: &[Evaluated], n_cons: usize) -> Result<()> {
    let mut s = String::with_capacity(rows.len() * 200);
    s.push_str(header);
    s.push('\n');
    for e in rows {
        s.push_str(&row(e, n_cons));
        s.push('\n');
    }
    write_atomic(path, s.as_bytes())
}

/// Reads a history written with the same header (other headers are refused: the variables
/// or constraints changed).
pub fn read(path: &Path, header: &str, d: usize, n_cons: usize) -> Result<Vec<Evaluated>> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let mut lines = text.lines();
    let bad = |line: usize, message: String| Error::Input {
        file: path.to_path_buf(),
        line: Some(line),
        message,
    };
    let first = lines.next();
    if first.is_none_or(|l| l.trim().is_empty()) {
        // Not "the header differs": there is no header (a file emptied by hand or by a
        // full disk; ridesweep writes histories whole, atomically).
        return Err(bad(
            1,
            "is empty: a history holds at least its header line; remove it to search again \
             from the start, or choose another --out"
                .into(),
        ));
    }
    if first != Some(header) {
        return Err(bad(
            1,
            "the header differs from this configuration's (other variables or constraints)".into(),
        ));
    }
    let mut out = Vec::new();
    for (i, line) in lines.enumerate() {
        let ln = i + 2;
        let f: Vec<&str> = line.split(',').collect();
        let want = 4 + 2 * d + 6 + 4 * n_cons + 3;
        if f.len() != want {
            return Err(bad(ln, format!("{} fields, expected {want}", f.len())));
        }
        let p = |k: usize| -> Result<f64> {
            if f[k].is_empty() {
                return Ok(f64::NAN);
            }
            f[k].parse::<f64>()
                .map_err(|e| bad(ln, format!("field {}: `{}`: {e}", k + 1, f[k])))
        };
        let u = |k: usize| -> Result<usize> {
            f[k].parse::<usize>()
                .map_err(|e| bad(ln, format!("field {}: `{}`: {e}", k + 1, f[k])))
        };
        let x = (0..d).map(|j| p(4 + j)).collect::<Result<Vec<_>>>()?;
        let values = (0..d).map(|j| p(4 + d + j)).collect::<Result<Vec<_>>>()?;
        let k = 4 + 2 * d;
        let stability = Stability {
            max_re: p(k)?,
            step_limit: p(k + 1)?,
            stable: f[k + 2] == "1",
        };
        let simulated = f[k + 3] == "1";
        let judgement = if simulated {
            let constraints = (0..n_cons)
                .map(|c| {
                    let o = k + 6 + 4 * c;
                    let (value, upper, limit) = (p(o)?, p(o + 1)?, p(o + 2)?);
                    Ok(ConstraintValue {
                        value,
                        upper,
                        limit,
                        holds_estimate: value <= limit,
                        holds: f[o + 3] == "1",
                    })
                })
                .collect::<Result<Vec<_>>>()?;
            Some(Judgement {
                objective: p(k + 5)?,
                constraints,
                diverged: u(k + 4)?,
            })
        } else {
            None
        };
        out.push(Evaluated {
            search: f[0].to_string(),
            generation: u(1)?,
            candidate: u(2)?,
            roads: u(3)?,
            x,
            values,
            stability,
            judgement,
            fitness: p(want - 1)?,
        });
    }
    Ok(out)
}
