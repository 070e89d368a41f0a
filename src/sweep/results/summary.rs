//! Per-scenario statistics of the instance table: summaries of every metric, exceedance
//! probabilities with confidence intervals, and paired differences between scenarios on
//! their common roads.
//!
//! Diverged instances are excluded explicitly (they have no metrics and are counted in
//! `excluded`); a non-finite value of an otherwise finite instance (e.g. an FDP allowance
//! of ∞ on a channel below every boundary) is excluded from that metric's mean and
//! quantiles and counted, never averaged in.

use crate::config::Config;
use crate::error::Result;
use crate::sim::metric_names;
use crate::sim::metrics::segment_channels;
use crate::stats::{self, IntervalMethod, Proportion, Summary};
use crate::sweep::config::{IntervalChoice, SweepConfig};
use crate::sweep::planning::plan::Plan;
use crate::sweep::tables::table::Record;

/// Summary of one metric of one scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct MetricSummary {
    /// Scenario name.
    pub scenario: String,
    /// Metric column (or `a: s − s0` for a paired difference).
    pub name: String,
    /// Whether this is a paired difference to the first scenario.
    pub paired: bool,
    /// Values excluded: diverged instances plus non-finite values.
    pub excluded: usize,
    /// The summary of the finite values (None if there are none).
    pub summary: Option<Summary>,
    /// Whether its quantiles are the sketch's (`stats::sketch`, error stated with them)
    /// rather than exact (the values did not fit the memory budget).
    pub sketched: bool,
}

/// One exceedance probability of one scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct Exceedance {
    /// Scenario name.
    pub scenario: String,
    /// What is counted, e.g. `seat.a_w > 0.315`.
    pub name: String,
    /// The threshold (in the quantity's unit).
    pub threshold: f64,
    /// The estimate and its interval.
    pub proportion: Option<Proportion>,
}

/// The 11 occupant segments (the channels after the body and the seat).
pub fn segments() -> Vec<&'static str> {
    segment_channels()
}

/// Records of scenario s (by name), in index order.
pub fn of_scenario<'a>(records: &'a [Record], name: &str) -> Vec<&'a Record> {
    records.iter().filter(|r| r.scenario == name).collect()
}

fn summary_of(values: impl Iterator<Item = Option<f64>>) -> (usize, Option<Summary>) {
    let mut excluded = 0;
    let finite: Vec<f64> = values
        .filter_map(|v| match v {
            Some(x) if x.is_finite() => Some(x),
            _ => {
                excluded += 1;
                None
            }
        })
        .collect();
    let s = if finite.is_empty() {
        None
    } else {
        stats::summarize(&finite).ok()
    };
    (excluded, s)
}

/// Summaries of every metric per scenario, then the paired differences of the report's
/// metrics between each later scenario and the first.
pub fn metric_summaries(plan: &Plan, sw: &SweepConfig, records: &[Record]) -> Vec<MetricSummary> {
    let all: Vec<usize> = (0..metric_names().len()).collect();
    let mut out = metric_summaries_of(plan, records, &all);
    out.extend(paired_summaries(plan, sw, records));
    out
}

/// Summaries of the metric columns `cols` (indices in `metric_names()` order) per
/// scenario, scenario by scenario, exact (every value in memory).
pub fn metric_summaries_of(plan: &Plan, records: &[Record], cols: &[usize]) -> Vec<MetricSummary> {
    let names = crate::sim::metric_names_cached();
    let mut out = Vec::new();
    for sc in &plan.scenarios {
        let rs = of_scenario(records, &sc.name);
        for &k in cols {
            let (excluded, summary) =
                summary_of(rs.iter().map(|r| r.metrics.as_ref().map(|m| m[k])));
            out.push(MetricSummary {
                scenario: sc.name.clone(),
                name: names[k].clone(),
                paired: false,
                excluded,
                summary,
                sketched: false,
            });
        }
    }
    out
}

/// The paired differences of the report's metrics between each later scenario and the
/// first, on common points (exact).
pub fn paired_summaries(plan: &Plan, sw: &SweepConfig, records: &[Record]) -> Vec<MetricSummary> {
    let names = metric_names();
    let mut out = Vec::new();
    if plan.scenarios.len() > 1 {
        let first = &plan.scenarios[0].name;
        let base: std::collections::HashMap<usize, &Record> = of_scenario(records, first)
            .into_iter()
            .map(|r| (r.point, r))
            .collect();
        for sc in &plan.scenarios[1..] {
            let rs = of_scenario(records, &sc.name);
            for m in &sw.report.metrics {
                let k = names.iter().position(|n| n == m).expect("validated metric");
                let diffs = rs.iter().map(|r| {
                    let b = base.get(&r.point)?;
                    Some(r.metrics.as_ref()?[k] - b.metrics.as_ref()?[k])
                });
                let (excluded, summary) = summary_of(diffs);
                out.push(MetricSummary {
                    scenario: sc.name.clone(),
                    name: format!("{m}: {} − {first}", sc.name),
                    paired: true,
                    excluded,
                    summary,
                    sketched: false,
                });
            }
        }
    }
    out
}

/// One instance's metric values, indexed in `metric_names()` order: a backend's outcome
/// (`[f64]`) or a row read back ([`crate::sweep::tables::table::Metrics`]).
pub type MetricRow = dyn std::ops::Index<usize, Output = f64>;

/// A counted event: name, threshold and the test on one instance's metrics
/// (`None`: the value is NaN, so the instance is not a trial).
pub type Event = (
    String,
    f64,
    Box<dyn Fn(&MetricRow) -> Option<bool> + Send + Sync>,
);

