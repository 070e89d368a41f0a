//! The list of instances a sweep runs: sample points (a road and the sampled parameters)
//! times scenarios, as a pure function of the config, so that every shard, every resumed
//! run and every merge sees the same list.
//!
//! Instance index i = point · S + scenario (S scenarios): the scenarios of one point are
//! neighbours, and share its road seed and parameters (common random roads).

use super::config::{ParamSpec, Sampling, SweepConfig};
use super::validate::{check_value, grid_levels, swept_names};
use crate::config::{Config, ControllerKind};
use crate::error::{Error, Result};
use crate::model::ControlParams;
use crate::road::rng::{hash32, Stream};
use crate::road::spectrum::{c_of_class, class_of_gd, gd_from_c};
use crate::sim::InstanceParams;
use crate::stats::{self, SaltelliDesign};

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

/// Every instance of a sweep.
#[derive(Clone, Debug)]
pub struct Plan {
    /// Swept parameter names in dimension order.
    pub dims: Vec<String>,
    /// Sample points.
    pub points: Vec<Point>,
    /// Scenarios.
    pub scenarios: Vec<ScenarioPlan>,
    /// The Saltelli design, if sampled so (points are its rows in `points()` order).
    pub saltelli: Option<SaltelliDesign>,
    /// Grid levels per dimension, if sampled on a grid (points are cell-major: point
    /// p is cell p / replicates, road p % replicates).
    pub grid: Option<Vec<usize>>,
}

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
    })
}

/// Sets parameter `name` of `v` from unit coordinate `u` (ignored for fixed values).
fn apply(cfg: &Config, v: &mut PointValues, name: &str, spec: &ParamSpec, u: f64) -> Result<()> {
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
            v.c = c_of_class(class, cfg.road.w)?;
            return Ok(());
        }
    };
    check_value(&key, name, x)
        .map_err(|e| Error::param(&key, format!("a sampled point is invalid: {e}")))?;
    match name {
        "c" => {
            v.c = x;
            v.class = class_of_gd(gd_from_c(x, cfg.road.w));
        }
        "speed" => v.speed = x,
        "gamma" => v.gamma = [x; 3],
        "alpha" => v.alpha = [x; 3],
        "tau" => v.tau = x,
        "force_limit" => v.force_limit = x,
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

impl Plan {
    /// The plan of config `cfg` with sweep section `sw` (validated).
    pub fn new(cfg: &Config, sw: &SweepConfig) -> Result<Plan> {
        let dims = swept_names(sw);
        let d = dims.len();
        let seed = sw.seed;
        let st = |e: stats::StatsError| Error::param("sweep.sampling", e.to_string());
        let mut saltelli = None;
        let mut grid = None;
        // The plan is held in memory (≈ size_of::<Point>() + the design row per point): find
        // out before building it whether that memory can be had, so a sweep too large for
        // the machine (or for a memory limit) is an error naming the key, not an abort.
        let n_points = match sw.sampling {
            Sampling::Random | Sampling::LatinHypercube | Sampling::Sobol => {
                sw.instances.unwrap_or(1) as usize
            }
            Sampling::Saltelli => (sw.instances.unwrap_or(2) as usize).saturating_mul(d + 2),
            Sampling::Grid => {
                let cells = grid_levels(sw)?.iter().product::<usize>().max(1);
                cells.max(sw.instances.map_or(1, |n| n as usize))
            }
        };
        let per_point =
            std::mem::size_of::<Point>() + std::mem::size_of::<(Vec<f64>, u64)>() + 8 * d;
        let bytes = n_points.saturating_mul(per_point).saturating_mul(2);
        let mut probe: Vec<u8> = Vec::new();
        probe.try_reserve_exact(bytes).map_err(|e| {
            Error::param(
                "sweep.instances",
                format!(
                    "{n_points} sample points: the plan needs about {:.0} MB of memory, which \
                     could not be allocated ({e}); sample fewer points or shard the sweep",
                    bytes as f64 / 1e6
                ),
            )
        })?;
        drop(probe);
        // (unit coordinates, road index) of every point.
        let design: Vec<(Vec<f64>, u64)> = match sw.sampling {
            Sampling::Random | Sampling::LatinHypercube | Sampling::Sobol => {
                let n = sw.instances.unwrap_or(1) as usize;
                let units = if d == 0 {
                    vec![Vec::new(); n]
                } else {
                    match sw.sampling {
                        Sampling::Random => stats::random(n, d, seed),
                        Sampling::LatinHypercube => stats::latin_hypercube(n, d, seed),
                        _ => stats::sobol_scrambled(n, d, 0, seed),
                    }
                    .map_err(st)?
                };
                units.into_iter().zip(0..).collect()
            }
            Sampling::Saltelli => {
                let n = sw.instances.unwrap_or(2) as usize;
                let s = stats::saltelli(n, d, seed).map_err(st)?;
                // A and every AB_i row k share road k; B row k has road n + k. The road is
                // an input that is never swapped: the indices of the parameters stay
                // consistent and the road's share of the variance is what they leave.
                let pts = s
                    .points()
                    .into_iter()
                    .enumerate()
                    .map(|(p, u)| {
                        let (block, k) = (p / n, (p % n) as u64);
                        (u, if block == 1 { n as u64 + k } else { k })
                    })
                    .collect();
                saltelli = Some(s);
                pts
            }
            Sampling::Grid => {
                let levels = grid_levels(sw)?;
                let cells = levels.iter().product::<usize>();
                let reps = sw.instances.map_or(1, |n| n as usize / cells);
                let units = if d == 0 {
                    vec![Vec::new()]
                } else {
                    stats::full_grid_ends(&levels).map_err(st)?
                };
                grid = Some(levels);
                // Replicate r of every cell runs on road r: the cells are compared on
                // common roads, too.
                units
                    .into_iter()
                    .flat_map(|u| (0..reps as u64).map(move |r| (u.clone(), r)))
                    .collect()
            }
        };
        let base = base_values(cfg)?;
        let points = design
            .into_iter()
            .map(|(u, road_index)| {
                let mut v = base.clone();
                // Fixed values first, then the swept ones in dimension order.
                for (name, spec) in &sw.params.0 {
                    if !spec.is_swept() {
                        apply(cfg, &mut v, name, spec, 0.5)?;
                    }
                }
                for (j, name) in dims.iter().enumerate() {
                    apply(cfg, &mut v, name, &sw.params.0[name], u[j])?;
                }
                Ok(Point {
                    road_index,
                    road_seed: hash32(seed, Stream::RoadSeed as u32, road_index as u32),
                    values: v,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let ctl = &cfg.controller;
        let scenarios = if sw.scenario.is_empty() {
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
        };
        Ok(Plan {
            dims,
            points,
            scenarios,
            saltelli,
            grid,
        })
    }

    /// Number of instances (points × scenarios).
    pub fn len(&self) -> u64 {
        (self.points.len() * self.scenarios.len()) as u64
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
    pub fn resolved_control(&self, sw: &SweepConfig, i: u64) -> ControlParams {
        let (p, s) = self.split(i);
        let v = &self.points[p].values;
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
    pub fn params(&self, sw: &SweepConfig, i: u64) -> InstanceParams {
        let (p, _) = self.split(i);
        let pt = &self.points[p];
        let resolved = self.resolved_control(sw, i);
        InstanceParams {
            road_seed: pt.road_seed,
            c: pt.values.c,
            speed: pt.values.speed,
            // One passive setting for all: the gains do nothing without the controller.
            control: if resolved.active {
                resolved
            } else {
                ControlParams::passive()
            },
        }
    }
}
