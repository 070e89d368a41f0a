//! Running a sweep (or one shard of it) through a backend, batch by batch, so that an
//! interrupted run can be continued without recomputing what was finished.
//!
//! Folder layout while running: `run.json` (identity), `parts/part-NNNNNN.csv` (the rows
//! of batch N of this shard, each written atomically: a part file exists only complete),
//! `journal.jsonl` (one line per finished batch: timing and counts, for the manifest).
//! When all batches are done the parts are joined into `instances.csv`, the statistics
//! are derived from it, `manifest.json` is written last, and the parts go (the report
//! follows, from `crate::report`, called by the run command).

use std::collections::HashMap;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;

use super::config::SweepConfig;
use super::fsio::{create_dir, write_atomic};
use super::identity::{read_identity, write_identity, RunIdentity, RUN_FILE};
use super::output::{finish, FinishInfo};
use super::plan::Plan;
use super::shard::Shard;
use super::table::{header, row};
use crate::config::Config;
use crate::error::{Error, Result};
use crate::model::ControlParams;
use crate::sim::{metric_names, Backend, InstanceOutcome, InstanceParams, Scenario};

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

/// Checks the output folder and claims it for this run (writes `run.json`).
/// Refuses, touching nothing, a folder that holds another run, or this run without
/// `--resume`, or files that are not a ridesweep run.
fn claim(dir: &Path, id: &RunIdentity, resume: bool) -> Result<()> {
    let refuse = |msg: String| {
        Err(Error::Other(format!(
            "{}: {msg}; nothing was overwritten",
            dir.display()
        )))
    };
    match read_identity(dir)? {
        Some(old) => {
            if old.config_hash != id.config_hash || old.shard != id.shard {
                return refuse(format!(
                    "holds another run (config hash {}, shard {}) than this one (config hash {}, \
                     shard {}); choose another --out",
                    old.config_hash, old.shard, id.config_hash, id.shard
                ));
            }
            if !resume {
                return refuse(
                    "already holds this run; pass --resume to continue or re-derive it, or \
                     choose another --out"
                        .into(),
                );
            }
            // The report settings may have changed (they are not in the hash).
            write_identity(dir, id)
        }
        None => {
            if dir.exists() {
                let entries = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
                if entries.count() > 0 {
                    return refuse(format!(
                        "is not empty and holds no ridesweep run ({RUN_FILE} missing)"
                    ));
                }
            }
            create_dir(dir)?;
            write_identity(dir, id)
        }
    }
}

