//! ε-constraint fronts (`--front NAME=LO..HI:N`): the search repeated with constraint NAME's
//! limit stepped over N values, each point warm-started from the previous point's best or
//! least-infeasible candidate (the first from the main search's) and that candidate checked
//! out of sample, feasible or not.

use std::str::FromStr;

use crate::config::optimize::{batch_size, ConstraintSpec, OptimizeConfig};
use crate::error::{Error, Result};

/// One `--front` option.
#[derive(Clone, Debug, PartialEq)]
pub struct FrontSpec {
    /// The constraint whose limit is stepped.
    pub name: String,
    /// First limit.
    pub lo: f64,
    /// Last limit.
    pub hi: f64,
    /// Number of points (≥ 2, or 1 for `lo` alone).
    pub n: usize,
}

impl FromStr for FrontSpec {
    type Err = String;

    fn from_str(s: &str) -> std::result::Result<Self, String> {
        let usage = || {
            format!(
                "`{s}`: expected NAME=LO..HI:N, e.g. travel=0.05..0.12:4 (the constraint named \
                 NAME in [[optimize.constraint]], its limit from LO to HI in N steps)"
            )
        };
        let (name, rest) = s.split_once('=').ok_or_else(usage)?;
        let (range, n) = rest.rsplit_once(':').ok_or_else(usage)?;
        let (lo, hi) = range.split_once("..").ok_or_else(usage)?;
        let num = |t: &str| t.trim().parse::<f64>().ok().filter(|x| x.is_finite());
        let (Some(lo), Some(hi)) = (num(lo), num(hi)) else {
            return Err(usage());
        };
        let n: usize = n.trim().parse().map_err(|_| usage())?;
        if n == 0 || name.trim().is_empty() {
            return Err(usage());
        }
        let f = FrontSpec {
            name: name.trim().to_string(),
            lo,
            hi,
            n,
        };
        f.check_points().map_err(|why| format!("`{s}`: {why}"))?;
        Ok(f)
    }
}

/// The most points of one front: each is a search of its own (`[optimize.front]
/// generations` × population × roads_max instances); a thousand already is a long study.
pub const MAX_FRONT_POINTS: usize = 1000;

/// Checks the `--front` options together against the table, before any work: every NAME
/// names a constraint, no constraint is stepped by two options (their points would share
/// labels, so history rows and out-of-sample numbers), each stepped value is one the
/// constraint can have (a factor of the passive car's value > 0), and the fronts' check
/// (every point and the passive car on the fresh roads, one batch) fits one batch.
pub fn check_fronts(fronts: &[FrontSpec], opt: &OptimizeConfig) -> Result<()> {
    for (i, f) in fronts.iter().enumerate() {
        let cons = f.constraints_at(&opt.constraints, f.lo)?;
        if let Some(g) = fronts[..i].iter().find(|g| g.name == f.name) {
            return Err(Error::param(
                "--front",
                format!(
                    "`{}` is stepped twice ({} and {}): give one --front per constraint \
                     (points of two fronts of one constraint would share their labels)",
                    f.name,
                    g.spec(),
                    f.spec()
                ),
            ));
        }
        let c = cons.iter().find(|c| c.name == f.name).ok_or_else(|| {
            Error::Other(format!("--front {}: its constraint vanished", f.spec()))
        })?;
        if !c.is_chance() && c.limit_vs_passive.is_some() && f.lo.min(f.hi) <= 0.0 {
            return Err(Error::param(
                "--front",
                format!(
                    "{}: `{}` is a multiple of the passive car's value (limit_vs_passive), \
                     which must be > 0; LO and HI must both be > 0",
                    f.spec(),
                    f.name
                ),
            ));
        }
    }
    let points: u64 = fronts.iter().map(|f| f.n as u64).sum();
    if !fronts.is_empty() {
        batch_size(
            "--front",
            "the fronts' check (every point and the passive car × [optimize.front] \
             out_of_sample_roads)",
            points + 1,
            opt.front.out_of_sample_roads,
        )?;
    }
    Ok(())
}

impl FrontSpec {
    /// The option as given: `NAME=LO..HI:N`.
    pub fn spec(&self) -> String {
        format!("{}={}..{}:{}", self.name, self.lo, self.hi, self.n)
    }

