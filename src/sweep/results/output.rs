//! Everything derived from a complete instance table: `diverged.csv`, `summary.csv`,
//! `sensitivity.csv` and `manifest.json` (written last: its presence marks a folder whose
//! computation is complete). Used by `run` and by `merge` alike, so that a merge of
//! shards derives exactly what the unsharded run derives. The report (`report.md` and its
//! plots) is the next layer, `crate::report`, which reads these results back through
//! [`derive`] and `sweep::finished`.

use std::fmt::Write as _;
use std::path::Path;

use super::aggregate::Aggregates;
use super::aggregate::{exceedances_of, sketched_summary};
use super::paired_stream::paired_sketched;
use super::sensitivity::{sensitivity, Sensitivity};
use super::summary::{metric_summaries_of, paired_summaries, Exceedance, MetricSummary};
use crate::config::Config;
use crate::error::{Error, Result};
use crate::sim::BackendInfo;
use crate::sweep::config::SweepConfig;
use crate::sweep::fsio::write_atomic;
use crate::sweep::identity::{config_hash, git_commit, Counts, Manifest, Timings};
use crate::sweep::planning::columns;
use crate::sweep::planning::plan::Plan;
use crate::sweep::shard::Shard;
use crate::sweep::tables::table::{num, Record, LEAD_COLUMNS};
use crate::sweep::tables::table_source::TableSource;
use crate::sweep::units;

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
    /// The rows the report reads (the columns `columns::needed` names), in instance
    /// order; empty when they do not fit the memory budget (`rows_loaded` false).
    pub records: Vec<Record>,
    /// Whether `records` holds the table's rows.
    pub rows_loaded: bool,
    /// Instances in the folder.
    pub rows: u64,
    /// Of those, diverged.
    pub diverged: u64,
    /// How the statistics were computed where it is not the usual (quantiles from the
    /// sketch, a table not read for want of memory), for the report.
    pub methods: Vec<String>,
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
fn summary_csv(d: &Derived, aggs: &Aggregates) -> String {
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
            category_rows(&mut s, aggs, m, labels);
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
        // Sketched quantiles say so in the method column (empty for exact ones).
        let method = if m.sketched {
            sketch_method()
        } else {
            String::new()
        };
        writeln!(
            s,
            "{},{kind},{},{unit},{n},{},{cols},,,,,,{method}",
            m.scenario, m.name, m.excluded
        )
        .expect("string");
    }
    exceedance_rows(&mut s, &d.exceedances);
    s
}

/// The method column of a metric row whose quantiles are the sketch's (no comma: a CSV
/// field).
pub fn sketch_method() -> String {
    format!(
        "ddsketch: quantiles within {} % relative error of the order statistic of rank floor(q(n-1))",
        crate::stats::sketch::RELATIVE_ERROR * 100.0
    )
}