/// Refuses a time step beyond the RK4 limit of any controller setting of the shard,
/// naming an instance that has it. Settings are checked once each (in parallel).
fn check_stability(scn: &Scenario, plan: &Plan, sw: &SweepConfig, instances: &[u64]) -> Result<()> {
    let mut distinct: HashMap<Vec<u64>, (u64, ControlParams)> = HashMap::new();
    for &i in instances {
        let c = plan.params(sw, i).control;
        let key: Vec<u64> = [c.tau, c.force_limit, if c.active { 1.0 } else { 0.0 }]
            .iter()
            .chain(&c.gamma)
            .chain(&c.alpha)
            .chain(&c.x_ref)
            .chain(&c.v_ref)
            .map(|x| x.to_bits())
            .collect();
        distinct.entry(key).or_insert((i, c));
    }
    let mut settings: Vec<(u64, ControlParams)> = distinct.into_values().collect();
    settings.sort_by_key(|(i, _)| *i);
    settings
        .par_iter()
        .map(|(i, c)| {
            scn.check_step(c).map_err(|e| {
                let (p, s) = plan.split(*i);
                Error::Other(format!(
                    "instance {i} (point {p}, scenario `{}`, γ = {:?}, α = {:?}, τ = {} s): {e}",
                    plan.scenarios[s].name, c.gamma, c.alpha, c.tau
                ))
            })
        })
        .collect::<Result<Vec<()>>>()
        .map(|_| ())
}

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
    let instances = opts.shard.instances(plan.len());
    check_stability(&scn, &plan, sw, &instances)?;
    let id = RunIdentity::new(cfg, sw, opts.shard, plan.len())?;
    let dir = &opts.out;
    claim(dir, &id, opts.resume)?;
    let table = dir.join("instances.csv");
    let journal_path = dir.join("journal.jsonl");
    let batches: Vec<&[u64]> = instances.chunks(sw.batch).collect();
    let (mut computed, mut resumed) = (0, 0);
    if !table.exists() {
        create_dir(&dir.join("parts"))?;
        let pb = progress_bar(instances.len() as u64, opts.progress);
        let max = backend.max_batch(&scn).max(1);
        for (k, idx) in batches.iter().enumerate() {
            let path = part_path(dir, k);
            if path.exists() {
                resumed += 1;
                pb.inc(idx.len() as u64);
                continue;
            }
            let t0 = Instant::now();
            let mut text = String::new();
            let mut diverged = 0;
            for sub in idx.chunks(max) {
                let params: Vec<InstanceParams> = sub.iter().map(|&i| plan.params(sw, i)).collect();
                let base = pb.position();
                let steps = scn.steps.max(1);
                let len = sub.len() as u64;
                let report = |done: u64| pb.set_position(base + (done / steps).min(len));
                let out = backend.run_batch(&scn, &params, &report)?;
                check_outcomes(&scn, &params, sub, &out)?;
                for (&i, o) in sub.iter().zip(&out) {
                    diverged += o.metrics.is_err() as u64;
                    text.push_str(&row(&plan, sw, i, o));
                    text.push('\n');
                }
                pb.set_position(base + len);
            }
            write_atomic(&path, text.as_bytes())?;
            let line = serde_json::json!({
                "batch": k,
                "first": idx[0],
                "instances": idx.len(),
                "diverged": diverged,
                "seconds": t0.elapsed().as_secs_f64(),
            });
            // The journal is advisory (timings); the part file is what counts as done.
            let mut j = std::fs::OpenOptions::new()
                .create(true)
                .append(true)
                .open(&journal_path)
                .map_err(|e| Error::io(&journal_path, e))?;
            writeln!(j, "{line}").map_err(|e| Error::io(&journal_path, e))?;
            computed += 1;
        }
        pb.finish_and_clear();
        let mut all = header();
        all.push('\n');
        for (k, idx) in batches.iter().enumerate() {
            let path = part_path(dir, k);
            let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
            if text.lines().count() != idx.len() {
                return Err(Error::Input {
                    file: path,
                    line: None,
                    message: format!(
                        "holds {} rows, expected {}",
                        text.lines().count(),
                        idx.len()
                    ),
                });
            }
            all.push_str(&text);
        }
        write_atomic(&table, all.as_bytes())?;
    } else {
        resumed = batches.len();
    }
    let records = super::table::read_table(&table)?;
    let compute_s = read_journal_seconds(&journal_path);
    let info = FinishInfo {
        shards: vec![opts.shard],
        backends: vec![backend.info()],
        wall_s: started.elapsed().as_secs_f64(),
        compute_s,
        batches_computed: computed,
        batches_resumed: resumed,
        total_instances: plan.len(),
    };
    let diverged = records.iter().filter(|r| r.metrics.is_none()).count() as u64;
    finish(dir, cfg, sw, &plan, &records, &info)?;
    // The table holds everything the parts did; they would only double the folder.
    let _ = std::fs::remove_dir_all(dir.join("parts"));
    Ok(RunReport {
        instances: records.len() as u64,
        diverged,
        computed_batches: computed,
        resumed_batches: resumed,
    })
}

/// Sum of the `seconds` of the journal's lines (0 if it is missing or unreadable).
pub fn read_journal_seconds(path: &Path) -> f64 {
    std::fs::read_to_string(path)
        .unwrap_or_default()
        .lines()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .filter_map(|v| v["seconds"].as_f64())
        .sum()
}
