//! Running a sweep (or one shard of it) through a backend, batch by batch, so that an
//! interrupted run can be continued without recomputing what was finished.
//!
//! Folder layout while running: `run.json` (identity), `parts/part-NNNNNN.csv` or
//! `.parquet` (`[sweep.output] format`; the rows of batch N of this shard, each written
//! atomically: a part file exists only complete) and `parts/part-NNNNNN.agg.json` (its
//! mergeable statistics, `sweep::aggregate`), `journal.jsonl` (one line per finished
//! batch: timing and counts, for the manifest). When all batches are done the parts'
//! statistics are merged into `aggregates.json`; a CSV run's parts are joined into
//! `instances.csv`; a Parquet run's part files are hard-linked (not copied) into
//! `instances.publishing/`, renamed to `instances/` in one step (so that `instances/` is
//! never a part of the table: see [`Parts::publish_parquet`]), which pandas, polars and
//! DuckDB read as one dataset — joining them would copy the table for no reader's benefit.
//! The statistics are derived (`output::finish`), `manifest.json` written last, and
//! `parts/` goes (the report follows, from `crate::report`, called by the run command).

use std::collections::{HashMap, HashSet};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;

use super::lock::{FolderLock, LOCK_FILE};
use crate::config::Config;
use crate::error::{Error, Result};
use crate::model::{ControlParams, PassiveScales};
use crate::sim::{metric_names, Backend, BackendInfo, InstanceOutcome, InstanceParams, Scenario};
use crate::sweep::config::{SweepConfig, TableFormat};
use crate::sweep::fsio::{create_dir, write_atomic, write_atomic_with};
use crate::sweep::identity::{
    differing_keys, identity_key, read_identity, write_identity, RunIdentity, RUN_FILE,
};
use crate::sweep::planning::columns::Layout;
use crate::sweep::planning::plan::Plan;
use crate::sweep::results::aggregate::{Aggregates, Aggregator, AGG_FILE};
use crate::sweep::results::output::{finish, FinishInfo};
use crate::sweep::shard::{Shard, ShardBatches};
use crate::sweep::tables::parquet_table::{identity_metadata, PartWriter};
use crate::sweep::tables::table::{header_of, row_of};
use crate::sweep::tables::table_source::{parquet_files, TableSource, CSV_FILE, PARQUET_DIR};

/// How to run.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Output folder.
    pub out: PathBuf,
    /// Which shard.
    pub shard: Shard,
    /// Continue a run found in `out` instead of refusing to touch it.
    pub resume: bool,
    /// Show a progress bar (only drawn when stderr is a terminal).
    pub progress: bool,
    /// Memory budget of the statistics, bytes (`--memory`; None: `budget::default_bytes`).
    pub memory: Option<u64>,
}

/// What a finished run reports back.
#[derive(Clone, Debug, PartialEq)]
pub struct RunReport {
    /// Instances in this folder.
    pub instances: u64,
    /// Of those, diverged.
    pub diverged: u64,
    /// Batches computed now.
    pub computed_batches: usize,
    /// Batches taken over from an interrupted run.
    pub resumed_batches: usize,
}

/// Checks the output folder and claims it for this run: takes its lock (held until the
/// returned guard drops) and writes `run.json`. Refuses, touching nothing, a folder that
/// holds another run (naming the settings that differ), or this run without `--resume`,
/// or this run computed by another backend, or files that are not a ridesweep run; a
/// folder in use by another command is refused by the lock. Returns the lock and the
/// identity in force (a resumed run keeps its batch size).
fn claim(
    dir: &Path,
    id: &RunIdentity,
    resume: bool,
    backend: &BackendInfo,
) -> Result<(FolderLock, RunIdentity)> {
    let refuse = |msg: String| {
        Err(Error::Other(format!(
            "{}: {msg}; nothing was overwritten",
            dir.display()
        )))
    };
    if dir.exists() && !dir.join(RUN_FILE).exists() {
        let entries = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
        if entries
            .filter_map(|e| e.ok())
            .any(|e| e.file_name() != LOCK_FILE)
        {
            return refuse(format!(
                "is not empty and holds no ridesweep run ({RUN_FILE} missing)"
            ));
        }
    }
    create_dir(dir)?;
    let lock = FolderLock::acquire(dir)?;
    let in_force = match read_identity(dir)? {
        Some(old) => {
            if let Some(why) = not_resumable(&old, id, resume, backend) {
                return refuse(why);
            }
            // The report settings may have changed (they are not in the hash); the batch
            // size and backend stay those the run started with.
            RunIdentity {
                batch: old.batch,
                backend: old.backend.clone().or_else(|| Some(backend.clone())),
                ..id.clone()
            }
        }
        None => RunIdentity {
            backend: Some(backend.clone()),
            ..id.clone()
        },
    };
    write_identity(dir, &in_force)?;
    Ok((lock, in_force))
}

/// Why the run `old` found in a folder cannot be continued by this one (`id`, `resume`,
/// `backend`), or None when it can.
fn not_resumable(
    old: &RunIdentity,
    id: &RunIdentity,
    resume: bool,
    backend: &BackendInfo,
) -> Option<String> {
    if old.config_hash != id.config_hash || old.shard != id.shard {
        let mut what = Vec::new();
        if old.shard != id.shard {
            what.push(format!("shard {} there, {} here", old.shard, id.shard));
        }
        if old.config_hash != id.config_hash {
            let keys = differences(old, id);
            what.push(if keys.is_empty() {
                format!(
                    "config hash {} there, {} here",
                    old.config_hash, id.config_hash
                )
            } else {
                format!("different settings: {}", keys.join(", "))
            });
        }
        return Some(format!(
            "holds another run ({}); choose another --out",
            what.join("; ")
        ));
    }
    if !resume {
        return Some(
            "already holds this run; pass --resume to continue or re-derive it, or choose \
             another --out"
                .into(),
        );
    }
    match &old.backend {
        Some(b) if b.kind != backend.kind => Some(format!(
            "its batches were computed by the {} backend ({}), this command uses the {} \
             backend ({}); resume with --backend {}, so that the table is not a mix of both",
            b.kind, b.device, backend.kind, backend.device, b.kind
        )),
        _ => None,
    }
}

