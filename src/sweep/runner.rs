//! Running a sweep (or one shard of it) through a backend, batch by batch, so that an
//! interrupted run can be continued without recomputing what was finished.
//!
//! Folder layout while running: `run.json` (identity), `parts/part-NNNNNN.csv` (the rows
//! of batch N of this shard, each written atomically: a part file exists only complete),
//! `journal.jsonl` (one line per finished batch: timing and counts, for the manifest).
//! When all batches are done the parts are joined into `instances.csv`, the statistics
//! are derived from it, `manifest.json` is written last, and the parts go (the report
//! follows, from `crate::report`, called by the run command).

use std::collections::{HashMap, HashSet};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;

use super::config::SweepConfig;
use super::fsio::{create_dir, write_atomic, write_atomic_with};
use super::identity::{
    differing_keys, identity_key, read_identity, write_identity, RunIdentity, RUN_FILE,
};
use super::lock::{FolderLock, LOCK_FILE};
use super::output::{finish, FinishInfo};
use super::plan::Plan;
use super::shard::{Shard, ShardBatches};
use super::table::{header, row};
use crate::config::Config;
use crate::error::{Error, Result};
use crate::model::{ControlParams, PassiveScales};
use crate::sim::{metric_names, Backend, BackendInfo, InstanceOutcome, InstanceParams, Scenario};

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
fn differences(old: &RunIdentity, id: &RunIdentity) -> Vec<String> {
    let mut keys = match (old.config(), id.config()) {
        (Ok(a), Ok(b)) => match (&a.sweep, &b.sweep) {
            (Some(sa), Some(sb)) => differing_keys(&identity_key(&a, sa), &identity_key(&b, sb)),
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

fn part_path(dir: &Path, k: usize) -> PathBuf {
    dir.join("parts").join(format!("part-{k:06}.csv"))
}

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
    let table = dir.join("instances.csv");
    // One batch's indices at a time, made when needed (a shard of 10⁷ instances is never
    // listed whole).
    let batches = opts.shard.batches(plan.len(), id.batch.max(1));
    let work = if table.exists() {
        Work {
            resumed: batches.len(),
            ..Work::default()
        }
    } else {
        let n = opts.shard.count(plan.len());
        let work = ctx.compute(backend, dir, &batches, progress_bar(n, opts.progress))?;
        join_parts(dir, &table, &batches)?;
        work
    };
    let records = super::table::read_table(&table)?;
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
    let diverged = records.iter().filter(|r| r.metrics.is_none()).count() as u64;
    finish(dir, cfg, sw, &plan, &records, &info)?;
    // The table holds everything the parts did; they would only double the folder.
    let _ = std::fs::remove_dir_all(dir.join("parts"));
    Ok(RunReport {
        instances: records.len() as u64,
        diverged,
        computed_batches: work.computed,
        resumed_batches: work.resumed,
    })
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
        dir: &Path,
        batches: &ShardBatches,
        pb: ProgressBar,
    ) -> Result<Work> {
        create_dir(&dir.join("parts"))?;
        // The folder is listed once: a shard of 10⁷ one-instance batches is not 10⁷ stats.
        let done = verify_parts(dir, batches)?;
        let journal_path = dir.join("journal.jsonl");
        let max = backend.max_batch(self.scn).max(1);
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
            let (text, diverged) = self.run_batch(backend, &idx, max, &pb)?;
            write_atomic(&part_path(dir, k), text.as_bytes())?;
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

    /// One batch through the backend in sub-batches of at most `max`: its rows and how
    /// many of them diverged.
    fn run_batch(
        &self,
        backend: &dyn Backend,
        idx: &[u64],
        max: usize,
        pb: &ProgressBar,
    ) -> Result<(String, u64)> {
        let (scn, plan, sw) = (self.scn, self.plan, self.sw);
        let mut text = String::new();
        let mut diverged = 0;
        for sub in idx.chunks(max) {
            let params = sub
                .iter()
                .map(|&i| plan.params(sw, i))
                .collect::<Result<Vec<InstanceParams>>>()?;
            let base = pb.position();
            let steps = scn.steps.max(1);
            let len = sub.len() as u64;
            let report = |done: u64| pb.set_position(base + (done / steps).min(len));
            let out = backend.run_batch(scn, &params, &report)?;
            check_outcomes(scn, &params, sub, &out)?;
            for (&i, o) in sub.iter().zip(&out) {
                diverged += o.metrics.is_err() as u64;
                text.push_str(&row(plan, sw, i, o)?);
                text.push('\n');
            }
            pb.set_position(base + len);
        }
        Ok((text, diverged))
    }
}

/// The fastest speed the sweep can sample, m/s, where its parameter has an upper end (a
/// normal distribution has none: its instances are checked batch by batch).
fn fastest_speed(scn: &Scenario, sw: &SweepConfig) -> Option<f64> {
    use super::config::ParamSpec;
    let base = scn.config.simulation.speed_mps;
    match sw.params.0.get("speed") {
        None => Some(base),
        Some(ParamSpec::Fixed(v)) => Some(*v),
        Some(ParamSpec::Uniform { hi, .. } | ParamSpec::LogUniform { hi, .. }) => Some(*hi),
        Some(ParamSpec::List(v)) => v.iter().copied().reduce(f64::max),
        Some(_) => None,
    }
}

/// The parts joined into the table one at a time (never the whole table in memory).
fn join_parts(dir: &Path, table: &Path, batches: &ShardBatches) -> Result<()> {
    write_atomic_with(table, |tmp| {
        let file = std::fs::File::create(tmp).map_err(|e| Error::io(tmp, e))?;
        let mut out = std::io::BufWriter::new(file);
        writeln!(out, "{}", header()).map_err(|e| Error::io(tmp, e))?;
        for k in 0..batches.len() {
            let path = part_path(dir, k);
            let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
            let expected = batches.get(k).len();
            if text.lines().count() != expected {
                return Err(Error::Input {
                    file: path,
                    line: None,
                    message: format!("holds {} rows, expected {expected}", text.lines().count()),
                });
            }
            out.write_all(text.as_bytes())
                .map_err(|e| Error::io(tmp, e))?;
        }
        out.flush().map_err(|e| Error::io(tmp, e))
    })
}

/// Why a finished part file cannot be used, if it cannot: its rows must be those of its
/// batch — one complete, parseable row per instance, in order.
fn part_problem(path: &Path, text: &str, idx: &[u64]) -> Option<String> {
    let lines: Vec<&str> = text.lines().collect();
    if lines.len() != idx.len() {
        return Some(format!(
            "holds {} rows, expected {}",
            lines.len(),
            idx.len()
        ));
    }
    if !text.ends_with('\n') {
        return Some("its last row is cut short".into());
    }
    for (k, (line, &i)) in lines.iter().zip(idx).enumerate() {
        match super::table::parse_row(path, k + 1, line) {
            Err(e) => return Some(e.to_string()),
            Ok(r) if r.index != i => {
                return Some(format!(
                    "row {} is instance {}, expected instance {i}",
                    k + 1,
                    r.index
                ))
            }
            Ok(_) => {}
        }
    }
    None
}

/// Checks every finished part file when a run starts (before any batch is computed), so
/// that a damaged one is found at once: it is removed, said so, and its batch recomputed.
/// Returns the batches whose part files are good. `parts/` is listed once (a stat per
/// batch took minutes for 10⁷ one-instance batches before anything was written).
fn verify_parts(dir: &Path, batches: &ShardBatches) -> Result<HashSet<usize>> {
    let parts = dir.join("parts");
    let mut done = HashSet::new();
    for entry in std::fs::read_dir(&parts).map_err(|e| Error::io(&parts, e))? {
        let entry = entry.map_err(|e| Error::io(&parts, e))?;
        let name = entry.file_name();
        let Some(k) = name
            .to_str()
            .and_then(|n| {
                n.strip_prefix("part-")?
                    .strip_suffix(".csv")?
                    .parse::<usize>()
                    .ok()
            })
            .filter(|&k| k < batches.len() && name.to_str() == Some(&format!("part-{k:06}.csv")))
        else {
            continue;
        };
        let path = part_path(dir, k);
        let idx = batches.get(k);
        let text = std::fs::read(&path).map_err(|e| Error::io(&path, e))?;
        let problem = match String::from_utf8(text) {
            Ok(t) => part_problem(&path, &t, &idx),
            Err(_) => Some("is not UTF-8 text".into()),
        };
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
            }
        }
    }
    Ok(done)
}