    /// The points are few enough and distinct: N ≤ [`MAX_FRONT_POINTS`], HI − LO finite
    /// (1.7e308..−1.7e308 overflows to inf and its limits to NaN), and N ≥ 2 limits that
    /// differ (two points of one label would be given one point's rows and numbers).
    fn check_points(&self) -> std::result::Result<(), String> {
        if self.n > MAX_FRONT_POINTS {
            return Err(format!(
                "{} points: at most {MAX_FRONT_POINTS} per front (each point is a search)",
                self.n
            ));
        }
        if !(self.hi - self.lo).is_finite() {
            return Err("HI − LO overflows: give limits whose difference is finite".into());
        }
        let limits = self.limits();
        if limits.iter().any(|l| !l.is_finite()) {
            return Err("a limit between LO and HI is not finite".into());
        }
        if let Some(w) = limits.windows(2).find(|w| w[0] == w[1]) {
            return Err(format!(
                "two of the {} points have the same limit {} (LO = HI, or a span too narrow \
                 for N points): give N = 1 for one point, or LO < HI",
                self.n, w[0]
            ));
        }
        Ok(())
    }

    /// The limits, LO to HI.
    pub fn limits(&self) -> Vec<f64> {
        if self.n == 1 {
            return vec![self.lo];
        }
        (0..self.n)
            .map(|k| self.lo + (self.hi - self.lo) * k as f64 / (self.n - 1) as f64)
            .collect()
    }

    /// The constraints with NAME's limit set to `limit`: a chance constraint's threshold
    /// `above`, a risk constraint's `limit_vs_passive` factor or `limit`.
    pub fn constraints_at(
        &self,
        cons: &[ConstraintSpec],
        limit: f64,
    ) -> Result<Vec<ConstraintSpec>> {
        let mut out = cons.to_vec();
        let c = out
            .iter_mut()
            .find(|c| c.name == self.name)
            .ok_or_else(|| {
                Error::param(
                    "--front",
                    format!(
                        "no constraint named `{}` (the config names: {})",
                        self.name,
                        cons.iter()
                            .map(|c| c.name.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                )
            })?;
        if c.is_chance() {
            c.above = Some(limit);
        } else if c.limit_vs_passive.is_some() {
            c.limit_vs_passive = Some(limit);
        } else {
            c.limit = Some(limit);
        }
        Ok(out)
    }

    /// The label of point `limit` (history rows, front.csv).
    pub fn label(&self, limit: f64) -> String {
        format!("front:{}={}", self.name, limit)
    }

    /// The unit of the stepped limit: the metric's for a threshold or a plain limit,
    /// `× passive` for a multiple of the passive car's value.
    pub fn limit_unit(&self, cons: &[ConstraintSpec]) -> String {
        match cons.iter().find(|c| c.name == self.name) {
            Some(c) if !c.is_chance() && c.limit_vs_passive.is_some() => "× passive".into(),
            Some(c) => super::columns::unit_of(&c.metric).to_string(),
            None => "-".into(),
        }
    }

    /// What the stepped value is, for people.
    pub fn what(&self, cons: &[ConstraintSpec]) -> String {
        match cons.iter().find(|c| c.name == self.name) {
            Some(c) if c.is_chance() => format!(
                "threshold of P({} > limit) ≤ {} ({})",
                c.metric,
                c.p.unwrap_or(f64::NAN),
                super::columns::unit_of(&c.metric)
            ),
            Some(c) if c.limit_vs_passive.is_some() => format!(
                "allowance of {} as a multiple of the passive car's (-)",
                c.risk().label()
            ),
            Some(c) => format!(
                "limit of {} ({})",
                c.risk().label(),
                super::columns::unit_of(&c.metric)
            ),
            None => self.name.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_steps() {
        let f: FrontSpec = "travel=0.05..0.11:4".parse().unwrap();
        assert_eq!(f.name, "travel");
        let l = f.limits();
        assert_eq!(l.len(), 4);
        assert!((l[1] - 0.07).abs() < 1e-12 && (l[3] - 0.11).abs() < 1e-12);
        assert!("travel=0.05-0.1:3".parse::<FrontSpec>().is_err());
        assert!("travel=0.05..0.1:0".parse::<FrontSpec>().is_err());
    }
}
