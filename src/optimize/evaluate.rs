//! One generation's evaluation: the stability filter, the roads, one backend batch of every
//! stable candidate × the same roads (plus the passive car on them where a constraint is
//! relative to it), and the judgement of each candidate's objective and constraints.

use std::collections::BTreeMap;

use crate::config::optimize::{ConstraintSpec, OptimizeConfig};
use crate::config::{Config, ControllerKind};
use crate::error::{Error, Result};
use crate::model::{ControlParams, PassiveScales};
use crate::road::rng::{hash32, Stream};
use crate::sim::{Backend, InstanceParams, Scenario};
use crate::sweep::SweepConfig;

use super::columns::Column;
use super::risk;
use super::space::{Design, Space};

/// One road of the distribution: its seed, unevenness and speed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Road {
    /// Road seed.
    pub seed: u32,
    /// Unevenness C, m³.
    pub c: f64,
    /// Speed, m/s.
    pub speed: f64,
}

/// An instance's metric row, or `None` if it diverged.
pub type Row = Option<Vec<f64>>;

/// Everything a candidate is judged with.
pub struct Problem<'a> {
    /// The configuration (model, road, controller).
    pub cfg: &'a Config,
    /// Its `[sweep]`: the road distribution.
    pub sw: &'a SweepConfig,
    /// Its `[optimize]`.
    pub opt: &'a OptimizeConfig,
    /// The compiled scenario.
    pub scn: &'a Scenario,
    /// The design space.
    pub space: Space,
    /// The objective's column.
    pub objective: Column,
    /// The design every candidate starts from (the file's controller and car, then the
    /// fixed `[sweep.params]`).
    pub base: Design,
    /// Columns of the metrics named by constraints (by metric name).
    columns: BTreeMap<String, Column>,
}

/// The stability verdict of one candidate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stability {
    /// Largest Re λ of the linearised closed loop, 1/s.
    pub max_re: f64,
    /// RK4 step limit of the linearised closed loop, s.
    pub step_limit: f64,
    /// max_re ≤ −margin and dt below the step limit.
    pub stable: bool,
}

/// One constraint's verdict.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConstraintValue {
    /// Chance: the estimated probability; risk: the measure's value (metric unit).
    pub value: f64,
    /// Chance: the interval's upper bound; risk: the measure's interval upper bound.
    pub upper: f64,
    /// Chance: p; risk: the limit (metric unit; relative limits resolved on these roads).
    pub limit: f64,
    /// On the estimate: value ≤ limit.
    pub holds_estimate: bool,
    /// As judged: chance constraints by the upper bound ≤ p, risk constraints by the
    /// estimate (the limit itself is an estimate on the same roads).
    pub holds: bool,
}

/// One candidate's judgement on one road set.
#[derive(Clone, Debug, PartialEq)]
pub struct Judgement {
    /// The objective's risk measure (NaN when not simulated or diverged).
    pub objective: f64,
    /// Per constraint, in the table's order.
    pub constraints: Vec<ConstraintValue>,
    /// Instances that diverged.
    pub diverged: usize,
}

impl Judgement {
    /// Every constraint holds on its estimate and nothing diverged: what the search ranks as
    /// feasible (a 1 % chance constraint cannot be shown on few roads; the out-of-sample
    /// check judges by the upper bound).
    pub fn feasible_estimate(&self) -> bool {
        self.diverged == 0 && self.constraints.iter().all(|c| c.holds_estimate)
    }

    /// Every constraint holds as judged (upper bounds for chance constraints).
    pub fn feasible(&self) -> bool {
        self.diverged == 0 && self.constraints.iter().all(|c| c.holds)
    }

    /// Σ relative violations on the estimates (0 when feasible on them).
    pub fn violation(&self) -> f64 {
        self.constraints
            .iter()
            .map(|c| ((c.value - c.limit) / c.limit.abs().max(1e-12)).max(0.0))
            .sum()
    }
}

/// Which (design, roads) jobs one batch runs.
pub struct Job<'r> {
    /// Controller setting.
    pub control: ControlParams,
    /// Factors on the passive suspension and seat.
    pub passive: PassiveScales,
    /// Roads.
    pub roads: &'r [Road],
}

