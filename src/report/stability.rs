//! Linear stability of the controller settings a sweep ran: the largest real part of the
//! linearised model's eigenvalues per distinct setting, tabulated by τ, next to the
//! instances that diverged. (The sliding-mode loop with τ = 0.01 s has a mildly unstable
//! wheel-hop mode; a sweep over τ should show where that ends.)

use std::collections::BTreeMap;
use std::fmt::Write as _;

use rayon::prelude::*;

use crate::error::Result;
use crate::model::ControlParams;
use crate::sim::Scenario;
use crate::sweep::number::fmt;
use crate::sweep::output::Derived;

macro_rules! w {
    ($s:expr, $($t:tt)*) => { writeln!($s, $($t)*).expect("write to String") };
}

fn key(c: &ControlParams) -> Vec<u64> {
    [c.tau, c.force_limit]
        .iter()
        .chain(&c.gamma)
        .chain(&c.alpha)
        .map(|x| x.to_bits())
        .collect()
}

/// Writes the stability section for the controlled scenarios (nothing without one).
pub fn stability_section(s: &mut String, d: &Derived) -> Result<()> {
    // Distinct active settings, with the indices of their instances.
    let mut settings: BTreeMap<Vec<u64>, (ControlParams, Vec<u64>)> = BTreeMap::new();
    for r in &d.records {
        let c = d.plan.params(d.sw, r.index)?.control;
        if c.active {
            settings
                .entry(key(&c))
                .or_insert((c, Vec::new()))
                .1
                .push(r.index);
        }
    }
    if settings.is_empty() {
        return Ok(());
    }
    let scn = Scenario::new(d.cfg.clone())?;
    let diverged: std::collections::HashSet<u64> = d
        .records
        .iter()
        .filter(|r| r.metrics.is_none())
        .map(|r| r.index)
        .collect();
    let rows: Vec<(f64, f64, usize, usize)> = settings
        .values()
        .collect::<Vec<_>>()
        .par_iter()
        .map(|(c, idx)| {
            let max_re = scn
                .eigenvalues(c)?
                .iter()
                .map(|l| l.re)
                .fold(f64::NEG_INFINITY, f64::max);
            let div = idx.iter().filter(|i| diverged.contains(i)).count();
            Ok((c.tau, max_re, idx.len(), div))
        })
        .collect::<Result<_>>()?;
    let mut taus: Vec<f64> = rows.iter().map(|r| r.0).collect();
    taus.sort_by(f64::total_cmp);
    taus.dedup();
    // Up to 6 τ bins of about equal numbers of settings.
    let bins = taus.len().min(6);
    let edges: Vec<f64> = (0..=bins)
        .map(|k| taus[(k * (taus.len() - 1)) / bins.max(1)])
        .collect();
    w!(s, "\n## Linear stability of the controller settings\n");
    w!(s, "Largest real part of the eigenvalues of the model linearised with each distinct sliding-mode setting (> 0: a growing mode; whether it diverges within the simulated time depends on its rate), by τ.\n");
    w!(s, "| τ (s) | settings | unstable (max Re λ > 0) | max Re λ (1/s) | instances | diverged |\n|---|---|---|---|---|---|");
    for k in 0..bins.max(1) {
        let (lo, hi) = (edges[k], edges[(k + 1).min(edges.len() - 1)]);
        let last = k + 1 >= bins;
        let inside: Vec<_> = rows
            .iter()
            .filter(|r| r.0 >= lo && (r.0 < hi || (last && r.0 <= hi)))
            .collect();
        if inside.is_empty() {
            continue;
        }
        let unstable = inside.iter().filter(|r| r.1 > 0.0).count();
        let max_re = inside.iter().map(|r| r.1).fold(f64::NEG_INFINITY, f64::max);
        let n: usize = inside.iter().map(|r| r.2).sum();
        let div: usize = inside.iter().map(|r| r.3).sum();
        let range = if lo == hi {
            fmt(lo)
        } else {
            format!("{}–{}", fmt(lo), fmt(hi))
        };
        w!(
            s,
            "| {range} | {} | {unstable} | {} | {n} | {div} |",
            inside.len(),
            fmt(max_re)
        );
    }
    Ok(())
}
