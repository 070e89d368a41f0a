//! Checks of a `[sweep]` section against the rest of the file, before anything runs.
//! Every error names its dotted key, so that [`crate::sweep::load`] can add the file and line.

use std::collections::BTreeSet;

use crate::config::{Config, ControllerKind};
use crate::error::{Error, Result};
use crate::road::spectrum::c_of_class;
use crate::sim::metric_names;
use crate::stats::{MAX_RANDOM_DIM, MAX_SALTELLI_DIM, MAX_SOBOL_DIM};
use crate::sweep::config::{ParamSpec, Sampling, SweepConfig};

/// The domain of a parameter: (lowest allowed, whether the lowest is excluded).
fn domain(name: &str) -> (f64, bool) {
    match name {
        // C = 0 is a smooth road (allowed); speed, τ and the force limit must be > 0.
        "c" => (0.0, false),
        // A spring factor of 0 would take the suspension or the seat away (no static
        // equilibrium); a damper factor of 0 is an undamped spring (allowed).
        "speed" | "tau" | "force_limit" | "k_susp_scale" | "k_seat_scale" => (0.0, true),
        _ => (0.0, false),
    }
}

/// Checks one value of parameter `name` against its domain, and against the range a road
/// vehicle can have (`config::bounds`: a speed of 1e8 m/s would ask for a terabyte road).
pub fn check_value(key: &str, name: &str, v: f64) -> Result<()> {
    use crate::config::bounds as b;
    let range = match name.split('[').next().unwrap_or(name) {
        "speed" => Some((b::SPEED_MPS, "m/s")),
        "tau" => Some((b::TAU_S, "s")),
        "c" => Some((b::UNEVENNESS_M3, "m³")),
        "gamma" | "alpha" => Some((b::GAIN_PER_S, "1/s")),
        "k_susp_scale" | "b_susp_scale" | "k_seat_scale" | "b_seat_scale" => {
            Some((b::PASSIVE_SCALE, "(factor)"))
        }
        _ => None,
    };
    let (lo, open) = domain(name);
    if !v.is_finite() || v < lo || (open && v == lo) {
        let rel = if open { ">" } else { "≥" };
        return Err(Error::param(
            key,
            format!(
                "value {} is outside the parameter's domain (must be finite and {rel} {lo})",
                // NaN as NaN (the tables' `fmt` writes it as a dash, which reads as no value).
                crate::config::bounds::show(v)
            ),
        ));
    }
    match range {
        Some((r, unit)) => b::within(key, v, r, unit),
        None => Ok(()),
    }
}

/// The canonical dimension order of the swept parameters (see `PARAM_NAMES`).
pub fn swept_names(sw: &SweepConfig) -> Vec<String> {
    crate::sweep::config::PARAM_NAMES
        .iter()
        .filter(|n| sw.params.0.get(**n).is_some_and(ParamSpec::is_swept))
        .map(|n| n.to_string())
        .collect()
}

fn check_spec(cfg: &Config, name: &str, spec: &ParamSpec, sampling: Sampling) -> Result<()> {
    let key = format!("sweep.params.{name}");
    let stats_err = |e: crate::stats::StatsError| Error::param(&key, e.to_string());
    match spec {
        ParamSpec::Fixed(v) => check_value(&key, name, *v),
        ParamSpec::Uniform { lo, hi, levels } | ParamSpec::LogUniform { lo, hi, levels } => {
            let t = match spec {
                ParamSpec::Uniform { .. } => crate::stats::Transform::Uniform { lo: *lo, hi: *hi },
                _ => crate::stats::Transform::LogUniform { lo: *lo, hi: *hi },
            };
            t.validate().map_err(stats_err)?;
            check_value(&format!("{key}.lo"), name, *lo)?;
            check_value(&format!("{key}.hi"), name, *hi)?;
            if sampling == Sampling::Grid && levels.is_none() {
                return Err(Error::param(
                    &key,
                    "grid sampling needs `levels = L` for a range (L values from lo to hi)",
                ));
            }
            if sampling != Sampling::Grid && levels.is_some() {
                return Err(Error::param(
                    format!("{key}.levels"),
                    format!(
                        "`levels` only applies to grid sampling, not `{}`",
                        sampling.name()
                    ),
                ));
            }
            Ok(())
        }
        ParamSpec::Normal { mean, std } => {
            crate::stats::Transform::Normal {
                mean: *mean,
                std: *std,
            }
            .validate()
            .map_err(stats_err)?;
            if sampling == Sampling::Grid {
                return Err(Error::param(
                    &key,
                    "a normal distribution has no ends to put grid levels at; use a uniform \
                     range with `levels` or a `list`",
                ));
            }
            Ok(())
        }
        ParamSpec::List(v) => {
            if v.is_empty() {
                return Err(Error::param(&key, "empty list"));
            }
            v.iter().try_for_each(|&x| check_value(&key, name, x))
        }
        ParamSpec::Classes(v) => {
            if name != "c" {
                return Err(Error::param(&key, "ISO 8608 classes apply to `c` only"));
            }
            if v.is_empty() {
                return Err(Error::param(&key, "empty class list"));
            }
            for class in v {
                c_of_class(class, cfg.road.w).map_err(|e| Error::param(&key, e.to_string()))?;
            }
            Ok(())
        }
    }
}

