//! The ask/tell loop: each generation's stable candidates × the same roads as ONE backend
//! batch (common random numbers), the road set growing by generation, the history written
//! after every generation, and a resumed search replaying its recorded generations.

use std::collections::HashMap;
use std::io::IsTerminal;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::config::optimize::ConstraintSpec;
use crate::error::{Error, Result};
use crate::sim::Backend;

use super::ask_tell::{ask, Asked, Settings, Told};
use super::evaluate::{Job, Judgement, Problem, Road, Row, Stability};
use super::history::Evaluated;

/// The environment variable of the kill test hook: `RIDESWEEP_OPTIMIZE_STOP_AFTER=k` makes
/// the main search fail right after generation k (1-based) is written, as a kill would.
pub const STOP_AFTER_ENV: &str = "RIDESWEEP_OPTIMIZE_STOP_AFTER";

/// One search: the main one or a front point's.
pub struct SearchSpec {
    /// `main`, or the front point's label.
    pub label: String,
    /// Its constraints (a front point's have one limit stepped).
    pub constraints: Vec<ConstraintSpec>,
    /// CMA-ES settings.
    pub settings: Settings,
    /// Generations.
    pub generations: usize,
    /// Roads per candidate by generation.
    pub roads: Vec<u64>,
    /// Whether the kill hook applies.
    pub hook: bool,
    /// The file its recorded rows come from (`history.csv`, `front_history.csv`), for
    /// the message of a replay that does not match.
    pub history: String,
}

/// The replay check: the points the optimiser asks for in recorded generation `g` must be
/// the recorded ones, bit for bit. They differ when the rows were recorded by another
/// search under the same label (a front point's seed and warm start follow from its place
/// in the `--front` list): replaying them would give this point another point's design.
fn check_replay(spec: &SearchSpec, g: usize, asked: Asked, gen: &[Evaluated]) -> Result<()> {
    let same = match &asked {
        Asked::Population(p) => {
            p.len() == gen.len()
                && p.iter().zip(gen).all(|(x, e)| {
                    x.len() == e.x.len()
                        && x.iter().zip(&e.x).all(|(a, b)| a.to_bits() == b.to_bits())
                })
        }
        Asked::Terminated(_) => false,
    };
    if same {
        return Ok(());
    }
    let cause = if spec.label == "main" {
        "another search (other settings or another version of ridesweep)".to_string()
    } else {
        "another --front list (a point's seed and warm start follow from its place in the \
         list)"
            .to_string()
    };
    Err(Error::Other(format!(
        "{}: the recorded candidates of `{}` in generation {} are not the ones this search \
         asks for: they were recorded under {cause}; nothing was replayed from them: resume \
         with the options of the run that recorded them, or choose another --out",
        spec.history,
        spec.label,
        g + 1
    )))
}

/// Counters of the work done.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Work {
    /// Candidates evaluated in this process (replayed ones not counted).
    pub candidates: usize,
    /// Of those, rejected by the stability filter (never simulated).
    pub rejected_unstable: usize,
    /// Instances simulated (candidates' and passive references').
    pub instances: u64,
    /// Instance-steps simulated.
    pub instance_steps: u64,
    /// Backend batches (one per generation or check).
    pub batches: usize,
    /// Seconds inside the backend.
    pub compute_s: f64,
}

/// The fitness the optimiser is told: the objective for a design feasible on the
/// estimates; above every such value, by 10⁹ (1 + Σ relative violation), an infeasible
/// one; above that a diverged one; above all an unstable one (by how unstable). CMA-ES
/// uses only the ranks, so the offsets only order the classes.
pub fn fitness(st: &Stability, j: Option<&Judgement>, margin: f64) -> f64 {
    if !st.stable {
        // Capped at 10⁶ 1/s: beyond, the order among unstable candidates does not matter,
        // and an unbounded excess (a failed eigen-solve's +inf) would write inf.
        let excess = (st.max_re + margin).clamp(0.0, 1e6);
        return 1e12 * (1.0 + excess);
    }
    match j {
        None => 1e12,
        Some(j) if j.diverged > 0 => 1e11 * (1.0 + j.diverged as f64),
        Some(j) if j.feasible_estimate() => j.objective,
        Some(j) => 1e9 * (1.0 + j.violation()) + j.objective.max(0.0),
    }
}

/// The passive car's rows by road, computed once per road and reused by later generations.
#[derive(Default)]
pub struct PassiveCache(HashMap<(u32, u64, u64), Row>);

impl PassiveCache {
    fn key(r: &Road) -> (u32, u64, u64) {
        (r.seed, r.c.to_bits(), r.speed.to_bits())
    }

    /// The roads of `roads` not yet cached.
    pub fn missing(&self, roads: &[Road]) -> Vec<Road> {
        roads
            .iter()
            .filter(|r| !self.0.contains_key(&Self::key(r)))
            .copied()
            .collect()
    }

