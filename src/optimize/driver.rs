//! `ridesweep optimize`: the output folder (claimed, locked, identified like `run`'s), the
//! main search, the out-of-sample check, the fronts, and the files written from them.

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::config::optimize::ConstraintSpec;
use crate::error::{Error, Result};
use crate::sim::{Backend, BackendInfo, Scenario};
use crate::sweep::fsio::{claim_output_dir, write_atomic};
use crate::sweep::identity::differing_keys;
use crate::sweep::lock::FolderLock;

use super::ask_tell::Settings;
use super::check::{check, Checked};
use super::evaluate::{out_of_sample_seed, Problem};
use super::front::FrontSpec;
use super::history::{self, Evaluated};
use super::search::{best, binding, chosen, search, Chosen, PassiveCache, SearchSpec, Work};
use super::validate::Loaded;

/// Options of one `optimize` command.
#[derive(Clone, Debug)]
pub struct Options {
    /// Output folder.
    pub out: PathBuf,
    /// Continue the search recorded in `out`.
    pub resume: bool,
    /// Show progress bars.
    pub progress: bool,
    /// ε-constraint fronts.
    pub fronts: Vec<FrontSpec>,
}

/// The identity of an optimisation folder (`optimize.json`).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Identity {
    /// Folder layout version.
    pub layout: u32,
    /// Hash of the config (all of it: model, roads, `[sweep]`, `[optimize]`).
    pub config_hash: String,
    /// Backend kind that computed the recorded evaluations.
    pub backend: String,
    /// The config as JSON (for naming what changed).
    pub config: serde_json::Value,
}

/// Name of the identity file.
pub const IDENTITY_FILE: &str = "optimize.json";

/// One front point's outcome.
#[derive(Clone, Debug)]
pub struct FrontPoint {
    /// Its limit.
    pub limit: f64,
    /// Its constraints (the stepped one set to `limit`).
    pub constraints: Vec<ConstraintSpec>,
    /// Its search's rows.
    pub rows: Vec<Evaluated>,
    /// Its best (feasible on the estimates), if any.
    pub best: Option<Evaluated>,
    /// The candidate that stands for the point: its best, else its least-infeasible one
    /// (None only if no candidate was simulated without diverging).
    pub chosen: Option<(Evaluated, Chosen)>,
    /// What binds when nothing is feasible.
    pub binding: Option<(String, usize, usize)>,
    /// The chosen candidate's out-of-sample check (feasible or not).
    pub check: Option<Checked>,
    /// The passive car on the same fresh roads, judged against THIS point's constraints
    /// (its limits differ from point to point).
    pub passive: Option<Checked>,
}

/// What a check fails: the constraints that do not hold (in the table's order), or
/// `divergence` if an instance diverged. Empty when feasible.
pub fn fails(constraints: &[ConstraintSpec], c: &Checked) -> Vec<String> {
    if c.judgement.diverged > 0 {
        return vec!["divergence".into()];
    }
    constraints
        .iter()
        .zip(&c.judgement.constraints)
        .filter(|(_, v)| !v.holds)
        .map(|(k, _)| k.name.clone())
        .collect()
}

/// `feasible`, or `infeasible (binds: travel, road_holding)`.
pub fn status_of(binds: &[String]) -> String {
    if binds.is_empty() {
        "feasible".into()
    } else {
        format!("infeasible (binds: {})", binds.join(", "))
    }
}

impl FrontPoint {
    /// Its chosen candidate holds every constraint out of sample.
    pub fn feasible(&self) -> bool {
        self.check.as_ref().is_some_and(|c| c.judgement.feasible())
    }

    /// What its chosen candidate fails out of sample: the constraints that do not hold (in
    /// the table's order), `divergence` if an instance diverged, `stability` if no candidate
    /// was simulated without diverging. Empty when feasible.
    pub fn binds(&self) -> Vec<String> {
        match &self.check {
            None => vec![self.binding.as_ref().map_or("stability".to_string(), |b| {
                b.0.split(' ').next().unwrap_or("stability").to_string()
            })],
            Some(c) => fails(&self.constraints, c),
        }
    }