/// The dotted keys whose settings differ between two runs' identities; a measured profile
/// whose contents changed under the same path is named as such.
pub(crate) fn differences(old: &RunIdentity, id: &RunIdentity) -> Vec<String> {
    let mut keys = match (old.config(), id.config()) {
        (Ok(a), Ok(b)) => match (&a.sweep, &b.sweep) {
            (Some(sa), Some(sb)) => differing_keys(
                &with_output(identity_key(&a, sa)),
                &with_output(identity_key(&b, sb)),
            ),
            _ => Vec::new(),
        },
        _ => Vec::new(),
    };
    if old.profile != id.profile {
        keys.retain(|k| k != "road.profile");
        keys.push("road.profile (the file's contents changed)".into());
    }
    keys
}

/// An identity key with `sweep.output` present (empty where the run sets nothing there:
/// see `identity::table_key`), so that a difference there is named by its setting.
fn with_output(mut key: serde_json::Value) -> serde_json::Value {
    if let Some(sweep) = key["sweep"].as_object_mut() {
        sweep
            .entry("output")
            .or_insert_with(|| serde_json::json!({}));
    }
    key
}

/// Refuses a time step beyond the RK4 limit of any controller setting of the shard, on
/// the car its passive factors make (`[sweep.params]` `*_scale`), saying how many instances
/// break it, the first of them (with its factors, by name), and the range of the sampled
/// gains among them. Settings are checked once each (in parallel).
fn check_stability(scn: &Scenario, plan: &Plan, sw: &SweepConfig, instances: &[u64]) -> Result<()> {
    // Per distinct setting: its first instance, the setting and how many instances have it.
    let mut distinct: HashMap<Vec<u64>, (u64, ControlParams, u64, PassiveScales)> = HashMap::new();
    for &i in instances {
        let p = plan.params(sw, i)?;
        let c = p.control;
        let key: Vec<u64> = [c.tau, c.force_limit, if c.active { 1.0 } else { 0.0 }]
            .iter()
            .chain(&c.gamma)
            .chain(&c.alpha)
            .chain(&c.x_ref)
            .chain(&c.v_ref)
            .map(|x| x.to_bits())
            .chain(p.passive.key())
            .collect();
        distinct.entry(key).or_insert((i, c, 0, p.passive)).2 += 1;
    }
    let mut with_scales: Vec<(u64, ControlParams, u64, PassiveScales)> =
        distinct.into_values().collect();
    with_scales.sort_by_key(|(i, ..)| *i);
    let scales_of = |i: u64| {
        with_scales
            .iter()
            .find(|s| s.0 == i)
            .map_or(PassiveScales::UNIT, |s| s.3)
    };
    let settings: Vec<(u64, ControlParams, u64)> =
        with_scales.iter().map(|s| (s.0, s.1, s.2)).collect();
    // A setting outside a controller's range (a sampled τ of 0) is said as such, with its
    // key, before the step limits are computed from it.
    for (i, c, n) in &settings {
        c.check()
            .map_err(|e| about(e, format!("instance {i} ({n} instances with its setting)")))?;
    }
    let failures: Vec<(u64, ControlParams, u64, Error)> = settings
        .par_iter()
        .filter_map(|(i, c, n)| {
            scn.scaled_for(&scales_of(*i))
                .check_step(c)
                .err()
                .map(|e| (*i, *c, *n, e))
        })
        .collect();
    let Some((i, c, _, e)) = failures.iter().min_by_key(|f| f.0) else {
        return Ok(());
    };
    let (p, s) = plan.split(*i);
    let describe = |c: &ControlParams| {
        let ctl = if c.active {
            format!(
                "sliding-mode, Γ = {}, α = {}, τ = {} s",
                crate::sweep::units::triple(&c.gamma, "1/s"),
                crate::sweep::units::triple(&c.alpha, "1/s"),
                crate::sweep::number::fmt(c.tau)
            )
        } else {
            "passive".to_string()
        };
        // The factors that made this car, by their `[sweep.params]` names.
        let s = scales_of(*i);
        let scaled: Vec<String> = PassiveScales::NAMES
            .iter()
            .zip(s.values())
            .filter(|(_, x)| *x != 1.0)
            .map(|(n, x)| format!("sweep.params.{n} = {}", crate::sweep::number::fmt(x)))
            .collect();
        if scaled.is_empty() {
            ctl
        } else {
            format!("{ctl}, on the car of {}", scaled.join(", "))
        }
    };
    let broken: u64 = failures.iter().map(|f| f.2).sum();
    let mut msg = format!(
        "{broken} of {} instances break the RK4 step limit; the first is instance {i} (point \
         {p}, scenario `{}`, {})",
        instances.len(),
        plan.scenarios[s].name,
        describe(c)
    );
    let active: Vec<&ControlParams> = failures.iter().map(|f| &f.1).filter(|c| c.active).collect();
    if active.len() > 1 {
        let range = |f: &dyn Fn(&ControlParams) -> f64| {
            let v = active.iter().map(|c| f(c));
            let lo = v.clone().fold(f64::INFINITY, f64::min);
            let hi = v.fold(f64::NEG_INFINITY, f64::max);
            use crate::sweep::number::fmt;
            format!("[{}, {}]", fmt(lo), fmt(hi))
        };
        let g = |k: usize| range(&move |c: &ControlParams| c.gamma[k]);
        // Γ swept as one value sets all three: its range is said once.
        let gammas = if g(0) == g(1) && g(1) == g(2) {
            format!("Γ1 = Γ2 = Γ3 ∈ {} 1/s", g(0))
        } else {
            format!("Γ1 ∈ {} 1/s, Γ2 ∈ {}, Γ3 ∈ {}", g(0), g(1), g(2))
        };
        msg.push_str(&format!(
            "; among those, {gammas}, τ ∈ {} s",
            range(&|c: &ControlParams| c.tau)
        ));
    }
    Err(Error::Other(format!("{msg}: {e}")))
}