/// The most sample points a sweep may have: each point's roads and draws are indexed by
/// the generator's 32-bit counters, 64 counters per point.
pub const MAX_POINTS: u64 = u32::MAX as u64 / 64;

/// The most bootstrap resamples of the Sobol' intervals: 10⁵ put the 2.5 % percentile's
/// Monte Carlo error far below the interval's width; more only costs memory (each resample
/// holds a copy of the index estimates).
pub const MAX_RESAMPLES: usize = 100_000;

/// Checks the sweep section `sw` of config `cfg`.
pub fn validate_sweep(cfg: &Config, sw: &SweepConfig) -> Result<()> {
    for key in ["c", "class"] {
        if cfg.road.profile.is_some() && sw.params.0.contains_key(key) {
            return Err(Error::param(
                format!("sweep.params.{key}"),
                "the road is the measured profile of `road.profile`, which C does not shape: \
                 sweeping it would only relabel the same roads (sweep speed or gains instead)",
            ));
        }
    }
    check_instances(sw)?;
    for (name, spec) in &sw.params.0 {
        check_spec(cfg, name, spec, sw.sampling)?;
    }
    check_dimensions(sw)?;
    check_scenarios(cfg, sw)?;
    check_outputs(sw)?;
    if sw.output.metric_precision == crate::sweep::config::MetricPrecision::F32
        && sw.output.format == crate::sweep::config::TableFormat::Csv
    {
        return Err(Error::param(
            "sweep.output.metric_precision",
            "\"f32\" applies to Parquet tables only (a CSV table writes every digit of the \
             f64 values): set `format = \"parquet\"` or remove `metric_precision`",
        ));
    }
    // `[sweep.output] columns`: every name matches, nothing read is dropped.
    super::columns::layout(cfg, sw).map(|_| ())
}

/// The instance count and batch size.
fn check_instances(sw: &SweepConfig) -> Result<()> {
    match (sw.sampling, sw.instances) {
        (Sampling::Grid, _) => {}
        (_, None) => {
            return Err(Error::param(
                "sweep.instances",
                "missing: how many sample points (roads) to run",
            ))
        }
        _ => {}
    }
    if let Some(n) = sw.instances {
        if n == 0 {
            return Err(Error::param(
                "sweep.instances",
                "zero instances: a sweep needs at least one",
            ));
        }
        if n > MAX_POINTS {
            return Err(Error::param(
                "sweep.instances",
                format!(
                    "{n} is more than the generator's counters can index (at most {MAX_POINTS} \
                     sample points)"
                ),
            ));
        }
        if sw.sampling == Sampling::Saltelli && n < 2 {
            return Err(Error::param(
                "sweep.instances",
                "saltelli needs a base size of at least 2",
            ));
        }
    }
    if sw.batch == 0 {
        return Err(Error::param("sweep.batch", "must be ≥ 1"));
    }
    for (g, parts) in [("gamma", "gamma[0]"), ("alpha", "alpha[0]")] {
        let indexed = (0..3).any(|i| sw.params.0.contains_key(&format!("{g}[{i}]")));
        if sw.params.0.contains_key(g) && indexed {
            return Err(Error::param(
                format!("sweep.params.{g}"),
                format!("`{g}` sets all three gains; it cannot be combined with `{parts}`…"),
            ));
        }
    }
    Ok(())
}