    /// `feasible`, or `infeasible (binds: travel, road_holding)`.
    pub fn status(&self) -> String {
        if self.feasible() {
            "feasible".into()
        } else {
            status_of(&self.binds())
        }
    }

    /// The passive car's status against this point's constraints (None: not checked).
    pub fn passive_status(&self) -> Option<String> {
        self.passive
            .as_ref()
            .map(|c| status_of(&fails(&self.constraints, c)))
    }
}

/// One front.
#[derive(Clone, Debug)]
pub struct Front {
    /// The option.
    pub spec: FrontSpec,
    /// Its points.
    pub points: Vec<FrontPoint>,
    /// The passive car on the fronts' fresh roads (judged against the first point's
    /// constraints; each point holds its own judgement in [`FrontPoint::passive`]).
    pub passive: Option<Checked>,
}

/// Everything the command found.
#[derive(Clone, Debug)]
pub struct Results {
    /// The main search's rows.
    pub rows: Vec<Evaluated>,
    /// Why the optimiser stopped early, if it did.
    pub terminated: Option<String>,
    /// The starting values.
    pub start: Vec<f64>,
    /// The best row (feasible on the estimates).
    pub best: Option<Evaluated>,
    /// What binds when nothing is feasible.
    pub binding: Option<(String, usize, usize)>,
    /// Out of sample: start, best (if any), passive.
    pub checks: Vec<Checked>,
    /// Fresh roads of that check.
    pub oos_roads: usize,
    /// The fronts.
    pub fronts: Vec<Front>,
    /// Fresh roads of the fronts' checks.
    pub front_oos_roads: usize,
    /// Work done by this command.
    pub work: Work,
    /// Wall time, s.
    pub wall_s: f64,
    /// The backend.
    pub backend: BackendInfo,
    /// The work of the earlier sessions that wrote this folder (from its manifest.json
    /// when resumed; oldest first), so that a resumed folder still reports what the
    /// search cost.
    pub earlier: Vec<serde_json::Value>,
    /// The folder's lock, held for as long as the results live: the caller writes
    /// best.toml, front.csv, the manifest and the report from them under it, so that a
    /// second `optimize --resume` cannot start in between.
    pub lock: Option<std::sync::Arc<FolderLock>>,
}

/// The earlier sessions of a folder being resumed: its manifest's own `earlier_sessions`
/// and the session that wrote it (commit, counts, timings). Empty without a manifest (a
/// search killed before it finished writes none).
fn earlier_sessions(out: &Path) -> Result<Vec<serde_json::Value>> {
    let path = out.join("manifest.json");
    if !path.exists() {
        return Ok(Vec::new());
    }
    let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    let m: serde_json::Value = serde_json::from_str(&text).map_err(|e| Error::Input {
        file: path.clone(),
        line: Some(e.line()),
        message: format!("not an optimisation manifest: {e}"),
    })?;
    let mut out: Vec<serde_json::Value> = m["earlier_sessions"]
        .as_array()
        .cloned()
        .unwrap_or_default();
    out.push(serde_json::json!({
        "git_commit": m["git_commit"],
        "counts": m["counts"],
        "timings": m["timings"],
    }));
    Ok(out)
}

fn identity_of(loaded: &Loaded, backend: &BackendInfo) -> Result<Identity> {
    let config = serde_json::to_value(&loaded.cfg)
        .map_err(|e| Error::Other(format!("config cannot be written as JSON: {e}")))?;
    Ok(Identity {
        layout: 1,
        config_hash: format!(
            "{:016x}",
            crate::sweep::fsio::fnv1a64(config.to_string().as_bytes())
        ),
        backend: backend.kind.clone(),
        config,
    })
}

/// The folder claim's refusal without its "or pass --force" hint: `optimize` has no
/// `--force` (a design folder is continued with `--resume` or written anew elsewhere).
fn without_force_hint(e: Error) -> Error {
    match e {
        Error::Other(m) => Error::Other(m.replace(", or pass --force to overwrite them", "")),
        other => other,
    }
}