/// `e` said of `what` (an instance, a speed), keeping the key of a parameter error so that
/// the caller can name the config file and line that set it.
fn about(e: Error, what: String) -> Error {
    match e {
        Error::InvalidParameter { key, message } => Error::InvalidParameter {
            key,
            message: format!("{what}: {message}"),
        },
        other => Error::Other(format!("{what}: {other}")),
    }
}

/// Refuses a shard whose slowest instance would have an empty evaluation window (the
/// metrics start is latest at the lowest speed), naming it; warns when it is short.
/// `warned`: whether the short-window warning was printed already (checked per batch, a
/// huge shard would print it once per batch otherwise).
fn check_window(
    scn: &Scenario,
    plan: &Plan,
    sw: &SweepConfig,
    instances: &[u64],
    warned: &mut bool,
) -> Result<()> {
    let mut slowest: Option<(u64, f64)> = None;
    let mut fastest: Option<(u64, f64)> = None;
    for &i in instances {
        let speed = plan.params(sw, i)?.speed;
        if slowest.is_none_or(|(_, s)| speed < s) {
            slowest = Some((i, speed));
        }
        if fastest.is_none_or(|(_, s)| speed > s) {
            fastest = Some((i, speed));
        }
    }
    let mut warnings = Vec::new();
    if let Some((i, speed)) = slowest {
        scn.check_window(speed)
            .map_err(|e| about(e, format!("instance {i} (the slowest, {speed} m/s)")))?;
        warnings.extend(scn.short_window_warning(speed));
    }
    // The road grid grows with the speed: its size is checked before any is allocated.
    if let Some((i, speed)) = fastest {
        scn.check_road(speed)
            .map_err(|e| about(e, format!("instance {i} (the fastest, {speed} m/s)")))?;
        warnings.extend(scn.road_resolution_warning(speed));
    }
    if !*warned {
        for w in &warnings {
            eprintln!("{w}");
        }
    }
    *warned |= !warnings.is_empty();
    Ok(())
}

/// Shards of at most this many instances are checked whole (time step limit, evaluation
/// window, every sampled value) before the first batch runs, so that an error comes before
/// anything is computed; larger shards are checked batch by batch as the batches are
/// planned (the same checks and messages, per batch), so that a shard of 10⁷ instances
/// neither waits for nor holds a pass over all of them first.
pub const PREFLIGHT_INSTANCES: usize = 1 << 20;

fn part_name(k: usize, format: TableFormat) -> String {
    format!("part-{k:06}.{}", format.name())
}

fn part_path(dir: &Path, k: usize, format: TableFormat) -> PathBuf {
    dir.join("parts").join(part_name(k, format))
}

fn agg_path(dir: &Path, k: usize) -> PathBuf {
    dir.join("parts").join(format!("part-{k:06}.agg.json"))
}

/// Instances the synthetic backend (or any) is handed at a time at most: the outcomes of
/// a sub-batch (443 metrics, 3.5 kB each) are in memory together, so 8192 of them ≈ 30 MB
/// whatever a backend's own `max_batch` (a GPU backend's is its own: it sizes its buffers).
const MAX_SUB_BATCH_ROWS: usize = 1 << 13;

/// Checks a backend's answer for one batch: one outcome per instance, in order, with the
/// right parameters, all steps taken (a cut-short GPU kernel must not pass as a result)
/// and one value per metric column.
fn check_outcomes(
    scn: &Scenario,
    batch: &[InstanceParams],
    idx: &[u64],
    out: &[InstanceOutcome],
) -> Result<()> {
    if out.len() != batch.len() {
        return Err(Error::Other(format!(
            "backend returned {} outcomes for a batch of {}",
            out.len(),
            batch.len()
        )));
    }
    let n_metrics = metric_names().len();
    for ((o, p), i) in out.iter().zip(batch).zip(idx) {
        if o.params != *p {
            return Err(Error::Other(format!(
                "backend returned the outcome of other parameters for instance {i}"
            )));
        }
        if let Ok(m) = &o.metrics {
            if o.steps_taken != scn.steps {
                return Err(Error::Other(format!(
                    "instance {i}: backend took {} of {} steps without reporting a divergence \
                     (a cut-short kernel?); refusing its metrics",
                    o.steps_taken, scn.steps
                )));
            }
            if m.len() != n_metrics {
                return Err(Error::Other(format!(
                    "instance {i}: backend returned {} metrics, expected {n_metrics}",
                    m.len()
                )));
            }
        }
    }
    Ok(())
}