impl<'a> Problem<'a> {
    /// The problem of a loaded config (validated by `optimize::validate`).
    pub fn new(
        cfg: &'a Config,
        sw: &'a SweepConfig,
        opt: &'a OptimizeConfig,
        scn: &'a Scenario,
    ) -> Result<Self> {
        let objective = Column::resolve("optimize.objective.metric", &opt.objective.metric)?;
        let mut columns = BTreeMap::new();
        for c in &opt.constraints {
            let col =
                Column::resolve(&format!("optimize.constraint.{}.metric", c.name), &c.metric)?;
            columns.insert(c.metric.clone(), col);
        }
        let plan = crate::sweep::Plan::new(cfg, &road_sweep(sw, 1, sw.seed))?;
        let pt = plan.point(0)?;
        let mut base_control = plan.control_of(&road_sweep(sw, 1, sw.seed), &pt.values, 0);
        base_control.active = cfg.controller.kind == ControllerKind::SlidingMode;
        let base = Design {
            control: base_control,
            passive: pt.values.passive,
        };
        Ok(Problem {
            cfg,
            sw,
            opt,
            scn,
            space: Space::new(opt),
            objective,
            base,
            columns,
        })
    }

    /// The first n roads of the distribution drawn from master seed `seed` (the sweep's own
    /// seed in-sample; [`out_of_sample_seed`] for fresh roads).
    pub fn roads(&self, n: u64, seed: u32) -> Result<Vec<Road>> {
        let sw = road_sweep(self.sw, n, seed);
        let plan = crate::sweep::Plan::new(self.cfg, &sw)?;
        (0..plan.n_points())
            .map(|p| {
                let pt = plan.point(p)?;
                Ok(Road {
                    seed: pt.road_seed,
                    c: pt.values.c,
                    speed: pt.values.speed,
                })
            })
            .collect()
    }

    /// The design (controller and passive factors) of design values `values`.
    pub fn design(&self, values: &[f64]) -> Design {
        self.space.design(&self.base, values)
    }

    /// The controller of design values `values`.
    pub fn control(&self, values: &[f64]) -> ControlParams {
        self.design(values).control
    }

    /// The passive car of the file (its own factors, no controller): the reference of
    /// relative constraints and of the report.
    pub fn passive_car(&self) -> Design {
        Design::passive_car(self.base.passive)
    }

    /// The stability filter: eigenvalues of the linearised closed loop of the scaled car
    /// (microseconds).
    pub fn stability(&self, d: &Design) -> Stability {
        // A closed loop whose eigen-solve does not converge (the bounded solver's error) is
        // treated as unstable: it is never simulated.
        let Ok(eig) = self.scn.scaled_for(&d.passive).eigenvalues(&d.control) else {
            return Stability {
                max_re: f64::INFINITY,
                step_limit: 0.0,
                stable: false,
            };
        };
        let max_re = eig.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
        let step_limit = crate::integrate::rk4_step_limit(&eig);
        Stability {
            max_re,
            step_limit,
            stable: max_re <= -self.opt.stability_margin && self.scn.dt <= step_limit,
        }
    }