/// The number of swept dimensions and the grid's cells.
fn check_dimensions(sw: &SweepConfig) -> Result<()> {
    let d = swept_names(sw).len();
    let (max, what) = match sw.sampling {
        Sampling::Random | Sampling::LatinHypercube => (MAX_RANDOM_DIM, "random/latin_hypercube"),
        Sampling::Sobol => (MAX_SOBOL_DIM, "sobol"),
        Sampling::Saltelli => (MAX_SALTELLI_DIM, "saltelli"),
        Sampling::Grid => (usize::MAX, "grid"),
    };
    if d > max {
        return Err(Error::param(
            "sweep.params",
            format!("{d} swept parameters; {what} sampling supports at most {max}"),
        ));
    }
    if sw.sampling == Sampling::Saltelli && d == 0 {
        return Err(Error::param(
            "sweep.sampling",
            "saltelli needs at least one swept parameter to have indices of",
        ));
    }
    if sw.sampling == Sampling::Grid {
        let cells = grid_cells(sw)?;
        if let Some(n) = sw.instances {
            if n % cells != 0 {
                return Err(Error::param(
                    "sweep.instances",
                    format!("grid sampling: {n} is not a multiple of the {cells} grid cells"),
                ));
            }
        }
    }

    Ok(())
}

/// The scenarios: names, overrides that [sweep.params] also sets, controller values.
fn check_scenarios(cfg: &Config, sw: &SweepConfig) -> Result<()> {
    let mut names = BTreeSet::new();
    for (k, s) in sw.scenario.iter().enumerate() {
        let key = format!("sweep.scenario[{k}]");
        if s.name.is_empty()
            || !s
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        {
            return Err(Error::param(
                format!("{key}.name"),
                format!("`{}`: use letters, digits, `_` or `-`", s.name),
            ));
        }
        if !names.insert(s.name.clone()) {
            return Err(Error::param(
                format!("{key}.name"),
                format!("scenario `{}` named twice", s.name),
            ));
        }
        let overrides = [
            ("gamma", s.gamma.is_some()),
            ("alpha", s.alpha.is_some()),
            ("tau", s.tau.is_some()),
            ("force_limit", s.force_limit.is_some()),
        ];
        for (field, set) in overrides {
            let swept = sw.params.0.keys().any(|p| p.starts_with(field));
            if set && swept {
                return Err(Error::param(
                    format!("{key}.{field}"),
                    format!(
                        "scenario `{}` sets `{field}`, which [sweep.params] also sets; keep one",
                        s.name
                    ),
                ));
            }
        }
        for (field, v) in [("gamma", s.gamma), ("alpha", s.alpha)] {
            for x in v.into_iter().flatten() {
                check_value(&format!("{key}.{field}"), field, x)?;
            }
        }
        if let Some(t) = s.tau {
            check_value(&format!("{key}.tau"), "tau", t)?;
        }
        if let Some(f) = s.force_limit {
            check_value(&format!("{key}.force_limit"), "force_limit", f)?;
        }
        let kind = s.controller.unwrap_or(cfg.controller.kind);
        let tau = s.tau.unwrap_or(cfg.controller.tau);
        if kind == ControllerKind::SlidingMode && tau <= 0.0 && !sw.params.0.contains_key("tau") {
            return Err(Error::param(
                format!("{key}.tau"),
                "the sliding-mode controller needs τ > 0",
            ));
        }
    }

    Ok(())
}