fn progress_bar(total: u64, show: bool) -> ProgressBar {
    if !show || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    pb.set_style(
        ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {pos}/{len} instances  {per_sec}  ETA {eta}",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    pb
}

/// Runs the sweep `sw` of `cfg` (validated) through `backend` into `opts.out`.
pub fn run_sweep(
    cfg: &Config,
    sw: &SweepConfig,
    backend: &dyn Backend,
    opts: &RunOptions,
) -> Result<RunReport> {
    let started = Instant::now();
    let plan = Plan::new(cfg, sw)?;
    let scn = Scenario::new(cfg.clone())?;
    let mut ctx = Batches {
        scn: &scn,
        plan: &plan,
        sw,
        preflight: opts.shard.count(plan.len()) <= PREFLIGHT_INSTANCES as u64,
        warned: false,
    };
    ctx.check_before_claim(opts.shard)?;
    let id = RunIdentity::new(cfg, sw, opts.shard, plan.len())?;
    let dir = &opts.out;
    let (_lock, id) = claim(dir, &id, opts.resume, &backend.info())?;
    let layout = crate::sweep::planning::columns::layout(cfg, sw)?;
    let format = sw.output.format;
    let agg = Aggregator::new(cfg, sw, &plan, layout.clone());
    // One batch's indices at a time, made when needed (a shard of 10⁷ instances is never
    // listed whole).
    let batches = opts.shard.batches(plan.len(), id.batch.max(1));
    let parts = Parts {
        dir,
        id: &id,
        precision: sw.output.metric_precision,
        format,
        layout: &layout,
        agg: &agg,
        metadata: identity_metadata(&id),
        kept: (0..crate::sim::metric_count())
            .map(|k| layout.position(k).is_some())
            .collect(),
    };
    parts.take_back_unpublished(&batches)?;
    let (work, table, aggs) = match TableSource::of_run(dir)? {
        Some(table) => parts.rederive(&plan, &batches, table)?,
        None => {
            let n = opts.shard.count(plan.len());
            let work = ctx.compute(backend, &parts, &batches, progress_bar(n, opts.progress))?;
            let aggs = parts.merged(&batches)?;
            // The aggregates go first: a folder whose table is published has them (the
            // parts' f64 statistics, not a recount of a table stored as f32).
            publish_fault::step("aggregates.json")?;
            write_atomic(&dir.join(AGG_FILE), aggs.to_json().as_bytes())?;
            let table = parts.publish(&batches)?;
            (work, table, aggs)
        }
    };
    let info = FinishInfo {
        shards: vec![opts.shard],
        backends: vec![backend.info()],
        wall_s: started.elapsed().as_secs_f64(),
        compute_s: work.seconds,
        instances_computed: work.instances,
        batches_computed: work.computed,
        batches_resumed: work.resumed,
        total_instances: plan.len(),
    };
    let budget = crate::sweep::results::budget::resolve(opts.memory);
    publish_fault::step("summary and manifest")?;
    finish(dir, cfg, sw, &plan, &table, &aggs, &info, budget)?;
    // The table holds everything the parts did; they would only double the folder.
    publish_fault::step("parts/ removed")?;
    let _ = std::fs::remove_dir_all(dir.join("parts"));
    Ok(RunReport {
        instances: aggs.rows(),
        diverged: aggs.diverged(),
        computed_batches: work.computed,
        resumed_batches: work.resumed,
    })
}

/// The aggregates of a finished table, read row by row (a folder written before the
/// aggregates were kept).
pub fn aggregate_table(agg: &Aggregator, plan: &Plan, table: &TableSource) -> Result<Aggregates> {
    let mut a = agg.empty();
    let all = table.layout()?;
    table.for_each(&all, &mut |r| {
        let s = plan.split(r.index).1;
        agg.add(
            &mut a,
            s,
            r.metrics
                .as_ref()
                .map(|m| m as &crate::sweep::results::summary::MetricRow),
        );
        Ok(())
    })?;
    Ok(a)
}

/// Where and how a shard's parts are written.
struct Parts<'a> {
    dir: &'a Path,
    /// The run's identity (each Parquet part's footer must carry its hash and shard).
    id: &'a RunIdentity,
    /// How the metric columns are stored.
    precision: crate::sweep::config::MetricPrecision,
    format: TableFormat,
    layout: &'a std::sync::Arc<Layout>,
    agg: &'a Aggregator,
    /// The run's identity, in every Parquet part's footer.
    metadata: Vec<(String, String)>,
    /// Which metric columns the table keeps (`metric_names()` order), for the backend.
    kept: Vec<bool>,
}