/// A category metric's rows of summary.csv. A category has counts, not a mean and
/// interpolated quantiles: one row per category with its count and share of the instances
/// with a value (counted in the aggregates, exact).
fn category_rows(s: &mut String, aggs: &Aggregates, m: &MetricSummary, labels: &[&str]) {
    let unit = units::metric_unit(&m.name);
    let Some(sa) = aggs.scenarios.iter().find(|x| x.name == m.scenario) else {
        return;
    };
    let Some(j) = aggs.columns.iter().position(|c| *c == m.name) else {
        return;
    };
    let a = &sa.metrics[j];
    let n = a.moments.n;
    writeln!(
        s,
        "{},category,{},{unit},{n},{},,,,,,,,,,,",
        m.scenario, m.name, m.excluded
    )
    .expect("string");
    for (c, label) in labels.iter().enumerate() {
        let count = a.categories.get(c).copied().unwrap_or(0);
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

/// diverged.csv: the lead fields of every diverged row (the table is read only when the
/// aggregates count some, and then without its metric columns).
fn diverged_csv(table: &TableSource, aggs: &Aggregates) -> Result<String> {
    let mut s = LEAD_COLUMNS.join(",");
    s.push('\n');
    if aggs.diverged() == 0 {
        return Ok(s);
    }
    let none = std::sync::Arc::new(columns::Layout::of_indices(Vec::new()));
    let mut rows: Vec<(u64, String)> = Vec::new();
    table.for_each(&none, &mut |r| {
        if r.metrics.is_none() {
            // The table's own leading fields, verbatim.
            rows.push((r.index, r.line));
        }
        Ok(())
    })?;
    rows.sort_by_key(|r| r.0);
    for (_, line) in rows {
        s.push_str(&line);
        s.push('\n');
    }
    Ok(s)
}

/// The aggregation of a run of `plan` from its table and aggregates, holding at most
/// about `budget` bytes of rows: summaries (exact quantiles from the values of one group
/// of columns at a time while a column fits, else the sketches'), exceedances (from the
/// aggregates' counts), paired differences (exact where the report's rows fit, else from
/// sketches in one pass in instance order) and sensitivities (from the report's rows, else
/// one output column at a time). Pure: nothing is integrated or written.
pub fn derive<'a>(
    cfg: &'a Config,
    sw: &'a SweepConfig,
    plan: &'a Plan,
    table: &TableSource,
    aggs: &Aggregates,
    budget: u64,
) -> Result<Derived<'a>> {
    use super::budget::ROW_OVERHEAD_BYTES as OVH;
    let rows = aggs.rows();
    let complete = rows == plan.len();
    let layout = table.layout()?;
    let mut methods = Vec::new();
    if let Some(m) = crate::sweep::identity::MetricStorage::of(sw.output.metric_precision) {
        methods.push(format!("The table's {}.", m.note));
    }
    let names = crate::sim::metric_names_cached();
    let per_row = |cols: usize| rows.max(1) * (OVH + 8 * cols as u64);
    let kept = layout.kept().to_vec();
    let mut by_col = exact_summaries(plan, table, &kept, (rows, budget), &mut methods)?;
    let mut summaries = Vec::new();
    for (s, sa) in aggs.scenarios.iter().enumerate() {
        let _ = s;
        for (j, &k) in kept.iter().enumerate() {
            summaries.push(match by_col.remove(&(sa.name.clone(), k)) {
                Some(m) => m,
                None => sketched_summary(&sa.name, &names[k], sa.diverged, &sa.metrics[j]),
            });
        }
    }
    // The rows the report, the paired differences and the sensitivities read.
    let needed = std::sync::Arc::new(columns::needed(cfg, sw, &layout));
    let mut records = None;
    if per_row(needed.kept().len()) <= budget {
        records = table.read_reserved(&needed, rows)?;
        if records.is_none() && !methods.contains(&refused_note(rows)) {
            methods.push(refused_note(rows));
        }
    }
    let rows_loaded = records.is_some();
    let records = if let Some(r) = records {
        check_count(table, r.len(), rows)?;
        r
    } else {
        methods.push(format!(
            "The rows the report tabulates ({} instances × {} columns ≈ {} bytes) do not fit the \
             memory budget of {budget} bytes (`--memory`): paired differences are summarised in \
             one pass over the report metrics' columns in instance order, quantiles from \
             mergeable sketches ({}); sensitivities are computed one output column at a time; \
             histograms and the per-instance tables are left out. The table itself is complete \
             (read it with polars or DuckDB, or run `ridesweep report DIR --memory BYTES` with more).",
            rows,
            needed.kept().len(),
            per_row(needed.kept().len()),
            crate::stats::sketch::error_statement()
        ));
        Vec::new()
    };
    if rows_loaded {
        summaries.extend(paired_summaries(plan, sw, &records));
    } else {
        summaries.extend(paired_sketched(plan, sw, table)?);
    }
    let sens = if rows_loaded {
        sensitivity(plan, sw, &records, complete)
    } else {
        sensitivity_by_output(plan, sw, table, (rows, budget), complete, &mut methods)?
    };
    Ok(Derived {
        cfg,
        sw,
        plan,
        records,
        rows_loaded,
        rows,
        diverged: aggs.diverged(),
        methods,
        summaries,
        exceedances: exceedances_of(cfg, sw, aggs)?,
        sensitivity: sens,
        complete,
    })
}

/// The exact summaries of the columns `kept` (by scenario and metric index), a group of
/// columns at a time as many as fit `budget` for `rows` rows; none where not one column
/// fits or the memory is refused (the sketches answer, said in `methods`).
fn exact_summaries(
    plan: &Plan,
    table: &TableSource,
    kept: &[usize],
    (rows, budget): (u64, u64),
    methods: &mut Vec<String>,
) -> Result<std::collections::HashMap<(String, usize), MetricSummary>> {
    use super::budget::ROW_OVERHEAD_BYTES as OVH;
    let names = crate::sim::metric_names_cached();
    let fit = (budget / rows.max(1)).saturating_sub(OVH) / 8;
    let mut by_col = std::collections::HashMap::new();
    if fit < 1 {
        methods.push(format!(
            "Quantiles from the mergeable sketches ({}): one column's values ({} bytes) do not \
             fit the memory budget of {budget} bytes (`--memory`). Counts, means, extremes and \
             exceedances are exact; standard deviations merged (to rounding).",
            crate::stats::sketch::error_statement(),
            rows.max(1) * (OVH + 8)
        ));
        return Ok(by_col);
    }
    for group in kept.chunks(fit as usize) {
        let l = std::sync::Arc::new(columns::Layout::of_indices(group.to_vec()));
        // Memory refused: this group's quantiles (and the rest's) from the sketches.
        let Some(recs) = table.read_reserved(&l, rows)? else {
            methods.push(refused_note(rows));
            break;
        };
        check_count(table, recs.len(), rows)?;
        for m in metric_summaries_of(plan, &recs, group) {
            let k = names.iter().position(|n| *n == m.name).expect("a metric");
            by_col.insert((m.scenario.clone(), k), m);
        }
    }
    Ok(by_col)
}

