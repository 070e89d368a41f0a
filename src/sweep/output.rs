//! Everything derived from a complete instance table: `diverged.csv`, `summary.csv`,
//! `sensitivity.csv` and `manifest.json` (written last: its presence marks a folder whose
//! computation is complete). Used by `run` and by `merge` alike, so that a merge of
//! shards derives exactly what the unsharded run derives. The report (`report.md` and its
//! plots) is the next layer, `crate::report`, which reads these results back through
//! [`derive`] and `sweep::finished`.

use std::fmt::Write as _;
use std::path::Path;

use super::config::SweepConfig;
use super::fsio::write_atomic;
use super::identity::{config_hash, git_commit, Counts, Manifest, Timings};
use super::plan::Plan;
use super::sensitivity::{sensitivity, Sensitivity};
use super::shard::Shard;
use super::summary::{exceedances, metric_summaries, Exceedance, MetricSummary};
use super::table::{num, Record, LEAD_COLUMNS};
use super::units;
use crate::config::Config;
use crate::error::{Error, Result};
use crate::sim::BackendInfo;

/// What the caller knows about how the table came to be.
#[derive(Clone, Debug)]
pub struct FinishInfo {
    /// Shards in the folder.
    pub shards: Vec<Shard>,
    /// Backends used.
    pub backends: Vec<BackendInfo>,
    /// Wall time of this command, s.
    pub wall_s: f64,
    /// Backend time of the batches this command computed, s.
    pub compute_s: f64,
    /// Instances this command computed (those of resumed batches are not in `compute_s`).
    pub instances_computed: u64,
    /// Batches computed now.
    pub batches_computed: usize,
    /// Batches resumed.
    pub batches_resumed: usize,
    /// Instances of the whole sweep.
    pub total_instances: u64,
}

/// Everything the report shows: the aggregation of an instance table ([`derive`]).
pub struct Derived<'a> {
    /// The config.
    pub cfg: &'a Config,
    /// Its sweep section.
    pub sw: &'a SweepConfig,
    /// The plan.
    pub plan: &'a Plan,
    /// The instance table.
    pub records: &'a [Record],
    /// Metric summaries and paired differences.
    pub summaries: Vec<MetricSummary>,
    /// Exceedance probabilities.
    pub exceedances: Vec<Exceedance>,
    /// Sensitivities.
    pub sensitivity: Sensitivity,
    /// Whether the table covers the whole sweep.
    pub complete: bool,
}

fn opt(x: Option<f64>) -> String {
    x.map(num).unwrap_or_default()
}

/// summary.csv: a row per metric summary (a category metric: a row per category), then a
/// row per exceedance.
fn summary_csv(d: &Derived) -> String {
    let mut s = String::from(
        "scenario,kind,name,unit,n,excluded,mean,std,p05,p50,p95,threshold,count,probability,lower,upper,method\n",
    );
    for m in &d.summaries {
        let kind = if m.paired {
            "paired_difference"
        } else {
            "metric"
        };
        let unit = units::metric_unit(&m.name);
        let labels = units::categories(m.name.split(": ").next().unwrap_or(&m.name));
        if let (Some(labels), false) = (labels, m.paired) {
            category_rows(&mut s, d, m, labels);
            continue;
        }
        let (n, cols) = match &m.summary {
            Some(x) => (
                x.n,
                format!(
                    "{},{},{},{},{}",
                    num(x.mean),
                    opt(x.std),
                    num(x.p05),
                    num(x.p50),
                    num(x.p95)
                ),
            ),
            None => (0, ",,,,".into()),
        };
        writeln!(
            s,
            "{},{kind},{},{unit},{n},{},{cols},,,,,,",
            m.scenario, m.name, m.excluded
        )
        .expect("string");
    }
    exceedance_rows(&mut s, &d.exceedances);
    s
}

/// A category metric's rows of summary.csv. A category has counts, not a mean and
/// interpolated quantiles: one row per category with its count and share of the instances
/// with a value.
fn category_rows(s: &mut String, d: &Derived, m: &MetricSummary, labels: &[&str]) {
    let names = crate::sim::metric_names();
    let unit = units::metric_unit(&m.name);
    let k = names
        .iter()
        .position(|n| *n == m.name)
        .expect("metric column");
    let values: Vec<f64> = super::summary::of_scenario(d.records, &m.scenario)
        .iter()
        .filter_map(|r| r.metrics.as_ref().map(|x| x[k]))
        .filter(|v| v.is_finite())
        .collect();
    let n = values.len();
    writeln!(
        s,
        "{},category,{},{unit},{n},{},,,,,,,,,,,",
        m.scenario, m.name, m.excluded
    )
    .expect("string");
    for (c, label) in labels.iter().enumerate() {
        let count = values.iter().filter(|v| v.round() as usize == c).count();
        let share = if n > 0 {
            num(count as f64 / n as f64)
        } else {
            String::new()
        };
        writeln!(
            s,
            "{},category_count,{}={label},count,{n},,,,,,,,{count},{share},,,",
            m.scenario, m.name
        )
        .expect("string");
    }
}