impl Parts<'_> {
    /// The merge of every part's aggregates.
    fn merged(&self, batches: &ShardBatches) -> Result<Aggregates> {
        let mut all = self.agg.empty();
        for k in 0..batches.len() {
            all.merge(&Aggregates::read(
                &agg_path(self.dir, k),
                &self.agg.empty(),
            )?)?;
        }
        Ok(all)
    }

    /// The finished table from the parts: CSV joined into `instances.csv` (atomically),
    /// Parquet parts published as `instances/` ([`Self::publish_parquet`]).
    fn publish(&self, batches: &ShardBatches) -> Result<TableSource> {
        match self.format {
            TableFormat::Csv => {
                let table = self.dir.join(CSV_FILE);
                publish_fault::step("instances.csv")?;
                join_parts(self.dir, &table, batches, self.layout)?;
                Ok(TableSource::Csv(table))
            }
            TableFormat::Parquet => self.publish_parquet(batches),
        }
    }

    /// `instances/` made whole in one step: the parts are hard-linked (copied where links
    /// fail) into [`STAGING_DIR`], which is then renamed to `instances/`. A crash at any
    /// point leaves either no `instances/` (the next `--resume` publishes again from
    /// `parts/`, which is untouched) or the whole table; never a part of it. An empty
    /// shard's table is one part of no rows, so that it has its columns and is a dataset.
    fn publish_parquet(&self, batches: &ShardBatches) -> Result<TableSource> {
        let (folder, staging) = (self.dir.join(PARQUET_DIR), self.dir.join(STAGING_DIR));
        // Links of an interrupted publish to parts/, which is whole until the table is.
        if staging.exists() {
            std::fs::remove_dir_all(&staging).map_err(|e| Error::io(&staging, e))?;
        }
        publish_fault::step("staging folder")?;
        create_dir(&staging)?;
        if batches.is_empty() {
            publish_fault::step("the empty part")?;
            let to = staging.join(part_name(0, self.format));
            write_atomic_with(&to, |tmp| {
                PartWriter::create(tmp, self.layout, &self.metadata, self.precision)?.finish()
            })?;
        }
        for k in 0..batches.len() {
            publish_fault::step("a part linked")?;
            let from = part_path(self.dir, k, self.format);
            let to = staging.join(part_name(k, self.format));
            if std::fs::hard_link(&from, &to).is_err() {
                std::fs::copy(&from, &to)
                    .and_then(|_| std::fs::File::open(&to)?.sync_all())
                    .map_err(|e| Error::io(&to, e))?;
            }
        }
        publish_fault::step("staging synced")?;
        sync_dir(&staging);
        publish_fault::step("staging renamed to instances/")?;
        std::fs::rename(&staging, &folder).map_err(|e| Error::io(&folder, e))?;
        sync_dir(self.dir);
        Ok(TableSource::Parquet(parquet_files(&folder)?))
    }

    /// A finished table found in the folder, re-derived: checked to be this run's (footers,
    /// precision, each instance once: `table_check`), with its aggregates (else those of
    /// its parts, else counted again from the table: a folder of an earlier version).
    fn rederive(
        &self,
        plan: &Plan,
        batches: &ShardBatches,
        table: TableSource,
    ) -> Result<(Work, TableSource, Aggregates)> {
        let shards = folder_shards(self.dir, self.id);
        let exp = crate::sweep::tables::table_check::Expected {
            id: self.id,
            shards: &shards,
            precision: self.precision,
        };
        crate::sweep::tables::table_check::check_table(&table, &exp)?;
        let aggs = match Aggregates::read(&self.dir.join(AGG_FILE), &self.agg.empty()) {
            Ok(a) => a,
            Err(_) => match self.merged(batches) {
                Ok(a) => a,
                Err(_) => aggregate_table(self.agg, plan, &table)?,
            },
        };
        let here: u64 = shards.iter().map(|s| s.count(plan.len())).sum();
        if aggs.rows() != here {
            return Err(Error::Input {
                file: self.dir.join(AGG_FILE),
                line: None,
                message: format!(
                    "counts {} instances, the table {here}: not this table's; nothing was changed",
                    aggs.rows()
                ),
            });
        }
        let work = Work {
            resumed: batches.len(),
            ..Work::default()
        };
        Ok((work, table, aggs))
    }

    /// An `instances/` that is not a whole table in a folder without a manifest: what a
    /// publish of an earlier version left when it was killed between two of its renames
    /// (it moved the parts in one by one), or a kill right after it made the folder. Its
    /// parts are moved back into `parts/` (where they are checked like any other, and the
    /// missing ones computed), so that the table is completed, never finished as it is.
    fn take_back_unpublished(&self, batches: &ShardBatches) -> Result<()> {
        let folder = self.dir.join(PARQUET_DIR);
        if self.format != TableFormat::Parquet
            || !folder.is_dir()
            || self.dir.join("manifest.json").exists()
        {
            return Ok(());
        }
        let mut names = dir_names(&folder)?;
        names.sort();
        let whole: Vec<String> = (0..batches.len().max(1))
            .map(|k| part_name(k, self.format))
            .collect();
        if names == whole {
            return Ok(());
        }
        let refuse = |what: String| {
            Err(Error::Other(format!(
                "{}: {what}; nothing was changed",
                folder.display()
            )))
        };
        if let Some(odd) = names.iter().find(|n| !whole.contains(n)) {
            return refuse(format!(
                "an unfinished table holding `{odd}`, which is not a part of this run"
            ));
        }
        let parts = self.dir.join("parts");
        create_dir(&parts)?;
        for name in &names {
            let (from, to) = (folder.join(name), parts.join(name));
            if !to.exists() {
                std::fs::rename(&from, &to).map_err(|e| Error::io(&from, e))?;
            } else if same_inode(&from, &to) {
                std::fs::remove_file(&from).map_err(|e| Error::io(&from, e))?;
            } else {
                return refuse(format!(
                    "`{name}` is there and in parts/ as two different files"
                ));
            }
        }
        std::fs::remove_dir(&folder).map_err(|e| Error::io(&folder, e))?;
        eprintln!(
            "{}: an interrupted publish left {} of the table's {} parts there; moved back \
             into parts/, the run goes on from there",
            folder.display(),
            names.len(),
            whole.len()
        );
        Ok(())
    }
}

/// Where a Parquet table is assembled before it is renamed to `instances/` in one step.
pub const STAGING_DIR: &str = "instances.publishing";

/// The names in folder `dir`.
fn dir_names(dir: &Path) -> Result<Vec<String>> {
    std::fs::read_dir(dir)
        .map_err(|e| Error::io(dir, e))?
        .map(|e| {
            e.map(|e| e.file_name().to_string_lossy().into_owned())
                .map_err(|e| Error::io(dir, e))
        })
        .collect()
}

/// Whether two paths are one file (two hard links of it).
fn same_inode(a: &Path, b: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(x), Ok(y)) => (x.dev(), x.ino()) == (y.dev(), y.ino()),
        _ => false,
    }
}