/// Claims, locks and identifies `out`; returns the lock and whether a recorded search may
/// be continued.
fn open_folder(out: &Path, id: &Identity, resume: bool) -> Result<FolderLock> {
    claim_output_dir(out, "optimize", false).map_err(without_force_hint)?;
    let lock = FolderLock::acquire(out)?;
    let path = out.join(IDENTITY_FILE);
    if path.exists() {
        let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
        let old: Identity = serde_json::from_str(&text).map_err(|e| Error::Input {
            file: path.clone(),
            line: Some(e.line()),
            message: format!("not an optimisation identity: {e}"),
        })?;
        if !resume {
            return Err(Error::Other(format!(
                "{}: holds an optimisation already; nothing was overwritten: pass --resume to \
                 continue it, or choose another --out",
                out.display()
            )));
        }
        if old.config_hash != id.config_hash {
            let keys = differing_keys(&old.config, &id.config);
            return Err(Error::Other(format!(
                "{}: holds the optimisation of another configuration (differs in {}); \
                 nothing was overwritten: choose another --out",
                out.display(),
                if keys.is_empty() {
                    "its layout".to_string()
                } else {
                    keys.join(", ")
                }
            )));
        }
        if old.backend != id.backend {
            return Err(Error::Other(format!(
                "{}: its evaluations were computed by the {} backend; resume with --backend {} \
                 (mixing backends would mix f32 and f64 results)",
                out.display(),
                old.backend,
                old.backend
            )));
        }
    } else {
        let text =
            serde_json::to_string_pretty(id).map_err(|e| Error::Other(format!("identity: {e}")))?;
        write_atomic(&path, text.as_bytes())?;
    }
    Ok(lock)
}

/// front_history.csv: where the fronts' rows go, its header, and the rows it held.
struct FrontFiles<'a> {
    path: &'a Path,
    header: &'a str,
    prior: &'a [Evaluated],
}

impl FrontFiles<'_> {
    /// Writes `done` and the recorded rows of every label not in `done_labels` (points
    /// still to come, or of another `--front` list): a recorded row is never dropped
    /// before its point is searched again, so a resume refused at a later point (its
    /// rows of another list) loses nothing.
    fn write(&self, done: &[Evaluated], done_labels: &[String], n_cons: usize) -> Result<()> {
        let mut all = done.to_vec();
        all.extend(
            self.prior
                .iter()
                .filter(|e| !done_labels.contains(&e.search))
                .cloned(),
        );
        history::write(self.path, self.header, &all, n_cons)
    }
}

