//! The list of instances a sweep runs: sample points (a road and the sampled parameters)
//! times scenarios, as a pure function of the config, so that every shard, every resumed
//! run and every merge sees the same list.
//!
//! Instance index i = point · S + scenario (S scenarios): the scenarios of one point are
//! neighbours, and share its road seed and parameters (common random roads).
//!
//! The plan is lazy: it holds the design's description (sampling kind, seed, size,
//! grid levels, the swept parameters' specs, the base values) and computes point p on
//! demand ([`Plan::point`], O(d)), so planning a sweep of 10⁷ or 10⁸ instances takes
//! microseconds and a few hundred bytes; the runner asks for the instances of one batch
//! at a time.

use super::validate::{check_value, grid_levels, swept_names};
use crate::config::{Config, ControllerKind};
use crate::error::{Error, Result};
use crate::model::{ControlParams, PassiveScales};
use crate::road::rng::{hash32, Stream};
use crate::road::spectrum::{c_of_class, class_of_gd, gd_from_c};
use crate::sim::InstanceParams;
use crate::stats::{self, LatinHypercube, SaltelliLayout, SaltelliSampler, SobolSequence};
use crate::sweep::config::{ParamSpec, Sampling, SweepConfig};

/// The parameter values of one sample point (common to all scenarios).
#[derive(Clone, Debug, PartialEq)]
pub struct PointValues {
    /// Unevenness C, m³.
    pub c: f64,
    /// ISO 8608 class letter of C (the class it was picked from, or the class holding C).
    pub class: char,
    /// Speed, m/s.
    pub speed: f64,
    /// Γ1..Γ3, 1/s.
    pub gamma: [f64; 3],
    /// α1..α3, 1/s.
    pub alpha: [f64; 3],
    /// τ, s.
    pub tau: f64,
    /// Per-corner force limit, N (∞: none).
    pub force_limit: f64,
    /// Factors on the passive suspension and the seat (all 1: the file's model).
    pub passive: PassiveScales,
}

/// One sample point.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    /// Which road: road seed = hash32(master seed, RoadSeed, road_index).
    pub road_index: u64,
    /// The road's seed.
    pub road_seed: u32,
    /// Parameter values.
    pub values: PointValues,
}

/// A scenario ready to run: its controller before the point's parameters are applied.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioPlan {
    /// Name.
    pub name: String,
    /// Controller.
    pub kind: ControllerKind,
    /// The scenario's own controller settings (file, then scenario overrides).
    pub gamma: [f64; 3],
    /// α, 1/s.
    pub alpha: [f64; 3],
    /// τ, s.
    pub tau: f64,
    /// Force limit, N (∞: none).
    pub force_limit: f64,
    /// Position references (file's `controller.x_ref`).
    pub x_ref: [f64; 3],
    /// Velocity references (file's `controller.v_ref`).
    pub v_ref: [f64; 3],
}

/// Every instance of a sweep, as a function of its index (nothing per point is held).
#[derive(Clone, Debug)]
pub struct Plan {
    /// Swept parameter names in dimension order.
    pub dims: Vec<String>,
    /// Scenarios.
    pub scenarios: Vec<ScenarioPlan>,
    /// The Saltelli layout (n, d), if sampled so (point p is run p of the design, in the
    /// order of `SaltelliDesign::points`); the sensitivity analysis splits outputs by it.
    pub saltelli: Option<SaltelliLayout>,
    /// Grid levels per dimension, if sampled on a grid (points are cell-major: point
    /// p is cell p / replicates, road p % replicates).
    pub grid: Option<Vec<usize>>,
    /// How unit coordinates and the road index of a point are computed.
    design: Design,
    /// Number of sample points.
    n_points: usize,
    /// Master seed (road seeds, draws).
    seed: u32,
    /// The base values with the fixed `[sweep.params]` applied: every point starts there.
    base: PointValues,
    /// The swept parameters in dimension order, with their specs.
    swept: Vec<(String, ParamSpec)>,
    /// Road width for ISO 8608 class ↔ C, m (the config's `road.w`).
    road_w: f64,
}

/// The design of a plan: what point p's unit coordinates and road index are computed
/// from, each O(1) in memory (a few direction integers, keys or levels).
#[derive(Clone, Debug)]
enum Design {
    /// Nothing swept: point k has no coordinates and runs road k.
    Unswept,
    /// Independent uniform draws (`stats::random`), road k for point k.
    Random { d: usize },
    /// Latin hypercube, road k for point k.
    Lhs(LatinHypercube),
    /// Scrambled Sobol' sequence, road k for point k.
    Sobol(SobolSequence),
    /// Saltelli runs: A and every AB_i row k share road k; B row k has road n + k.
    Saltelli(SaltelliSampler),
    /// Grid cells with `reps` replicates each: replicate r of every cell runs road r.
    Grid { levels: Vec<usize>, reps: usize },
}