/// Makes a folder's entries durable (best effort: a folder that cannot be opened is left).
fn sync_dir(dir: &Path) {
    if let Ok(d) = std::fs::File::open(dir) {
        let _ = d.sync_all();
    }
}

/// The shards a finished folder holds: its manifest's (all of them after a merge), else
/// its own.
fn folder_shards(dir: &Path, id: &RunIdentity) -> Vec<Shard> {
    #[derive(serde::Deserialize)]
    struct M {
        shards: Vec<Shard>,
    }
    std::fs::read_to_string(dir.join("manifest.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<M>(&t).ok())
        .map(|m| m.shards)
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| vec![id.shard])
}

/// A test hook: an injected I/O error at step N of the publish (counted from 0 on this
/// thread from when it is armed), so that the crash-consistency of the publish can be
/// tested at every step without timing a kill. `RIDESWEEP_PUBLISH_ABORT_AT=N` aborts the
/// process there instead (SIGABRT: nothing is cleaned up, as after a kill -9).
#[doc(hidden)]
pub mod publish_fault {
    use std::cell::Cell;

    thread_local! {
        static ARMED: Cell<Option<usize>> = const { Cell::new(None) };
        static STEP: Cell<usize> = const { Cell::new(0) };
    }

    /// Arms the fault at step `n` of this thread's publishes (None: disarmed).
    pub fn arm(n: Option<usize>) {
        ARMED.with(|a| a.set(n));
        STEP.with(|s| s.set(0));
    }

    /// Step `what` of the publish: the injected error, or the abort, where armed there.
    pub fn step(what: &str) -> crate::error::Result<()> {
        let n = STEP.with(|s| {
            let n = s.get();
            s.set(n + 1);
            n
        });
        let abort_at = std::env::var("RIDESWEEP_PUBLISH_ABORT_AT").ok();
        if abort_at.and_then(|v| v.parse::<usize>().ok()) == Some(n) {
            eprintln!("publish step {n} ({what}): aborting (RIDESWEEP_PUBLISH_ABORT_AT)");
            std::process::abort();
        }
        if ARMED.with(|a| a.get()) == Some(n) {
            return Err(crate::error::Error::Other(format!(
                "injected fault at publish step {n} ({what})"
            )));
        }
        Ok(())
    }
}

/// What this command computed: batches computed and taken over, the instances it
/// computed and their backend time, s (an earlier, interrupted command's batches and time
/// are not this run's timings).
#[derive(Clone, Copy, Debug, Default)]
struct Work {
    computed: usize,
    resumed: usize,
    instances: u64,
    seconds: f64,
}

/// A shard's batches and what checking them needs.
struct Batches<'a> {
    scn: &'a Scenario,
    plan: &'a Plan,
    sw: &'a SweepConfig,
    /// Whether the whole shard is checked before the folder is claimed.
    preflight: bool,
    /// Whether a window or road warning was printed already.
    warned: bool,
}