/// The exceedance rows of summary.csv.
fn exceedance_rows(s: &mut String, exceedances: &[Exceedance]) {
    for e in exceedances {
        match &e.proportion {
            Some(p) => writeln!(
                s,
                "{},exceedance,{},probability,{},,,,,,,{},{},{},{},{},{}",
                e.scenario,
                e.name,
                p.trials,
                num(e.threshold),
                p.successes,
                num(p.estimate),
                num(p.lower),
                num(p.upper),
                units::config_name(&p.method)
            ),
            None => writeln!(
                s,
                "{},exceedance,{},probability,0,,,,,,,{},,,,,",
                e.scenario,
                e.name,
                num(e.threshold)
            ),
        }
        .expect("string");
    }
}

fn sensitivity_csv(d: &Derived) -> String {
    let mut s = String::from(
        "scenario,output,parameter,spearman,src,src_r2,sobol_first,first_lower,first_upper,sobol_total,total_lower,total_upper\n",
    );
    for r in &d.sensitivity.rows {
        let idx = |x: &Option<(f64, [f64; 2])>| match x {
            Some((v, [a, b])) => format!("{},{},{}", num(*v), num(*a), num(*b)),
            None => ",,".into(),
        };
        writeln!(
            s,
            "{},{},{},{},{},{},{},{}",
            r.scenario,
            r.output,
            r.param,
            opt(r.spearman),
            opt(r.src),
            opt(r.src_r2),
            idx(&r.first),
            idx(&r.total)
        )
        .expect("string");
    }
    s
}

fn diverged_csv(records: &[Record]) -> String {
    let mut s = LEAD_COLUMNS.join(",");
    s.push('\n');
    for r in records.iter().filter(|r| r.metrics.is_none()) {
        // The table's own leading fields, verbatim.
        let lead: Vec<&str> = r.line.split(',').take(LEAD_COLUMNS.len()).collect();
        s.push_str(&lead.join(","));
        s.push('\n');
    }
    s
}

/// The aggregation of `records` (the instance table of a run of `plan`): summaries,
/// exceedances, sensitivities. Pure: nothing is integrated or written.
pub fn derive<'a>(
    cfg: &'a Config,
    sw: &'a SweepConfig,
    plan: &'a Plan,
    records: &'a [Record],
) -> Result<Derived<'a>> {
    let complete = records.len() as u64 == plan.len();
    Ok(Derived {
        cfg,
        sw,
        plan,
        records,
        summaries: metric_summaries(plan, sw, records),
        exceedances: exceedances(cfg, plan, sw, records)?,
        sensitivity: sensitivity(plan, sw, records, complete),
        complete,
    })
}

/// Derives and writes the statistics of a complete folder from its instance table, then
/// its manifest (the report is written after, by `crate::report`).
pub fn finish(
    dir: &Path,
    cfg: &Config,
    sw: &SweepConfig,
    plan: &Plan,
    records: &[Record],
    info: &FinishInfo,
) -> Result<()> {
    let d = derive(cfg, sw, plan, records)?;
    write_atomic(&dir.join("diverged.csv"), diverged_csv(records).as_bytes())?;
    write_atomic(&dir.join("summary.csv"), summary_csv(&d).as_bytes())?;
    write_atomic(&dir.join("sensitivity.csv"), sensitivity_csv(&d).as_bytes())?;
    let diverged = records.iter().filter(|r| r.metrics.is_none()).count() as u64;
    let manifest = Manifest {
        program: "ridesweep".into(),
        version: env!("CARGO_PKG_VERSION").into(),
        git_commit: git_commit(),
        generator: crate::road::rng::GENERATOR_NAME.into(),
        master_seed: sw.seed,
        sampling: sw.sampling.name().into(),
        config_hash: config_hash(cfg, sw),
        shards: info.shards.clone(),
        backends: info.backends.clone(),
        counts: Counts {
            total: info.total_instances,
            here: records.len() as u64,
            ok: records.len() as u64 - diverged,
            diverged,
            points: plan.n_points() as u64,
            scenarios: plan.scenarios.len() as u64,
        },
        timings: Timings {
            wall_s: info.wall_s,
            compute_s: info.compute_s,
            instances_computed: info.instances_computed,
            instances_per_s: if info.compute_s > 0.0 {
                info.instances_computed as f64 / info.compute_s
            } else {
                0.0
            },
            batches_computed: info.batches_computed,
            batches_resumed: info.batches_resumed,
        },
        written_unix_s: std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_secs())
            .unwrap_or(0),
        config: cfg.clone(),
    };
    let text = serde_json::to_string_pretty(&manifest).map_err(|e| Error::Other(e.to_string()))?;
    write_atomic(&dir.join("manifest.json"), text.as_bytes())
}