    /// Stores rows of `roads`.
    pub fn insert(&mut self, roads: &[Road], rows: Vec<Row>) {
        for (r, m) in roads.iter().zip(rows) {
            self.0.insert(Self::key(r), m);
        }
    }

    /// The rows of `roads` (all cached).
    pub fn rows(&self, roads: &[Road]) -> Vec<Row> {
        roads
            .iter()
            .map(|r| self.0.get(&Self::key(r)).cloned().flatten())
            .collect()
    }
}

/// A progress bar over a batch's instance-steps (hidden off a terminal).
pub fn bar(total: u64, show: bool, message: String) -> ProgressBar {
    if !show || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    pb.set_style(
        ProgressStyle::with_template(
            "{msg} [{bar:30}] {percent}% {per_sec} instance-steps  ETA {eta}",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    pb.set_message(message);
    pb
}

/// Runs `jobs` plus the passive car on `passive_roads` as one batch; times it.
pub fn run_jobs(
    problem: &Problem,
    backend: &dyn Backend,
    jobs: &mut Vec<Job>,
    work: &mut Work,
    show: bool,
    message: String,
) -> Result<Vec<Vec<Row>>> {
    let n: u64 = jobs.iter().map(|j| j.roads.len() as u64).sum();
    if n == 0 {
        return Ok(jobs.iter().map(|_| Vec::new()).collect());
    }
    let steps = n * problem.scn.steps;
    let pb = bar(steps, show, message);
    let t = Instant::now();
    let rows = problem.simulate(backend, jobs, &|s| pb.set_position(s))?;
    pb.finish_and_clear();
    work.compute_s += t.elapsed().as_secs_f64();
    work.instances += n;
    work.instance_steps += steps;
    work.batches += 1;
    Ok(rows)
}

/// Runs search `spec` from the recorded rows `prior` (its own label's, any generations);
/// `written(rows)` is called with all its rows after every generation. Returns the rows
/// and, if the optimiser stopped early, why.
pub fn search(
    problem: &Problem,
    backend: &dyn Backend,
    spec: &SearchSpec,
    prior: &[Evaluated],
    passive: &mut PassiveCache,
    work: &mut Work,
    show: bool,
    written: &mut dyn FnMut(&[Evaluated]) -> Result<()>,
) -> Result<(Vec<Evaluated>, Option<String>)> {
    let lambda = spec.settings.population;
    let mut rows: Vec<Evaluated> = Vec::new();
    let mut told: Vec<Vec<Told>> = Vec::new();
    let margin = problem.opt.stability_margin;
    let needs_passive = problem.needs_passive(&spec.constraints);
    let stop_after: Option<usize> = if spec.hook {
        std::env::var(STOP_AFTER_ENV)
            .ok()
            .and_then(|v| v.parse().ok())
    } else {
        None
    };
    let mut best = f64::INFINITY;
    for g in 0..spec.generations {
        // A recorded generation is replayed, not recomputed.
        let recorded: Vec<&Evaluated> = prior.iter().filter(|e| e.generation == g).collect();
        if recorded.len() == lambda {
            let mut gen: Vec<Evaluated> = recorded.into_iter().cloned().collect();
            gen.sort_by_key(|e| e.candidate);
            check_replay(spec, g, ask(&spec.settings, &told)?, &gen)?;
            told.push(
                gen.iter()
                    .map(|e| Told {
                        x: e.x.clone(),
                        fitness: e.fitness,
                    })
                    .collect(),
            );
            for e in &gen {
                if e.feasible_estimate() {
                    best = best.min(e.objective());
                }
            }
            rows.extend(gen);
            continue;
        }
        let pop = match ask(&spec.settings, &told)? {
            Asked::Population(p) => p,
            Asked::Terminated(why) => return Ok((rows, Some(why))),
        };
        let n = spec.roads[g.min(spec.roads.len() - 1)];
        let roads = problem.roads(n, problem.sw.seed)?;
        let cands: Vec<(Vec<f64>, Vec<f64>, Stability)> = pop
            .into_iter()
            .map(|x| {
                let values = problem.space.values(&x);
                let st = problem.stability(&problem.design(&values));
                (x, values, st)
            })
            .collect();
        let mut jobs: Vec<Job> = cands
            .iter()
            .filter(|c| c.2.stable)
            .map(|c| {
                let d = problem.design(&c.1);
                Job {
                    control: d.control,
                    passive: d.passive,
                    roads: &roads,
                }
            })
            .collect();
        let missing = if needs_passive {
            passive.missing(&roads)
        } else {
            Vec::new()
        };
        let n_cand_jobs = jobs.len();
        if !missing.is_empty() {
            let car = problem.passive_car();
            jobs.push(Job {
                control: car.control,
                passive: car.passive,
                roads: &missing,
            });
        }
        let label = if spec.label == "main" {
            String::new()
        } else {
            format!("{} ", spec.label)
        };
        let msg = format!(
            "{label}generation {}/{} ({} roads; best {} so far: {})",
            g + 1,
            spec.generations,
            roads.len(),
            problem.opt.objective.label(),
            if best.is_finite() {
                format!(
                    "{best:.4} {}",
                    super::columns::unit_of(&problem.opt.objective.metric)
                )
            } else {
                "none feasible yet".into()
            }
        );
        let mut results = run_jobs(problem, backend, &mut jobs, work, show, msg)?;
        if !missing.is_empty() {
            let rows_p = results.pop().unwrap_or_default();
            passive.insert(&missing, rows_p);
        }
        let passive_rows = needs_passive.then(|| passive.rows(&roads));
        let mut sim = results.into_iter();
        debug_assert_eq!(sim.len(), n_cand_jobs);
        let mut gen_told = Vec::new();
        for (i, (x, values, st)) in cands.into_iter().enumerate() {
            work.candidates += 1;
            let judgement = if st.stable {
                let r = sim
                    .next()
                    .ok_or_else(|| Error::Other("a stable candidate's rows are missing".into()))?;
                Some(problem.judge(&r, passive_rows.as_deref(), &spec.constraints)?)
            } else {
                work.rejected_unstable += 1;
                None
            };
            let fit = fitness(&st, judgement.as_ref(), margin);
            let e = Evaluated {
                search: spec.label.clone(),
                generation: g,
                candidate: i,
                roads: roads.len(),
                x: x.clone(),
                values,
                stability: st,
                judgement,
                fitness: fit,
            };
            if e.feasible_estimate() {
                best = best.min(e.objective());
            }
            gen_told.push(Told { x, fitness: fit });
            rows.push(e);
        }
        told.push(gen_told);
        written(&rows)?;
        if stop_after == Some(g + 1) {
            return Err(Error::Other(format!(
                "stopped after generation {} ({STOP_AFTER_ENV}): resume with --resume",
                g + 1
            )));
        }
    }
    Ok((rows, None))
}

/// The best row: the lowest objective among those feasible on the estimates; None if no
/// candidate is.
pub fn best(rows: &[Evaluated]) -> Option<&Evaluated> {
    rows.iter()
        .filter(|e| e.feasible_estimate())
        .min_by(|a, b| a.objective().total_cmp(&b.objective()))
}

/// The least-infeasible row: among the simulated rows where nothing diverged, the one with
/// the smallest total relative constraint violation on its estimates (ties by the
/// objective); None if no candidate was simulated without diverging.
pub fn least_infeasible(rows: &[Evaluated]) -> Option<&Evaluated> {
    rows.iter()
        .filter_map(|e| Some((e, e.judgement.as_ref()?)))
        .filter(|(_, j)| j.diverged == 0 && j.objective.is_finite())
        .min_by(|(_, a), (_, b)| {
            a.violation()
                .total_cmp(&b.violation())
                .then(a.objective.total_cmp(&b.objective))
        })
        .map(|(e, _)| e)
}

/// Which candidate of a search stands for it: its best, else its least-infeasible one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Chosen {
    /// The lowest objective among the candidates feasible on the estimates.
    Best,
    /// Nothing was feasible: the smallest total violation ([`least_infeasible`]).
    LeastInfeasible,
}

impl Chosen {
    /// Its name in front.csv and the manifest.
    pub fn name(self) -> &'static str {
        match self {
            Chosen::Best => "best",
            Chosen::LeastInfeasible => "least_infeasible",
        }
    }
}