impl Batches<'_> {
    /// The checks made before the folder is touched: the road grid at the fastest speed
    /// the sweep can sample (always: nothing is allocated or locked before it), and for a
    /// small enough shard the step limit and window of every instance.
    fn check_before_claim(&mut self, shard: Shard) -> Result<()> {
        if let Some(v) = fastest_speed(self.scn, self.sw) {
            self.scn
                .check_road(v)
                .map_err(|e| about(e, format!("the fastest speed sampled, {v} m/s")))?;
        }
        if self.preflight {
            let instances = shard.instances(self.plan.len());
            check_stability(self.scn, self.plan, self.sw, &instances)?;
            check_window(self.scn, self.plan, self.sw, &instances, &mut self.warned)?;
        }
        Ok(())
    }

    /// Computes every batch without a part file into `dir/parts/`, journaling each.
    fn compute(
        &mut self,
        backend: &dyn Backend,
        parts: &Parts,
        batches: &ShardBatches,
        pb: ProgressBar,
    ) -> Result<Work> {
        let dir = parts.dir;
        create_dir(&dir.join("parts"))?;
        // The folder is listed once: a shard of 10⁷ one-instance batches is not 10⁷ stats.
        let done = verify_parts(parts, batches)?;
        let journal_path = dir.join("journal.jsonl");
        let max = backend.max_batch(self.scn).clamp(1, MAX_SUB_BATCH_ROWS);
        let mut work = Work::default();
        for k in 0..batches.len() {
            let idx = batches.get(k);
            if done.contains(&k) {
                work.resumed += 1;
                pb.inc(idx.len() as u64);
                continue;
            }
            if !self.preflight {
                check_stability(self.scn, self.plan, self.sw, &idx)?;
                check_window(self.scn, self.plan, self.sw, &idx, &mut self.warned)?;
            }
            let t0 = Instant::now();
            let (aggs, diverged) = self.run_batch(backend, parts, k, &idx, max, &pb)?;
            write_atomic(&agg_path(dir, k), aggs.to_json().as_bytes())?;
            let seconds = t0.elapsed().as_secs_f64();
            let line = serde_json::json!({
                "batch": k,
                "first": idx[0],
                "instances": idx.len(),
                "diverged": diverged,
                "seconds": seconds,
                "backend": backend.info().kind,
            });
            // The journal is advisory; the part file is what counts as done.
            let mut j = std::fs::OpenOptions::new()
                .create(true)
                .append(true)
                .open(&journal_path)
                .map_err(|e| Error::io(&journal_path, e))?;
            writeln!(j, "{line}").map_err(|e| Error::io(&journal_path, e))?;
            work.computed += 1;
            work.instances += idx.len() as u64;
            work.seconds += seconds;
        }
        pb.finish_and_clear();
        Ok(work)
    }

    /// One batch through the backend in sub-batches of at most `max`, its rows written
    /// into part `k` as they come (atomically: the part exists only complete): its
    /// aggregates and how many of its instances diverged.
    fn run_batch(
        &self,
        backend: &dyn Backend,
        parts: &Parts,
        k: usize,
        idx: &[u64],
        max: usize,
        pb: &ProgressBar,
    ) -> Result<(Aggregates, u64)> {
        let (scn, plan, sw) = (self.scn, self.plan, self.sw);
        let mut aggs = parts.agg.empty();
        let mut diverged = 0;
        let path = part_path(parts.dir, k, parts.format);
        write_atomic_with(&path, |tmp| {
            let mut csv = None;
            let mut pq = None;
            match parts.format {
                TableFormat::Csv => {
                    let f = std::fs::File::create(tmp).map_err(|e| Error::io(tmp, e))?;
                    csv = Some(std::io::BufWriter::new(f));
                }
                TableFormat::Parquet => {
                    pq = Some(PartWriter::create(
                        tmp,
                        parts.layout,
                        &parts.metadata,
                        self.sw.output.metric_precision,
                    )?);
                }
            }
            for sub in idx.chunks(max) {
                let params = sub
                    .iter()
                    .map(|&i| plan.params(sw, i))
                    .collect::<Result<Vec<InstanceParams>>>()?;
                let base = pb.position();
                let steps = scn.steps.max(1);
                let len = sub.len() as u64;
                let report = |done: u64| pb.set_position(base + (done / steps).min(len));
                let out = backend.run_batch_kept(scn, &params, &report, &parts.kept)?;
                check_outcomes(scn, &params, sub, &out)?;
                for (&i, o) in sub.iter().zip(&out) {
                    diverged += o.metrics.is_err() as u64;
                    let m = o.metrics.as_ref().ok();
                    parts.agg.add(
                        &mut aggs,
                        plan.split(i).1,
                        m.map(|v| v as &crate::sweep::results::summary::MetricRow),
                    );
                    if let Some(w) = csv.as_mut() {
                        let line = row_of(plan, sw, i, o, parts.layout)?;
                        w.write_all(line.as_bytes())
                            .and_then(|()| w.write_all(b"\n"))
                            .map_err(|e| Error::io(tmp, e))?;
                    }
                }
                if let Some(w) = pq.as_mut() {
                    w.write(plan, sw, sub, &out)?;
                }
                pb.set_position(base + len);
            }
            if let Some(w) = csv {
                w.into_inner()
                    .map_err(|e| Error::io(tmp, e.into_error()))?
                    .sync_all()
                    .map_err(|e| Error::io(tmp, e))?;
            }
            if let Some(w) = pq {
                w.finish()?;
            }
            Ok(())
        })?;
        Ok((aggs, diverged))
    }
}

/// The fastest speed the sweep can sample, m/s, where its parameter has an upper end (a
/// normal distribution has none: its instances are checked batch by batch).
fn fastest_speed(scn: &Scenario, sw: &SweepConfig) -> Option<f64> {
    use crate::sweep::config::ParamSpec;
    let base = scn.config.simulation.speed_mps;
    match sw.params.0.get("speed") {
        None => Some(base),
        Some(ParamSpec::Fixed(v)) => Some(*v),
        Some(ParamSpec::Uniform { hi, .. } | ParamSpec::LogUniform { hi, .. }) => Some(*hi),
        Some(ParamSpec::List(v)) => v.iter().copied().reduce(f64::max),
        Some(_) => None,
    }
}

/// The parts joined into the table one at a time, each streamed through a buffer (never a
/// whole part in memory: a part of 2²⁰ rows of every column is 9 GB), its rows counted
/// as they pass.
fn join_parts(dir: &Path, table: &Path, batches: &ShardBatches, layout: &Layout) -> Result<()> {
    use std::io::BufRead;
    write_atomic_with(table, |tmp| {
        let file = std::fs::File::create(tmp).map_err(|e| Error::io(tmp, e))?;
        let mut out = std::io::BufWriter::with_capacity(1 << 20, file);
        writeln!(out, "{}", header_of(layout)).map_err(|e| Error::io(tmp, e))?;
        for k in 0..batches.len() {
            let path = part_path(dir, k, TableFormat::Csv);
            let f = std::fs::File::open(&path).map_err(|e| Error::io(&path, e))?;
            let mut r = std::io::BufReader::with_capacity(1 << 20, f);
            let expected = batches.get(k).len();
            let mut rows = 0usize;
            loop {
                let buf = r.fill_buf().map_err(|e| Error::io(&path, e))?;
                if buf.is_empty() {
                    break;
                }
                rows += buf.iter().filter(|&&b| b == b'\n').count();
                out.write_all(buf).map_err(|e| Error::io(tmp, e))?;
                let n = buf.len();
                r.consume(n);
            }
            if rows != expected {
                return Err(Error::Input {
                    file: path,
                    line: None,
                    message: format!("holds {rows} rows, expected {expected}"),
                });
            }
        }
        out.into_inner()
            .map_err(|e| Error::io(tmp, e.into_error()))?
            .sync_all()
            .map_err(|e| Error::io(tmp, e))
    })
}