/// The fronts' searches: each point's search warm-started from the previous point's
/// chosen candidate (the first from `main_warm`), its recorded rows replayed (and checked:
/// `search::check_replay`), front_history.csv written after every generation.
fn search_fronts(
    problem: &Problem,
    backend: &dyn Backend,
    o: &Options,
    files: &FrontFiles,
    main_warm: &[f64],
    passive: &mut PassiveCache,
    work: &mut Work,
) -> Result<Vec<Front>> {
    let opt = problem.opt;
    let n_cons = opt.constraints.len();
    let unit_of = |values: &[f64]| -> Vec<f64> {
        values
            .iter()
            .enumerate()
            .map(|(j, &v)| problem.space.unit(j, v))
            .collect()
    };
    let mut fronts = Vec::new();
    let mut all_front_rows: Vec<Evaluated> = Vec::new();
    let mut done_labels: Vec<String> = Vec::new();
    for (fi, f) in o.fronts.iter().enumerate() {
        let mut points: Vec<FrontPoint> = Vec::new();
        for (k, limit) in f.limits().into_iter().enumerate() {
            let warm = points
                .last()
                .and_then(|p| p.chosen.as_ref())
                .map_or(main_warm.to_vec(), |(e, _)| e.values.clone());
            let cons = f.constraints_at(&opt.constraints, limit)?;
            let spec = SearchSpec {
                label: f.label(limit),
                constraints: cons.clone(),
                settings: Settings {
                    mean: unit_of(&warm),
                    sigma: opt.sigma0 / 2.0,
                    population: opt.population(),
                    seed: opt.seed as u64 + 1000 * (fi as u64 + 1) + k as u64,
                },
                generations: opt.front.generations,
                roads: vec![opt.roads_max()],
                hook: false,
                history: "front_history.csv".into(),
            };
            let mine: Vec<Evaluated> = files
                .prior
                .iter()
                .filter(|e| e.search == spec.label)
                .cloned()
                .collect();
            done_labels.push(spec.label.clone());
            let done_before = all_front_rows.clone();
            let evaluated_before = work.candidates;
            let (prows, _) = search(
                problem,
                backend,
                &spec,
                &mine,
                passive,
                work,
                o.progress,
                &mut |rows| {
                    let mut all = done_before.clone();
                    all.extend_from_slice(rows);
                    files.write(&all, &done_labels, n_cons)
                },
            )?;
            if o.progress && o.resume {
                eprintln!(
                    "{}: {} candidates, {} of them evaluated now",
                    spec.label,
                    prows.len(),
                    work.candidates - evaluated_before
                );
            }
            all_front_rows.extend(prows.iter().cloned());
            files.write(&all_front_rows, &done_labels, n_cons)?;
            points.push(front_point(&prows, limit, cons));
        }
        fronts.push(Front {
            spec: f.clone(),
            points,
            passive: None,
        });
    }
    Ok(fronts)
}

/// A front point from its search's rows (its check comes later, in one batch).
fn front_point(prows: &[Evaluated], limit: f64, cons: Vec<ConstraintSpec>) -> FrontPoint {
    let b = best(prows).cloned();
    let bind = if b.is_none() {
        binding(prows, &cons)
    } else {
        None
    };
    FrontPoint {
        limit,
        constraints: cons,
        rows: prows.to_vec(),
        best: b,
        chosen: chosen(prows).map(|(e, c)| (e.clone(), c)),
        binding: bind,
        check: None,
        passive: None,
    }
}