/// What the report says where the allocator refused the rows that the budget allowed.
fn refused_note(rows: u64) -> String {
    format!(
        "The memory for {rows} rows was refused by the system (a limit below the budget: \
         pass a smaller `--memory`); the statistics that needed them come from the sketches."
    )
}

/// Bytes one row read for a sensitivity holds besides [`ROW_OVERHEAD_BYTES`]: its one
/// output value, and the output, its tuple and the parameters' vector again as the
/// estimators' inputs (8 B, 16 B and a 24-byte vector with 8 B per swept parameter).
///
/// [`ROW_OVERHEAD_BYTES`]: super::budget::ROW_OVERHEAD_BYTES
const SENS_ROW_BYTES: u64 = 8 + 8 + 16 + 24;

/// The sensitivities of a table whose report rows do not fit the budget, read one output
/// column at a time (the parameters are in every row): each output's rows are read and
/// analysed alone while they fit `budget`; an output that does not is named in a note and
/// in `methods`. Rows in the order [`sensitivity`] gives them (scenario, output, parameter).
fn sensitivity_by_output(
    plan: &Plan,
    sw: &SweepConfig,
    table: &TableSource,
    (rows, budget): (u64, u64),
    complete: bool,
    methods: &mut Vec<String>,
) -> Result<Sensitivity> {
    use super::budget::ROW_OVERHEAD_BYTES as OVH;
    if plan.dims.is_empty() || sw.sensitivity.outputs.is_empty() {
        return Ok(sensitivity(plan, sw, &[], complete));
    }
    let need = rows.max(1) * (OVH + SENS_ROW_BYTES + 8 * plan.dims.len() as u64);
    if need > budget {
        let why = format!(
            "sensitivities not computed: the rows of one output ({rows} instances × the {} \
             swept parameters ≈ {need} bytes) do not fit the memory budget of {budget} bytes \
             (`--memory`)",
            plan.dims.len()
        );
        methods.push(format!("{why}."));
        return Ok(Sensitivity {
            rows: Vec::new(),
            notes: vec![why],
        });
    }
    let names = crate::sim::metric_names_cached();
    let mut out = Sensitivity::default();
    for o in &sw.sensitivity.outputs {
        let k = names.iter().position(|n| n == o).expect("validated metric");
        let keep = std::sync::Arc::new(columns::Layout::of_indices(vec![k]));
        // Memory refused by the system: this output's sensitivities left out, said so.
        let Some(recs) = table.read_reserved(&keep, rows)? else {
            let why = format!(
                "sensitivities of `{o}` not computed. {}",
                refused_note(rows)
            );
            methods.push(why.clone());
            out.notes.push(why);
            continue;
        };
        check_count(table, recs.len(), rows)?;
        let mut one = sw.clone();
        one.sensitivity.outputs = vec![o.clone()];
        let s = sensitivity(plan, &one, &recs, complete);
        out.rows.extend(s.rows);
        for n in s.notes {
            if !out.notes.contains(&n) {
                out.notes.push(n);
            }
        }
    }
    // Scenario-major as in the single pass (the sort is stable: parameters keep their order).
    let pos = |r: &super::sensitivity::SensRow| {
        (
            plan.scenarios.iter().position(|s| s.name == r.scenario),
            sw.sensitivity.outputs.iter().position(|o| *o == r.output),
        )
    };
    out.rows.sort_by_key(pos);
    Ok(out)
}

/// Refuses a table that holds another number of rows than its aggregates (and manifest)
/// count: rows lost or added after the run.
fn check_count(table: &TableSource, found: usize, rows: u64) -> Result<()> {
    if found as u64 == rows {
        return Ok(());
    }
    Err(Error::Input {
        file: table.path(),
        line: None,
        message: format!("holds {found} instances, its manifest {rows}"),
    })
}

/// Derives and writes the statistics of a complete folder from its instance table and
/// aggregates, then its manifest (the report is written after, by `crate::report`).
#[allow(clippy::too_many_arguments)]
pub fn finish(
    dir: &Path,
    cfg: &Config,
    sw: &SweepConfig,
    plan: &Plan,
    table: &TableSource,
    aggs: &Aggregates,
    info: &FinishInfo,
    budget: u64,
) -> Result<()> {
    let d = derive(cfg, sw, plan, table, aggs, budget)?;
    write_atomic(
        &dir.join("diverged.csv"),
        diverged_csv(table, aggs)?.as_bytes(),
    )?;
    write_atomic(&dir.join("summary.csv"), summary_csv(&d, aggs).as_bytes())?;
    write_atomic(&dir.join("sensitivity.csv"), sensitivity_csv(&d).as_bytes())?;
    let diverged = aggs.diverged();
    let here = aggs.rows();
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
            here,
            ok: here - diverged,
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
        metric_storage: crate::sweep::identity::MetricStorage::of(sw.output.metric_precision),
        config: cfg.clone(),
    };
    let text = serde_json::to_string_pretty(&manifest).map_err(|e| Error::Other(e.to_string()))?;
    write_atomic(&dir.join("manifest.json"), text.as_bytes())
}