/// The exceedance thresholds, sensitivity outputs and report settings.
fn check_outputs(sw: &SweepConfig) -> Result<()> {
    let e = &sw.exceedance;
    if !(e.level > 0.0 && e.level < 1.0) {
        return Err(Error::param(
            "sweep.exceedance.level",
            format!("{} is not in (0, 1)", e.level),
        ));
    }
    for (k, v) in [
        ("comfort_a_w", e.comfort_a_w),
        ("actuator_force", e.actuator_force),
        ("travel", e.travel),
    ] {
        if let Some(v) = v {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::param(
                    format!("sweep.exceedance.{k}"),
                    format!("threshold {v} must be finite and > 0"),
                ));
            }
        }
    }
    for &t in &e.fdp_hours {
        if !(t.is_finite() && t > 0.0) {
            return Err(Error::param(
                "sweep.exceedance.fdp_hours",
                format!("exposure time {t} h must be finite and > 0"),
            ));
        }
    }
    for (k, x) in e.extra.iter().enumerate() {
        let key = format!("sweep.exceedance.extra[{k}]");
        known_metric(&key, &x.metric)?;
        if x.above.is_some() == x.below.is_some() {
            return Err(Error::param(key, "give exactly one of `above` and `below`"));
        }
    }
    for m in &sw.sensitivity.outputs {
        known_metric("sweep.sensitivity.outputs", m)?;
    }
    if sw.sampling == Sampling::Saltelli && sw.sensitivity.resamples < 100 {
        return Err(Error::param(
            "sweep.sensitivity.resamples",
            "at least 100 bootstrap resamples are needed for percentile intervals",
        ));
    }
    check_report(sw)
}

/// The bootstrap's size and the report's metrics and FDP curves.
fn check_report(sw: &SweepConfig) -> Result<()> {
    if sw.sensitivity.resamples > MAX_RESAMPLES {
        return Err(Error::param(
            "sweep.sensitivity.resamples",
            format!(
                "{} bootstrap resamples is more than the {MAX_RESAMPLES} the intervals can use",
                sw.sensitivity.resamples
            ),
        ));
    }
    if sw.report.metrics.is_empty() {
        return Err(Error::param(
            "sweep.report.metrics",
            "an empty list would leave the report's tables and histograms empty: name the \
             metric columns to show (e.g. [\"seat.a_w\"]), or leave the key out for the defaults",
        ));
    }
    for m in &sw.report.metrics {
        known_metric("sweep.report.metrics", m)?;
    }
    for &h in &sw.report.fdp_curves_h {
        if !(h.is_finite() && h > 0.0 && h <= 24.0) {
            return Err(Error::param(
                "sweep.report.fdp_curves_h",
                format!(
                    "exposure time {} h is outside (0, 24] h, where the FDP boundaries are defined",
                    crate::config::bounds::show(h)
                ),
            ));
        }
    }
    Ok(())
}

/// Refuses `m` at `key` unless it is a metric column.
fn known_metric(key: &str, m: &str) -> Result<()> {
    if metric_names().iter().any(|n| n == m) {
        Ok(())
    } else {
        Err(Error::param(
            key,
            format!("unknown metric column `{m}` (e.g. seat.a_w, pelvis.fdp_hours)"),
        ))
    }
}

/// The number of cells of the grid (the product of the levels), refused beyond
/// [`MAX_POINTS`] before it can overflow.
pub fn grid_cells(sw: &SweepConfig) -> Result<u64> {
    let levels = grid_levels(sw)?;
    let cells = levels.iter().try_fold(1u64, |acc, &l| {
        acc.checked_mul(l as u64).filter(|&c| c <= MAX_POINTS)
    });
    cells.ok_or_else(|| {
        let shown: Vec<String> = levels.iter().map(|l| l.to_string()).collect();
        Error::param(
            "sweep.params",
            format!(
                "grid sampling: {} levels make more cells than the generator's counters can \
                 index (at most {MAX_POINTS} sample points)",
                shown.join(" × ")
            ),
        )
    })
}

/// Number of levels of each swept parameter on a grid.
pub fn grid_levels(sw: &SweepConfig) -> Result<Vec<usize>> {
    swept_names(sw)
        .iter()
        .map(|n| match &sw.params.0[n] {
            ParamSpec::List(v) => Ok(v.len()),
            ParamSpec::Classes(v) => Ok(v.len()),
            ParamSpec::Uniform {
                levels: Some(l), ..
            }
            | ParamSpec::LogUniform {
                levels: Some(l), ..
            } => Ok(*l),
            _ => Err(Error::param(
                format!("sweep.params.{n}"),
                "grid sampling needs a list, classes, or a range with `levels`",
            )),
        })
        .collect()
}