/// The events `sw.exceedance` asks to count (`cfg` gives the actuator force limit when the
/// sweep names none), in the order of the results files.
pub fn events(cfg: &Config, sw: &SweepConfig) -> Vec<Event> {
    let names = metric_names();
    let col = |m: &str| names.iter().position(|n| n == m).expect("known metric");
    let mut ev: Vec<Event> = Vec::new();
    iso_events(&mut ev, sw, &col);
    peak_events(&mut ev, cfg, sw, &col);
    extra_events(&mut ev, sw, &col);
    ev
}

/// A trial's outcome: `pass`, or None where the value `v` is NaN (not a trial).
fn trial(v: f64, pass: bool) -> Option<bool> {
    if v.is_nan() {
        None
    } else {
        Some(pass)
    }
}

/// The ISO 2631 and EU Directive events: comfort a_w, the health caution zone, the
/// fatigue-decreased-proficiency hours per segment, A(8) against the EAV and ELV.
fn iso_events(ev: &mut Vec<Event>, sw: &SweepConfig, col: &dyn Fn(&str) -> usize) {
    let e = &sw.exceedance;
    if let Some(t) = e.comfort_a_w {
        let k = col("seat.a_w");
        ev.push((
            format!("seat.a_w > {t}"),
            t,
            Box::new(move |m| trial(m[k], m[k] > t)),
        ));
    }
    if e.health_zone {
        let k = col("seat.health_zone");
        ev.push((
            "seat.health_zone ≥ 1 (caution zone reached)".into(),
            1.0,
            Box::new(move |m| trial(m[k], m[k] >= 1.0)),
        ));
    }
    for &t in &e.fdp_hours {
        for seg in segments() {
            let k = col(&format!("{seg}.fdp_hours"));
            ev.push((
                format!("{seg}.fdp_hours < {t}"),
                t,
                Box::new(move |m| trial(m[k], m[k] < t)),
            ));
        }
    }
    // EU Directive 2002/44/EC: the daily exposure A(8) against its action and limit values.
    use crate::iso2631::exposure::{EAV_A8, ELV_A8};
    let k = col("seat.a8");
    for (what, t) in [("EAV", EAV_A8), ("ELV", ELV_A8)] {
        ev.push((
            format!("seat.a8 > {t} (EU {what})"),
            t,
            Box::new(move |m| trial(m[k], m[k] > t)),
        ));
    }
}

/// The corner-peak events: the largest actuator force (the sweep's threshold, else the
/// controller's force limit) and the largest suspension travel.
fn peak_events(ev: &mut Vec<Event>, cfg: &Config, sw: &SweepConfig, col: &dyn Fn(&str) -> usize) {
    let e = &sw.exceedance;
    let corner_max =
        |q: &str| -> Vec<usize> { (1..=4).map(|c| col(&format!("{q}_{c}.peak"))).collect() };
    if let Some(f) = e.actuator_force.or(cfg.controller.force_limit) {
        let ks = corner_max("actuator_force");
        ev.push((
            format!("max actuator_force peak ≥ {f}"),
            f,
            Box::new(move |m| {
                let v = ks.iter().map(|&k| m[k]).fold(f64::NEG_INFINITY, f64::max);
                trial(v, v >= f)
            }),
        ));
    }
    if let Some(t) = e.travel {
        let ks = corner_max("travel");
        ev.push((
            format!("max travel peak > {t}"),
            t,
            Box::new(move |m| {
                let v = ks.iter().map(|&k| m[k]).fold(f64::NEG_INFINITY, f64::max);
                trial(v, v > t)
            }),
        ));
    }
}

/// The sweep's own events on any metric (`[[sweep.exceedance.extra]]`).
fn extra_events(ev: &mut Vec<Event>, sw: &SweepConfig, col: &dyn Fn(&str) -> usize) {
    for x in &sw.exceedance.extra {
        let k = col(&x.metric);
        if let Some(a) = x.above {
            ev.push((
                format!("{} > {a}", x.metric),
                a,
                Box::new(move |m| trial(m[k], m[k] > a)),
            ));
        } else if let Some(b) = x.below {
            ev.push((
                format!("{} < {b}", x.metric),
                b,
                Box::new(move |m| trial(m[k], m[k] < b)),
            ));
        }
    }
}

/// The interval of `count` in `trials`: the rule of three at 0 or all, otherwise the
/// configured method.
pub fn interval(sw: &SweepConfig, count: u64, trials: u64) -> Result<Option<Proportion>> {
    if trials == 0 {
        return Ok(None);
    }
    let level = sw.exceedance.level;
    let method = if count == 0 || count == trials {
        IntervalMethod::RuleOfThree
    } else {
        match sw.exceedance.method {
            IntervalChoice::Wilson => IntervalMethod::Wilson,
            IntervalChoice::ClopperPearson => IntervalMethod::ClopperPearson,
        }
    };
    Ok(Some(stats::proportion(count, trials, method, level)?))
}

/// Exceedance probabilities per scenario over its finite (non-diverged) instances.
pub fn exceedances(
    cfg: &Config,
    plan: &Plan,
    sw: &SweepConfig,
    records: &[Record],
) -> Result<Vec<Exceedance>> {
    let ev = events(cfg, sw);
    let mut out = Vec::new();
    for sc in &plan.scenarios {
        let rs = of_scenario(records, &sc.name);
        for (name, threshold, test) in &ev {
            let (mut count, mut trials) = (0u64, 0u64);
            for m in rs.iter().filter_map(|r| r.metrics.as_ref()) {
                if let Some(hit) = test(m) {
                    trials += 1;
                    count += hit as u64;
                }
            }
            out.push(Exceedance {
                scenario: sc.name.clone(),
                name: name.clone(),
                threshold: *threshold,
                proportion: interval(sw, count, trials)?,
            });
        }
    }
    Ok(out)
}