/// The candidate that stands for a search ([`Chosen`]), None if none was simulated without
/// diverging.
pub fn chosen(rows: &[Evaluated]) -> Option<(&Evaluated, Chosen)> {
    best(rows)
        .map(|b| (b, Chosen::Best))
        .or_else(|| least_infeasible(rows).map(|e| (e, Chosen::LeastInfeasible)))
}

/// The constraint that binds when nothing is feasible: the one violated (on its estimate)
/// by the most simulated candidates, with that count and the number simulated.
pub fn binding(rows: &[Evaluated], cons: &[ConstraintSpec]) -> Option<(String, usize, usize)> {
    let sim: Vec<&Judgement> = rows.iter().filter_map(|e| e.judgement.as_ref()).collect();
    if sim.is_empty() {
        return Some(("stability (every candidate was unstable)".into(), 0, 0));
    }
    let diverged = sim.iter().filter(|j| j.diverged > 0).count();
    let mut counts: Vec<(String, usize)> = cons
        .iter()
        .enumerate()
        .map(|(k, c)| {
            (
                c.name.clone(),
                sim.iter()
                    .filter(|j| j.diverged == 0 && !j.constraints[k].holds_estimate)
                    .count(),
            )
        })
        .collect();
    counts.push(("divergence".into(), diverged));
    counts
        .into_iter()
        .max_by_key(|c| c.1)
        .map(|(n, k)| (n, k, sim.len()))
}