/// Why a finished part file cannot be used, if it cannot: its rows must be those of its
/// batch — one complete, parseable row per instance, in order. Streamed twice (rows and
/// the last newline counted, then every row parsed): a part is never in memory whole.
fn part_problem(path: &Path, idx: &[u64], layout: &std::sync::Arc<Layout>) -> Option<String> {
    use std::io::BufRead;
    let open = || std::fs::File::open(path).map(|f| std::io::BufReader::with_capacity(1 << 20, f));
    let mut r = match open() {
        Ok(r) => r,
        Err(e) => return Some(e.to_string()),
    };
    let (mut rows, mut last) = (0usize, b'\n');
    let mut any = false;
    loop {
        let buf = match r.fill_buf() {
            Ok(b) => b,
            Err(e) => return Some(e.to_string()),
        };
        if buf.is_empty() {
            break;
        }
        any = true;
        rows += buf.iter().filter(|&&b| b == b'\n').count();
        last = buf[buf.len() - 1];
        let n = buf.len();
        r.consume(n);
    }
    // A last line without its newline is a row too.
    let lines = rows + (any && last != b'\n') as usize;
    if lines != idx.len() {
        return Some(format!("holds {lines} rows, expected {}", idx.len()));
    }
    if last != b'\n' {
        return Some("its last row is cut short".into());
    }
    let r = match open() {
        Ok(r) => r,
        Err(e) => return Some(e.to_string()),
    };
    for (k, (line, &i)) in r.lines().zip(idx).enumerate() {
        let Ok(line) = line else {
            return Some("is not UTF-8 text".into());
        };
        match crate::sweep::tables::table::parse_row_of(path, k + 1, &line, layout, layout) {
            Err(e) => return Some(e.to_string()),
            Ok(rec) if rec.index != i => {
                return Some(format!(
                    "row {} is instance {}, expected instance {i}",
                    k + 1,
                    rec.index
                ))
            }
            Ok(_) => {}
        }
    }
    None
}

/// Why a finished Parquet part cannot be used, if it cannot: it must open (a torn file
/// has no footer), hold this run's columns and one row per instance of its batch, in
/// order.
fn parquet_part_problem(path: &Path, idx: &[u64], parts: &Parts) -> Option<String> {
    match crate::sweep::tables::parquet_table::parquet_layout(path) {
        Err(e) => return Some(e.to_string()),
        Ok(l) if l != **parts.layout => {
            return Some("keeps other metric columns than this run".into())
        }
        Ok(_) => {}
    }
    // A part of another run (copied in by hand) or of other column types is not this
    // run's, whatever its rows' indices.
    let exp = crate::sweep::tables::table_check::Expected {
        id: parts.id,
        shards: &[parts.id.shard],
        precision: parts.precision,
    };
    if let Err(e) = crate::sweep::tables::table_check::check_footer(path, &exp, parts.id.shard) {
        return Some(e.to_string());
    }
    let mut k = 0usize;
    let none = std::sync::Arc::new(Layout::of_indices(Vec::new()));
    let read = crate::sweep::tables::parquet_table::for_each_record(path, &none, &mut |r| {
        if idx.get(k) != Some(&r.index) {
            return Err(Error::Other(format!(
                "row {} is instance {}, expected instance {}",
                k + 1,
                r.index,
                idx.get(k).map_or("none".to_string(), |i| i.to_string())
            )));
        }
        k += 1;
        Ok(())
    });
    match read {
        Err(e) => Some(e.to_string()),
        Ok(n) if n as usize != idx.len() => Some(format!("holds {n} rows, expected {}", idx.len())),
        Ok(_) => None,
    }
}

/// Checks every finished part file when a run starts (before any batch is computed), so
/// that a damaged one is found at once: it is removed, said so, and its batch recomputed.
/// A part counts as finished with its aggregates file beside it (written after it); a
/// part without one, or with one that is not this run's, is redone too.
/// Returns the batches whose part files are good. `parts/` is listed once (a stat per
/// batch took minutes for 10⁷ one-instance batches before anything was written).
fn verify_parts(parts: &Parts, batches: &ShardBatches) -> Result<HashSet<usize>> {
    let dir = parts.dir;
    let folder = dir.join("parts");
    let ext = format!(".{}", parts.format.name());
    let mut done = HashSet::new();
    for entry in std::fs::read_dir(&folder).map_err(|e| Error::io(&folder, e))? {
        let entry = entry.map_err(|e| Error::io(&folder, e))?;
        let name = entry.file_name();
        let Some(k) = name
            .to_str()
            .and_then(|n| {
                n.strip_prefix("part-")?
                    .strip_suffix(ext.as_str())?
                    .parse::<usize>()
                    .ok()
            })
            .filter(|&k| k < batches.len() && name.to_str() == Some(&part_name(k, parts.format)))
        else {
            continue;
        };
        let path = part_path(dir, k, parts.format);
        let idx = batches.get(k);
        let problem = match parts.format {
            TableFormat::Csv => part_problem(&path, &idx, parts.layout),
            TableFormat::Parquet => parquet_part_problem(&path, &idx, parts),
        };
        let problem =
            problem.or_else(
                || match Aggregates::read(&agg_path(dir, k), &parts.agg.empty()) {
                    Ok(a) if a.rows() == idx.len() as u64 => None,
                    Ok(a) => Some(format!(
                        "its aggregates count {} instances, not {}",
                        a.rows(),
                        idx.len()
                    )),
                    Err(e) => Some(format!("its aggregates are missing or unreadable ({e})")),
                },
            );
        match problem {
            None => {
                done.insert(k);
            }
            Some(p) => {
                eprintln!(
                    "{}: {p}; removing it, batch {k} (instances {}…{}) is computed again",
                    path.display(),
                    idx[0],
                    idx[idx.len() - 1]
                );
                std::fs::remove_file(&path).map_err(|e| Error::io(&path, e))?;
                let _ = std::fs::remove_file(agg_path(dir, k));
            }
        }
    }
    Ok(done)
}