/// Plans with at most this many points, if a swept distribution can leave its parameter's
/// domain (a normal one), have every point checked when planned, so that such an error
/// comes from the plan itself; larger plans check each point when it is asked for (the
/// runner checks whole shards of up to `runner::PREFLIGHT_INSTANCES` instances before
/// the first batch, larger ones batch by batch). 2^16 points of 4 dimensions take at most
/// 0.07 s to check (Sobol', the slowest: 1.0 s per 2^20 points; measured on the 2-core
/// development machine).
pub const EAGER_CHECK_POINTS: usize = 1 << 16;

fn base_values(cfg: &Config) -> Result<PointValues> {
    let c = match (&cfg.road.c, &cfg.road.class) {
        (Some(c), _) => *c,
        (None, Some(class)) => c_of_class(class, cfg.road.w)?,
        (None, None) => return Err(Error::param("road.c", "missing")),
    };
    let ctl = &cfg.controller;
    Ok(PointValues {
        c,
        class: cfg
            .road
            .class
            .as_ref()
            .and_then(|s| s.trim().to_ascii_uppercase().chars().next())
            .unwrap_or_else(|| class_of_gd(gd_from_c(c, cfg.road.w))),
        speed: cfg.simulation.speed_mps,
        gamma: ctl.gamma,
        alpha: ctl.alpha,
        tau: ctl.tau,
        force_limit: ctl.force_limit.unwrap_or(f64::INFINITY),
        passive: PassiveScales::UNIT,
    })
}

/// Sets parameter `name` of `v` from unit coordinate `u` (ignored for fixed values);
/// `road_w` is the road width, m (ISO 8608 class ↔ C).
fn apply(road_w: f64, v: &mut PointValues, name: &str, spec: &ParamSpec, u: f64) -> Result<()> {
    let key = format!("sweep.params.{name}");
    let st = |e: stats::StatsError| Error::param(&key, e.to_string());
    let x = match spec {
        ParamSpec::Fixed(x) => *x,
        ParamSpec::Uniform { lo, hi, .. } => stats::uniform(u, *lo, *hi).map_err(st)?,
        ParamSpec::LogUniform { lo, hi, .. } => stats::log_uniform(u, *lo, *hi).map_err(st)?,
        ParamSpec::Normal { mean, std } => stats::normal(u, *mean, *std).map_err(st)?,
        ParamSpec::List(l) => *stats::pick(u, l).map_err(st)?,
        ParamSpec::Classes(l) => {
            let class = stats::pick(u, l).map_err(st)?;
            v.class = class
                .trim()
                .to_ascii_uppercase()
                .chars()
                .next()
                .unwrap_or('?');
            v.c = c_of_class(class, road_w)?;
            return Ok(());
        }
    };
    check_value(&key, name, x)
        .map_err(|e| Error::param(&key, format!("a sampled point is invalid: {e}")))?;
    match name {
        "c" => {
            v.c = x;
            v.class = class_of_gd(gd_from_c(x, road_w));
        }
        "speed" => v.speed = x,
        "gamma" => v.gamma = [x; 3],
        "alpha" => v.alpha = [x; 3],
        "tau" => v.tau = x,
        "force_limit" => v.force_limit = x,
        scale if v.passive.set(scale, x) => {}
        indexed => {
            let i = (indexed.as_bytes()[indexed.len() - 2] - b'0') as usize;
            if indexed.starts_with("gamma") {
                v.gamma[i] = x;
            } else {
                v.alpha[i] = x;
            }
        }
    }
    Ok(())
}

/// The sampling design of a sweep section over its swept dimensions, with what the
/// analysis needs of it (a Saltelli layout, grid levels).
struct SampledDesign {
    design: Design,
    n_points: usize,
    saltelli: Option<SaltelliLayout>,
    grid: Option<Vec<usize>>,
}

