//! The report of a run whose rows do not fit the memory budget (`--memory`): written from
//! the folder's aggregates alone (`sweep::aggregate`), it gives the run's facts, the
//! summary of the report's metrics (quantiles from the sketches, their error stated) and
//! the exceedance probabilities, and says what it leaves out and how to get it.

use std::fmt::Write as _;

use crate::sweep::number::fmt;
use crate::sweep::output::{Derived, FinishInfo};

macro_rules! w {
    ($s:expr, $($t:tt)*) => { writeln!($s, $($t)*).expect("write to String") };
}

/// The report text of `d` (derived without its rows).
pub fn report(d: &Derived, info: &FinishInfo, commit: &str) -> String {
    let mut s = String::new();
    super::markdown::head_rows(&mut s, d, info, commit);
    w!(
        s,
        "| sample points | {} (× {} scenarios = {} instances) |",
        d.plan.n_points(),
        d.plan.scenarios.len(),
        d.plan.len()
    );
    w!(
        s,
        "| in this folder | {} instances, {} diverged |",
        d.rows,
        d.diverged
    );
    // A merge lists every shard's backend; each distinct one is said once.
    let mut seen: Vec<(&str, &str)> = Vec::new();
    for b in &info.backends {
        if !seen.contains(&(b.kind.as_str(), b.device.as_str())) {
            seen.push((&b.kind, &b.device));
            w!(s, "| backend | {} on {} |", b.kind, b.device);
        }
    }
    w!(
        s,
        "| backend time | {} s for the {} instances computed by this run's command |",
        fmt(info.compute_s),
        info.instances_computed
    );
    if !d.complete {
        w!(s, "\n**This folder holds one shard.** Statistics below are of this shard only; `ridesweep merge` the shards for the sweep's.");
    }
    summary_section(&mut s, d);
    exceedance_section(&mut s, d);
    if !d.plan.dims.is_empty() {
        super::markdown::sensitivity_table(&mut s, d);
    }
    s
}

/// The summaries of the report's metrics and the paired differences (from the sketches).
fn summary_section(s: &mut String, d: &Derived) {
    let sw = d.sw;
    w!(s, "\n## Summary across instances\n");
    for m in &d.methods {
        w!(s, "**Method.** {m}\n");
    }
    w!(
        s,
        "Every kept metric column, with its unit and method: `summary.csv`.\n"
    );
    w!(s, "| metric | unit | scenario | n | excl. | mean | std | 5 % | 50 % | 95 % |\n|---|---|---|---|---|---|---|---|---|---|");
    for m in &sw.report.metrics {
        if crate::sweep::units::categories(m).is_some() {
            continue;
        }
        for x in d.summaries.iter().filter(|x| !x.paired && &x.name == m) {
            super::markdown::row_summary(s, m, &x.scenario, x);
        }
    }
    if d.plan.scenarios.len() > 1 {
        w!(s, "\n### Paired differences on common roads\n");
        w!(s, "Per sample point, the later scenario minus the first, on the same road and parameters (one pass over the report metrics' columns in instance order; quantiles from the sketches).\n");
        w!(s, "| difference | unit | scenario | n | excl. | mean | std | 5 % | 50 % | 95 % |\n|---|---|---|---|---|---|---|---|---|---|");
        for x in d.summaries.iter().filter(|x| x.paired) {
            super::markdown::row_summary(s, &x.name, &x.scenario, x);
        }
    }
}

/// The exceedance probabilities, counted exactly in every part.
fn exceedance_section(s: &mut String, d: &Derived) {
    let sw = d.sw;
    w!(s, "\n## Exceedance probabilities\n");
    w!(s, "Share of non-diverged instances, with {} % intervals ({}; the rule of three where the count is 0 or all); counted exactly in every part.\n", sw.exceedance.level * 100.0, crate::sweep::units::config_name(&sw.exceedance.method));
    w!(
        s,
        "| event | scenario | share (-) | interval (-) | count |\n|---|---|---|---|---|"
    );
    for e in &d.exceedances {
        match &e.proportion {
            Some(p) => w!(
                s,
                "| {} | {} | {} | [{}, {}] | {}/{} |",
                e.name,
                e.scenario,
                fmt(p.estimate),
                fmt(p.lower),
                fmt(p.upper),
                p.successes,
                p.trials
            ),
            None => w!(s, "| {} | {} | – | – | 0 trials |", e.name, e.scenario),
        }
    }
}