/// Runs the whole command into `o.out`.
pub fn optimize(loaded: &Loaded, backend: &dyn Backend, o: &Options) -> Result<Results> {
    let t0 = Instant::now();
    let in_cfg = |e| crate::config::load::in_config(&loaded.path, e);
    let scn = Scenario::new(loaded.cfg.clone()).map_err(in_cfg)?;
    let opt = &loaded.opt;
    let problem = Problem::new(&loaded.cfg, &loaded.sw, opt, &scn).map_err(in_cfg)?;
    super::front::check_fronts(&o.fronts, opt)?;
    let info = backend.info();
    let id = identity_of(loaded, &info)?;
    let lock = std::sync::Arc::new(open_folder(&o.out, &id, o.resume)?);

    let space = &problem.space;
    let units: Vec<&str> = space
        .names
        .iter()
        .map(|n| crate::sweep::config::param_unit(n))
        .collect();
    let header = history::header(&space.names, &units, &opt.constraints);
    let n_cons = opt.constraints.len();
    let d = space.dim();
    let hist_path = o.out.join("history.csv");
    let front_path = o.out.join("front_history.csv");
    let read_prior = |p: &Path| -> Result<Vec<Evaluated>> {
        if o.resume && p.exists() {
            history::read(p, &header, d, n_cons)
        } else {
            Ok(Vec::new())
        }
    };
    let prior = read_prior(&hist_path)?;
    let prior_front = read_prior(&front_path)?;
    let earlier = if o.resume {
        earlier_sessions(&o.out)?
    } else {
        Vec::new()
    };
    if o.progress && o.resume {
        eprintln!(
            "resume: replaying {} recorded candidates of history.csv and {} of \
             front_history.csv (a recorded generation is not simulated again)",
            prior.len(),
            prior_front.len()
        );
    }

    let start = space.start_values(&problem.base);
    let unit_of = |values: &[f64]| -> Vec<f64> {
        values
            .iter()
            .enumerate()
            .map(|(j, &v)| space.unit(j, v))
            .collect()
    };
    let lambda = opt.population();
    let main = SearchSpec {
        label: "main".into(),
        constraints: opt.constraints.clone(),
        settings: Settings {
            mean: unit_of(&start),
            sigma: opt.sigma0,
            population: lambda,
            seed: opt.seed as u64,
        },
        generations: opt.generations,
        roads: (0..opt.generations).map(|g| opt.roads_at(g)).collect(),
        hook: true,
        history: "history.csv".into(),
    };
    let mut work = Work::default();
    let mut passive = PassiveCache::default();
    let (rows, terminated) = search(
        &problem,
        backend,
        &main,
        &prior,
        &mut passive,
        &mut work,
        o.progress,
        &mut |rows| history::write(&hist_path, &header, rows, n_cons),
    )?;
    history::write(&hist_path, &header, &rows, n_cons)?;
    if o.progress && o.resume {
        eprintln!(
            "main search: {} candidates, {} of them evaluated now",
            rows.len(),
            work.candidates
        );
    }
    let best_row = best(&rows).cloned();
    let bind = if best_row.is_none() {
        binding(&rows, &opt.constraints)
    } else {
        None
    };

    // Out of sample: start and best on fresh roads.
    let oos = problem.roads(
        opt.out_of_sample_roads,
        out_of_sample_seed(loaded.sw.seed, 0),
    )?;
    let mut designs = vec![("start".to_string(), start.clone(), opt.constraints.clone())];
    if let Some(b) = &best_row {
        designs.push(("best".into(), b.values.clone(), opt.constraints.clone()));
    }
    let checks = check(
        &problem,
        backend,
        &designs,
        &oos,
        &mut work,
        o.progress,
        "out of sample",
    )?;

    // Fronts: each point warm-started from the previous point's chosen candidate (its best,
    // else its least infeasible), the first from the main search's (or the start).
    let main_warm = chosen(&rows).map_or(start.clone(), |(b, _)| b.values.clone());
    let front_n = opt.front.out_of_sample_roads;
    let files = FrontFiles {
        path: &front_path,
        header: &header,
        prior: &prior_front,
    };
    let mut fronts = search_fronts(
        &problem,
        backend,
        o,
        &files,
        &main_warm,
        &mut passive,
        &mut work,
    )?;
    if !fronts.is_empty() {
        // Every front point's chosen candidate (feasible or not) on the same fresh roads, in
        // one batch: an infeasible point still shows what it costs.
        let roads = problem.roads(front_n, out_of_sample_seed(loaded.sw.seed, 1))?;
        let mut designs = Vec::new();
        for f in &fronts {
            for p in &f.points {
                if let Some((b, _)) = &p.chosen {
                    designs.push((
                        f.spec.label(p.limit),
                        b.values.clone(),
                        p.constraints.clone(),
                    ));
                }
            }
        }
        if !designs.is_empty() {
            let mut checked = check(
                &problem,
                backend,
                &designs,
                &roads,
                &mut work,
                o.progress,
                "fronts out of sample",
            )?;
            let passive_check = checked.pop();
            for f in &mut fronts {
                for p in &mut f.points {
                    let label = f.spec.label(p.limit);
                    p.check = checked.iter().find(|c| c.name == label).cloned();
                    // The passive car judged against this point's limits, not the first
                    // point's (its rows are the same; only the verdict differs).
                    p.passive = match &passive_check {
                        Some(pc) => {
                            let mut c = pc.clone();
                            c.judgement =
                                problem.judge(&pc.rows, Some(&pc.rows), &p.constraints)?;
                            Some(c)
                        }
                        None => None,
                    };
                }
                f.passive = passive_check.clone();
            }
        }
    }
    Ok(Results {
        rows,
        terminated,
        start,
        best: best_row,
        binding: bind,
        checks,
        oos_roads: oos.len(),
        fronts,
        front_oos_roads: front_n as usize,
        work,
        wall_s: t0.elapsed().as_secs_f64(),
        backend: info,
        earlier,
        lock: Some(lock),
    })
}