impl SampledDesign {
    /// The design `sw.sampling` over `d` swept dimensions.
    fn new(sw: &SweepConfig, d: usize) -> Result<Self> {
        let seed = sw.seed;
        let st = |e: stats::StatsError| Error::param("sweep.sampling", e.to_string());
        let count = |default: u64| -> Result<usize> {
            usize::try_from(sw.instances.unwrap_or(default)).map_err(|_| {
                Error::param(
                    "sweep.instances",
                    "more sample points than this machine indexes",
                )
            })
        };
        let plain = |design, n_points| SampledDesign {
            design,
            n_points,
            saltelli: None,
            grid: None,
        };
        Ok(match sw.sampling {
            Sampling::Random | Sampling::LatinHypercube | Sampling::Sobol => {
                let n = count(1)?;
                let design = if d == 0 {
                    Design::Unswept
                } else {
                    match sw.sampling {
                        Sampling::Random => {
                            stats::random(1, d, seed).map_err(st)?;
                            Design::Random { d }
                        }
                        Sampling::LatinHypercube => {
                            Design::Lhs(LatinHypercube::new(n, d, seed).map_err(st)?)
                        }
                        _ => {
                            if n as u64 > 1 << 32 {
                                return Err(st(stats::StatsError::SobolLength { n, skip: 0 }));
                            }
                            if n == 0 {
                                return Err(st(stats::StatsError::EmptyDesign { n, d }));
                            }
                            Design::Sobol(SobolSequence::scrambled(d, seed).map_err(st)?)
                        }
                    }
                };
                plain(design, n)
            }
            Sampling::Saltelli => {
                let s = SaltelliSampler::new(count(2)?, d, seed).map_err(st)?;
                let layout = s.layout();
                SampledDesign {
                    saltelli: Some(layout),
                    ..plain(Design::Saltelli(s), layout.runs())
                }
            }
            Sampling::Grid => {
                let levels = grid_levels(sw)?;
                let cells = if d == 0 {
                    1
                } else {
                    stats::grid_cells(&levels).map_err(st)?
                };
                let reps = sw
                    .instances
                    .map_or(Ok(1), |_| count(0).map(|n| n / cells))?;
                SampledDesign {
                    grid: Some(levels.clone()),
                    ..plain(Design::Grid { levels, reps }, cells * reps)
                }
            }
        })
    }
}

/// The controller scenarios of `sw` (one `base` scenario, the config's controller, when it
/// names none); a scenario's unset settings are the config's.
fn scenario_plans(cfg: &Config, sw: &SweepConfig) -> Vec<ScenarioPlan> {
    let ctl = &cfg.controller;
    if sw.scenario.is_empty() {
        vec![ScenarioPlan {
            name: "base".into(),
            kind: ctl.kind,
            gamma: ctl.gamma,
            alpha: ctl.alpha,
            tau: ctl.tau,
            force_limit: ctl.force_limit.unwrap_or(f64::INFINITY),
            x_ref: ctl.x_ref,
            v_ref: ctl.v_ref,
        }]
    } else {
        sw.scenario
            .iter()
            .map(|s| ScenarioPlan {
                name: s.name.clone(),
                kind: s.controller.unwrap_or(ctl.kind),
                gamma: s.gamma.unwrap_or(ctl.gamma),
                alpha: s.alpha.unwrap_or(ctl.alpha),
                tau: s.tau.unwrap_or(ctl.tau),
                force_limit: s.force_limit.or(ctl.force_limit).unwrap_or(f64::INFINITY),
                x_ref: ctl.x_ref,
                v_ref: ctl.v_ref,
            })
            .collect()
    }
}

impl Plan {
    /// The plan of config `cfg` with sweep section `sw` (validated). O(d) time and memory
    /// whatever the number of instances (plus the eager check of [`EAGER_CHECK_POINTS`]).
    pub fn new(cfg: &Config, sw: &SweepConfig) -> Result<Plan> {
        let dims = swept_names(sw);
        let sampled = SampledDesign::new(sw, dims.len())?;
        let mut base = base_values(cfg)?;
        let road_w = cfg.road.w;
        // Fixed values first (the same for every point), then the swept ones per point in
        // dimension order.
        for (name, spec) in &sw.params.0 {
            if !spec.is_swept() {
                apply(road_w, &mut base, name, spec, 0.5)?;
            }
        }
        let swept = dims
            .iter()
            .map(|name| (name.clone(), sw.params.0[name].clone()))
            .collect::<Vec<_>>();
        let n_points = sampled.n_points;
        let plan = Plan {
            dims,
            scenarios: scenario_plans(cfg, sw),
            saltelli: sampled.saltelli,
            grid: sampled.grid,
            design: sampled.design,
            n_points,
            seed: sw.seed,
            base,
            swept,
            road_w,
        };
        // Only a normal distribution can draw a value outside its parameter's domain
        // (ranges and lists are checked by validation): check a small plan's points now.
        let unbounded = plan
            .swept
            .iter()
            .any(|(_, spec)| matches!(spec, ParamSpec::Normal { .. }));
        if unbounded && n_points <= EAGER_CHECK_POINTS {
            (0..n_points).try_for_each(|p| plan.point(p).map(drop))?;
        }
        Ok(plan)
    }