    /// Runs every job as one batch through `backend` (split only where the backend's
    /// `max_batch` is smaller), returning each job's rows in road order. `progress` gets
    /// the instance-steps done so far.
    pub fn simulate(
        &self,
        backend: &dyn Backend,
        jobs: &[Job],
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<Vec<Vec<Row>>> {
        let batch: Vec<InstanceParams> = jobs
            .iter()
            .flat_map(|j| {
                j.roads.iter().map(move |r| InstanceParams {
                    road_seed: r.seed,
                    c: r.c,
                    speed: r.speed,
                    control: if j.control.active {
                        j.control
                    } else {
                        ControlParams::passive()
                    },
                    passive: j.passive,
                })
            })
            .collect();
        for r in jobs.iter().flat_map(|j| j.roads) {
            self.scn.check_window(r.speed)?;
            self.scn.check_road(r.speed)?;
        }
        let max = backend.max_batch(self.scn).max(1);
        let mut out = Vec::with_capacity(batch.len());
        let done = std::sync::atomic::AtomicU64::new(0);
        for chunk in batch.chunks(max) {
            let before = done.load(std::sync::atomic::Ordering::Relaxed);
            let outcomes = backend.run_batch(self.scn, chunk, &|s| progress(before + s))?;
            if outcomes.len() != chunk.len() {
                return Err(Error::Other(format!(
                    "backend returned {} outcomes for {} instances",
                    outcomes.len(),
                    chunk.len()
                )));
            }
            done.fetch_add(
                chunk.len() as u64 * self.scn.steps,
                std::sync::atomic::Ordering::Relaxed,
            );
            out.extend(outcomes.into_iter().map(|o| o.metrics.ok()));
        }
        let mut it = out.into_iter();
        Ok(jobs
            .iter()
            .map(|j| it.by_ref().take(j.roads.len()).collect())
            .collect())
    }

    /// Whether any constraint is relative to the passive car.
    pub fn needs_passive(&self, constraints: &[ConstraintSpec]) -> bool {
        constraints.iter().any(|c| c.limit_vs_passive.is_some())
    }

    fn column(&self, metric: &str) -> Result<Column> {
        match self.columns.get(metric) {
            Some(c) => Ok(c.clone()),
            None => Column::resolve("optimize.constraint.metric", metric),
        }
    }

    /// Judges rows `rows` (one per road) against `constraints`; `passive` are the passive
    /// car's rows on the same roads (needed by relative limits). `level` and the interval
    /// method are the sweep's (`[sweep.exceedance]`).
    pub fn judge(
        &self,
        rows: &[Row],
        passive: Option<&[Row]>,
        constraints: &[ConstraintSpec],
    ) -> Result<Judgement> {
        let ok: Vec<&Vec<f64>> = rows.iter().flatten().collect();
        let diverged = rows.len() - ok.len();
        if diverged > 0 || ok.is_empty() {
            return Ok(Judgement {
                objective: f64::NAN,
                constraints: constraints
                    .iter()
                    .map(|_| ConstraintValue {
                        value: f64::NAN,
                        upper: f64::NAN,
                        limit: f64::NAN,
                        holds_estimate: false,
                        holds: false,
                    })
                    .collect(),
                diverged: diverged.max(1),
            });
        }
        let level = self.sw.exceedance.level;
        let obj: Vec<f64> = ok.iter().map(|m| self.objective.value(m)).collect();
        let objective = risk::measure(&self.opt.objective, &obj)?;
        let mut cs = Vec::new();
        for c in constraints {
            let col = self.column(&c.metric)?;
            let xs: Vec<f64> = ok.iter().map(|m| col.value(m)).collect();
            if let (Some(above), Some(p)) = (c.above, c.p) {
                let k = xs.iter().filter(|&&x| x > above).count() as u64;
                let n = xs.len() as u64;
                let prop = crate::sweep::summary::interval(self.sw, k, n)?
                    .ok_or_else(|| Error::Other("a chance constraint on no road".into()))?;
                cs.push(ConstraintValue {
                    value: prop.estimate,
                    upper: prop.upper,
                    limit: p,
                    holds_estimate: prop.estimate <= p,
                    holds: prop.upper <= p,
                });
            } else {
                let spec = c.risk();
                let e = risk::estimate(&spec, &xs, level, self.sw.seed)?;
                let limit = match (c.limit, c.limit_vs_passive) {
                    (Some(l), _) => l,
                    (None, Some(f)) => {
                        let pr = passive.ok_or_else(|| {
                            Error::Other(format!(
                                "constraint `{}` is relative to the passive car, whose rows \
                                 are missing",
                                c.name
                            ))
                        })?;
                        let pv: Vec<f64> = pr.iter().flatten().map(|m| col.value(m)).collect();
                        if pv.len() != pr.len() {
                            return Err(Error::Other(
                                "the passive car diverged on a road: no reference".into(),
                            ));
                        }
                        f * risk::measure(&spec, &pv)?
                    }
                    (None, None) => f64::INFINITY,
                };
                cs.push(ConstraintValue {
                    value: e.value,
                    upper: e.upper,
                    limit,
                    holds_estimate: e.value <= limit,
                    holds: e.value <= limit,
                });
            }
        }
        Ok(Judgement {
            objective,
            constraints: cs,
            diverged: 0,
        })
    }
}

/// The sweep section that draws `n` roads from master seed `seed`: the file's distribution
/// of `[sweep.params]`, one scenario (the file's controller).
pub fn road_sweep(sw: &SweepConfig, n: u64, seed: u32) -> SweepConfig {
    let mut s = sw.clone();
    s.instances = Some(n);
    s.seed = seed;
    s.scenario.clear();
    s
}

/// The master seed of the out-of-sample roads of check `k` (0: start and best; 1 + i: front
/// point i): fresh roads the search never drove.
pub fn out_of_sample_seed(sweep_seed: u32, k: u32) -> u32 {
    hash32(sweep_seed, Stream::OutOfSample as u32, k)
}