    /// Number of sample points.
    pub fn n_points(&self) -> usize {
        self.n_points
    }

    /// The unit coordinates (one per swept dimension) and road index of point p.
    fn unit_point(&self, p: usize) -> (Vec<f64>, u64) {
        let k = p as u64;
        match &self.design {
            Design::Unswept => (Vec::new(), k),
            Design::Random { d } => (stats::random_point(p, *d, self.seed), k),
            Design::Lhs(l) => (l.point(p), k),
            // n ≤ 2^32 was checked when planned.
            Design::Sobol(s) => (s.point(p as u32), k),
            Design::Saltelli(s) => {
                // The road is an input that is never swapped: the indices of the
                // parameters stay consistent and the road's share of the variance is what
                // they leave.
                let (block, row) = s.layout().block_row(p);
                let n = s.layout().n as u64;
                let road = if block == 1 {
                    n + row as u64
                } else {
                    row as u64
                };
                (s.point(p), road)
            }
            Design::Grid { levels, reps } => {
                // Replicate r of every cell runs on road r: the cells are compared on
                // common roads, too.
                let (cell, r) = (p / reps, p % reps);
                (stats::grid_point_ends(levels, cell), r as u64)
            }
        }
    }

    /// Sample point p (< [`Self::n_points`]), computed from its index. An invalid sampled
    /// value (a normal draw outside the parameter's domain) is an error naming the key
    /// and the point.
    pub fn point(&self, p: usize) -> Result<Point> {
        if p >= self.n_points {
            return Err(Error::Other(format!(
                "sample point {p} does not exist: the plan has {} points",
                self.n_points
            )));
        }
        let (u, road_index) = self.unit_point(p);
        let mut v = self.base.clone();
        for ((name, spec), &uj) in self.swept.iter().zip(&u) {
            apply(self.road_w, &mut v, name, spec, uj).map_err(|e| match e {
                Error::InvalidParameter { key, message } => Error::InvalidParameter {
                    key,
                    message: format!("{message} (sample point {p})"),
                },
                e => e,
            })?;
        }
        Ok(Point {
            road_index,
            road_seed: hash32(self.seed, Stream::RoadSeed as u32, road_index as u32),
            values: v,
        })
    }

    /// Number of instances (points × scenarios).
    pub fn len(&self) -> u64 {
        self.n_points as u64 * self.scenarios.len() as u64
    }

    /// Whether there is no instance.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// (point, scenario) of instance i.
    pub fn split(&self, i: u64) -> (usize, usize) {
        let s = self.scenarios.len() as u64;
        ((i / s) as usize, (i % s) as usize)
    }

    /// The controller settings instance i resolves to (the scenario's, with the point's
    /// values where `[sweep.params]` names them), whether or not its controller is on:
    /// what the instance table shows.
    pub fn resolved_control(&self, sw: &SweepConfig, i: u64) -> Result<ControlParams> {
        let (p, s) = self.split(i);
        Ok(self.control_of(sw, &self.point(p)?.values, s))
    }

    /// The controller settings of point values `v` in scenario `s`.
    pub fn control_of(&self, sw: &SweepConfig, v: &PointValues, s: usize) -> ControlParams {
        let sc = &self.scenarios[s];
        let named = |k: &str| sw.params.0.keys().any(|n| n.starts_with(k));
        ControlParams {
            active: sc.kind == ControllerKind::SlidingMode,
            gamma: if named("gamma") { v.gamma } else { sc.gamma },
            alpha: if named("alpha") { v.alpha } else { sc.alpha },
            tau: if named("tau") { v.tau } else { sc.tau },
            x_ref: sc.x_ref,
            v_ref: sc.v_ref,
            force_limit: if named("force_limit") {
                v.force_limit
            } else {
                sc.force_limit
            },
        }
    }

    /// The parameters instance i runs with.
    pub fn params(&self, sw: &SweepConfig, i: u64) -> Result<InstanceParams> {
        let (p, s) = self.split(i);
        let pt = self.point(p)?;
        let resolved = self.control_of(sw, &pt.values, s);
        Ok(InstanceParams {
            road_seed: pt.road_seed,
            c: pt.values.c,
            speed: pt.values.speed,
            // One passive setting for all: the gains do nothing without the controller.
            control: if resolved.active {
                resolved
            } else {
                ControlParams::passive()
            },
            passive: pt.values.passive,
        })
    }
}
