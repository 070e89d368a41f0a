//! The `[optimize]` table of a configuration file: robust design of controller gains (or any
//! other parameter a `[sweep.params]` entry can set) over the road distribution of the
//! file's `[sweep]` section, read by `ridesweep optimize`.
//!
//! ```toml
//! [optimize]
//! seed = 1                      # CMA-ES seed
//! population = 6                # candidates per generation
//! generations = 6
//! roads = 16                    # roads per candidate in generation 0 …
//! roads_max = 64                # … growing by roads_growth per generation up to this
//! roads_growth = 1.5
//! out_of_sample_roads = 320     # fresh roads for the honest answer
//! objective = { metric = "seat.a_w", measure = "quantile", q = 0.95 }
//!
//! [optimize.front]              # ε-constraint fronts (`--front NAME=LO..HI:N`)
//! generations = 2               # per point, warm-started from the previous point
//! out_of_sample_roads = 320     # fresh roads of every point's check
//!
//! [optimize.variables]
//! gamma = { lo = 50.0, hi = 1000.0, scale = "log", start = 500.0 }   # 1/s
//! b_susp_scale = { lo = 0.5, hi = 2.0, scale = "log" }   # - × model.b_susp (default start 1)
//!
//! [[optimize.constraint]]
//! name = "travel"
//! metric = "max_travel.peak"    # m: the largest corner's peak travel
//! above = 0.1                   # P(metric > 0.1 m) ≤ p …
//! p = 0.01                      # … judged with the sweep's interval's upper bound
//! ```
//!
//! This file holds the schema and the checks that need nothing but the table itself; the
//! metric names and the variables' domains are checked by `optimize::validate`, which knows
//! the model's metric columns.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// Names of the parameters a design variable may be (the controller settings and the passive
/// suspension / seat factors `*_scale` a `[sweep.params]` entry sets; C and speed belong to
/// the road distribution, not the design).
pub const DESIGN_NAMES: &[&str] = design_names();

/// `[sweep.params]`'s names less the road distribution's (`c`, `speed` before them, `class`
/// after), so that the two lists cannot drift apart.
const fn design_names() -> &'static [&'static str] {
    let (_, after_road) = super::sweep_schema::PARAM_NAMES.split_at(2);
    let (controller, _) = after_road.split_at(after_road.len() - 1);
    controller
}

/// The `[optimize]` table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OptimizeConfig {
    /// Seed of the CMA-ES sampler (u32). Default 1. The roads come from `[sweep] seed`; the
    /// out-of-sample roads from it too, through their own stream (`rng::Stream::OutOfSample`).
    #[serde(default = "default_seed")]
    pub seed: u32,
    /// Candidates per generation (CMA-ES λ, ≥ 2). Default 4 + ⌊3 ln d⌋ for d variables,
    /// the CMA-ES default (Hansen): 8 for 4 variables.
    #[serde(default)]
    pub population: Option<usize>,
    /// Generations of the main search. Default 10: enough for 2–4 variables to settle with
    /// the default population; the cost is population × roads × generations instances.
    #[serde(default = "default_generations")]
    pub generations: usize,
    /// Roads per candidate in generation 0. Default 32. Every candidate of a generation
    /// drives the same roads (common random numbers).
    #[serde(default = "default_roads")]
    pub roads: u64,
    /// Most roads per candidate (the road set grows towards it). Default: `roads` (no growth).
    #[serde(default)]
    pub roads_max: Option<u64>,
    /// Factor by which the road count grows per generation (≥ 1). Default 1.0 (fixed road
    /// count). Roads are a growing prefix of one road sequence: generation g drives roads
    /// 0 … n_g − 1.
    #[serde(default = "default_growth")]
    pub roads_growth: f64,
    /// Fresh roads on which the start and the best design are re-evaluated (never seen by the
    /// search). Default 320: with no exceedance the 95 % rule-of-three bound is 3/320 < 1 %,
    /// so a 1 % chance constraint can be shown to hold.
    #[serde(default = "default_oos")]
    pub out_of_sample_roads: u64,
    /// Initial CMA-ES step size in the unit cube of the variables. Default 0.25: a quarter of
    /// each range (log range for log-scaled variables).
    #[serde(default = "default_sigma")]
    pub sigma0: f64,
    /// Stability margin, 1/s: a candidate whose linearised closed loop has an eigenvalue with
    /// Re λ > −margin is rejected before any simulation. Default 0.0 (any stable design).
    #[serde(default)]
    pub stability_margin: f64,
    /// The objective (minimised): a risk measure of one metric across the roads.
    pub objective: RiskSpec,
    /// The design variables, by parameter name ([`DESIGN_NAMES`]).
    pub variables: BTreeMap<String, Variable>,
    /// Constraints (chance or risk), each with a name that `--front NAME=LO..HI:N` steps.
    #[serde(default, rename = "constraint")]
    pub constraints: Vec<ConstraintSpec>,
    /// Settings of the ε-constraint fronts (`--front`).
    #[serde(default)]
    pub front: FrontConfig,
}

fn default_seed() -> u32 {
    1
}
fn default_generations() -> usize {
    10
}
fn default_roads() -> u64 {
    32
}
fn default_growth() -> f64 {
    1.0
}
fn default_oos() -> u64 {
    320
}
fn default_sigma() -> f64 {
    0.25
}

/// How a variable's range maps onto the optimiser's unit interval.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Scale {
    /// x = lo + u (hi − lo).
    #[default]
    Linear,
    /// ln x = ln lo + u (ln hi − ln lo) (0 < lo): for ranges spanning decades (Γ, τ).
    Log,
}

/// One design variable.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Variable {
    /// Lower bound, in the parameter's unit (`sweep::config::param_unit`).
    pub lo: f64,
    /// Upper bound (> lo), same unit.
    pub hi: f64,
    /// Scale. Default linear.
    #[serde(default)]
    pub scale: Scale,
    /// Starting value (the first CMA-ES mean, and the "start" of the report). Default: the
    /// file's own value of the parameter, clamped into [lo, hi].
    #[serde(default)]
    pub start: Option<f64>,
}

/// A risk measure of a metric across the road distribution.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Measure {
    /// The mean (expected value).
    #[default]
    Mean,
    /// The q-quantile (type 7, as the sweep's summaries).
    Quantile,
    /// CVaR_q: the mean of the worst (1 − q) share of roads.
    Cvar,
}

impl Measure {
    /// Name in the file.
    pub fn name(self) -> &'static str {
        match self {
            Measure::Mean => "mean",
            Measure::Quantile => "quantile",
            Measure::Cvar => "cvar",
        }
    }
}

/// The objective: `measure` (with `q`) of `metric` across the roads.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RiskSpec {
    /// A metric column of instances.csv (e.g. `seat.a_w`) or a corner maximum
    /// `max_{travel,tyre_force,actuator_force}.{rms,peak}`.
    pub metric: String,
    /// Risk measure. Default mean.
    #[serde(default)]
    pub measure: Measure,
    /// Probability level of `quantile` and `cvar`, in (0, 1). Default 0.95.
    #[serde(default)]
    pub q: Option<f64>,
}

impl RiskSpec {
    /// q, with its default.
    pub fn q(&self) -> f64 {
        self.q.unwrap_or(0.95)
    }

    /// "P95 seat.a_w", "mean seat.a_w", "CVaR95 seat.a_w".
    pub fn label(&self) -> String {
        let pct = percent_label(self.q());
        match self.measure {
            Measure::Mean => format!("mean {}", self.metric),
            Measure::Quantile => format!("P{pct} {}", self.metric),
            Measure::Cvar => format!("CVaR{pct} {}", self.metric),
        }
    }
}

/// q as a percentage for a label: `95`, `99.9`, and for levels that six decimals would
/// round to 0 or blur (q = 1e-300) the exponent form `1e-298`, never "P0".
fn percent_label(q: f64) -> String {
    let p = q * 100.0;
    let rounded = (p * 1e6).round() / 1e6;
    if rounded != 0.0 && ((rounded - p) / p).abs() < 1e-9 {
        return format!("{rounded}");
    }
    // Six significant digits in exponent form, trailing zeros dropped: 1e-298, 2.5e-9.
    let e = format!("{p:.5e}");
    match e.split_once('e') {
        Some((m, x)) if m.contains('.') => {
            format!("{}e{x}", m.trim_end_matches('0').trim_end_matches('.'))
        }
        _ => e,
    }
}

/// Whether `name` can name a constraint: letters, digits and `_` only, as the message says,
/// since the name becomes history.csv's column names (`NAME.value`) and `--front NAME=…`;
/// a comma, newline or tab would break the header the resume reads back.
pub fn is_constraint_name(name: &str) -> bool {
    !name.is_empty() && name.chars().all(|c| c.is_alphanumeric() || c == '_')
}

/// One constraint: a chance constraint P(metric > above) ≤ p (set `above` and `p`), or a
/// risk constraint measure(metric) ≤ limit (set `measure`, `q` and `limit` or
/// `limit_vs_passive`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConstraintSpec {
    /// Name (report columns, `--front NAME=…`).
    pub name: String,
    /// Metric, as in [`RiskSpec::metric`].
    pub metric: String,
    /// Chance constraint: the threshold, in the metric's unit.
    #[serde(default)]
    pub above: Option<f64>,
    /// Chance constraint: the largest allowed probability, in (0, 1). Judged with the
    /// upper bound of the interval the sweep reports (`[sweep.exceedance] level`, `method`).
    #[serde(default)]
    pub p: Option<f64>,
    /// Risk constraint: its measure.
    #[serde(default)]
    pub measure: Option<Measure>,
    /// Risk constraint: q of `quantile` / `cvar`. Default 0.95.
    #[serde(default)]
    pub q: Option<f64>,
    /// Risk constraint: the limit, in the metric's unit.
    #[serde(default)]
    pub limit: Option<f64>,
    /// Risk constraint: the limit as a multiple of the passive car's value of the same
    /// measure on the same roads (computed in the same batch).
    #[serde(default)]
    pub limit_vs_passive: Option<f64>,
}

impl ConstraintSpec {
    /// Whether it is a chance constraint.
    pub fn is_chance(&self) -> bool {
        self.above.is_some()
    }

    /// Its risk measure (risk constraints).
    pub fn risk(&self) -> RiskSpec {
        RiskSpec {
            metric: self.metric.clone(),
            measure: self.measure.unwrap_or_default(),
            q: self.q,
        }
    }
}

/// Settings of the ε-constraint fronts.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrontConfig {
    /// Generations of each front point's search (≥ 1), each point warm-started from the
    /// previous point's best or least-infeasible candidate (the first point from the main
    /// search's), mean there, step `sigma0 / 2`. Default 2: the warm start has found the
    /// region; a few generations move along the front.
    #[serde(default = "default_front_generations")]
    pub generations: usize,
    /// Fresh roads of the fronts' out-of-sample check (every point of every front on the
    /// same roads, with the passive car), count. Default 320: with no exceedance the 95 %
    /// rule-of-three upper bound is 3/320 < 1 %, so a 1 % chance constraint can be shown
    /// to hold at a front point; 100 roads cannot show a 1 % bound at all (3/100 = 3 %).
    #[serde(default = "default_oos")]
    pub out_of_sample_roads: u64,
}

fn default_front_generations() -> usize {
    2
}

impl Default for FrontConfig {
    fn default() -> Self {
        FrontConfig {
            generations: default_front_generations(),
            out_of_sample_roads: default_oos(),
        }
    }
}

impl OptimizeConfig {
    /// Population size, with its default.
    pub fn population(&self) -> usize {
        self.population
            .unwrap_or_else(|| 4 + (3.0 * (self.variables.len().max(1) as f64).ln()) as usize)
    }

    /// Most roads per candidate.
    pub fn roads_max(&self) -> u64 {
        self.roads_max.unwrap_or(self.roads).max(self.roads)
    }

    /// Roads per candidate in generation g: roads · growth^g, rounded, at most roads_max.
    pub fn roads_at(&self, g: usize) -> u64 {
        let n = (self.roads as f64 * self.roads_growth.powi(g as i32)).round();
        (n as u64).clamp(self.roads, self.roads_max())
    }
}

/// The most roads of one road set (`roads`, `roads_max`, `out_of_sample_roads`, the fronts'):
/// the road sets are drawn by the sweep's generator, whose counters index at most
/// u32::MAX / 64 sample points (`sweep::validate::MAX_POINTS`; a test keeps them equal).
pub const MAX_ROADS: u64 = u32::MAX as u64 / 64;

/// The most instances of one backend batch (a generation's population × roads, a check's
/// designs and passive car × fresh roads): what the other commands hold in memory at once
/// (`cli::common::MAX_HELD_INSTANCES`, 2²⁰; a test keeps them equal); a batch holds
/// every instance's metric row.
pub const MAX_BATCH_INSTANCES: u64 = 1 << 20;

/// The most candidates of one search (population × generations): history.csv holds every
/// one and is rewritten after each generation; 10⁶ rows are about 300 MB.
pub const MAX_CANDIDATES: u64 = 1_000_000;

/// Refuses a road count above [`MAX_ROADS`], naming `key`.
fn road_count(key: &str, n: u64) -> Result<()> {
    if n > MAX_ROADS {
        return Err(Error::param(
            key,
            format!(
                "{n} roads: more than the road generator's counters can index (at most \
                 {MAX_ROADS})"
            ),
        ));
    }
    Ok(())
}

/// Refuses a batch of `designs` × `roads` instances above [`MAX_BATCH_INSTANCES`]; `what`
/// says which counts make it (the keys to change).
pub fn batch_size(key: &str, what: &str, designs: u64, roads: u64) -> Result<()> {
    let n = designs.saturating_mul(roads);
    if n > MAX_BATCH_INSTANCES {
        return Err(Error::param(
            key,
            format!(
                "{what} = {designs} × {roads} = {n} instances in one batch, more than the \
                 {MAX_BATCH_INSTANCES} one batch may hold"
            ),
        ));
    }
    Ok(())
}

/// Every count of the table against what the command can hold, before any road is drawn
/// (a count of 10¹² must not abort an allocation, and one of 10¹⁵ fresh roads must not be
/// found only after the whole search).
pub fn check_counts(o: &OptimizeConfig) -> Result<()> {
    let pop = o.population() as u64;
    road_count("optimize.roads", o.roads)?;
    if let Some(m) = o.roads_max {
        road_count("optimize.roads_max", m)?;
    }
    road_count("optimize.out_of_sample_roads", o.out_of_sample_roads)?;
    road_count(
        "optimize.front.out_of_sample_roads",
        o.front.out_of_sample_roads,
    )?;
    batch_size(
        "optimize.population",
        "a generation's candidates × roads (optimize.population × optimize.roads_max)",
        pop,
        o.roads_max(),
    )?;
    let gens = o.generations.max(o.front.generations) as u64;
    if pop.saturating_mul(gens) > MAX_CANDIDATES {
        return Err(Error::param(
            if o.generations >= o.front.generations {
                "optimize.generations"
            } else {
                "optimize.front.generations"
            },
            format!(
                "{gens} generations × {pop} candidates: more than the {MAX_CANDIDATES} \
                 candidates one search may record in its history"
            ),
        ));
    }
    // The main check: start, best and the passive car on the fresh roads.
    batch_size(
        "optimize.out_of_sample_roads",
        "the check's designs × fresh roads (start, best, passive × optimize.out_of_sample_roads)",
        3,
        o.out_of_sample_roads,
    )
}

fn prob(key: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 && v < 1.0 {
        Ok(())
    } else {
        Err(Error::param(
            key,
            format!("{v} must lie strictly between 0 and 1"),
        ))
    }
}

/// Checks of the table on its own (keys `optimize.…`): variable names and bounds, counts,
/// probabilities, and that each constraint is one kind or the other.
pub fn validate_optimize(o: &OptimizeConfig) -> Result<()> {
    check_variables(o)?;
    check_search_sizes(o)?;
    // sigma0's and stability_margin's ranges: `optimize::validate::check_steps`, beside
    // the variables' (they use `config::bounds`, which imports the schema that imports
    // this file: an import loop).
    if let Some(q) = o.objective.q {
        prob("optimize.objective.q", q)?;
    }
    let mut seen = Vec::new();
    for (i, c) in o.constraints.iter().enumerate() {
        check_constraint(i, c, &mut seen)?;
    }
    if o.front.out_of_sample_roads < 2 {
        return Err(Error::param(
            "optimize.front.out_of_sample_roads",
            "needs at least 2 roads",
        ));
    }
    if o.front.generations == 0 {
        return Err(Error::param(
            "optimize.front.generations",
            "needs at least 1 per front point",
        ));
    }
    check_counts(o)
}

/// The design variables: at least one, each a design parameter with finite bounds (lo > 0
/// on a log scale) and its start inside them, no two setting the same gains.
fn check_variables(o: &OptimizeConfig) -> Result<()> {
    if o.variables.is_empty() {
        return Err(Error::param(
            "optimize.variables",
            "no design variable: name at least one (e.g. gamma = { lo = 50.0, hi = 1000.0, \
             scale = \"log\" })",
        ));
    }
    for (name, v) in &o.variables {
        check_variable(name, v)?;
    }
    let whole = |a: &str, b: &str| -> bool {
        // gamma and gamma[i] set the same thing.
        a != b && (a.starts_with(b) || b.starts_with(a))
    };
    let names: Vec<&String> = o.variables.keys().collect();
    for (i, a) in names.iter().enumerate() {
        for b in &names[i + 1..] {
            if whole(a, b) {
                return Err(Error::param(
                    format!("optimize.variables.{b}"),
                    format!("`{a}` and `{b}` set the same gains: keep one"),
                ));
            }
        }
    }
    Ok(())
}

/// One design variable: a design parameter's name, finite lo < hi, lo > 0 on a log scale,
/// the start (if any) within the bounds.
fn check_variable(name: &str, v: &Variable) -> Result<()> {
    let key = format!("optimize.variables.{name}");
    if !DESIGN_NAMES.contains(&name) {
        return Err(Error::param(
            &key,
            format!(
                "`{name}` is not a design parameter (expected one of {})",
                DESIGN_NAMES.join(", ")
            ),
        ));
    }
    if !(v.lo.is_finite() && v.hi.is_finite() && v.lo < v.hi) {
        return Err(Error::param(
            &key,
            format!("needs finite lo < hi, got lo = {}, hi = {}", v.lo, v.hi),
        ));
    }
    if v.scale == Scale::Log && v.lo <= 0.0 {
        return Err(Error::param(
            format!("{key}.lo"),
            format!("a log scale needs lo > 0, got {}", v.lo),
        ));
    }
    if let Some(s) = v.start {
        if !(s >= v.lo && s <= v.hi) {
            return Err(Error::param(
                format!("{key}.start"),
                format!("{s} lies outside [{}, {}]", v.lo, v.hi),
            ));
        }
    }
    Ok(())
}

/// The search's sizes: population, generations, roads (and their growth), fresh roads.
fn check_search_sizes(o: &OptimizeConfig) -> Result<()> {
    if o.population() < 2 {
        return Err(Error::param(
            "optimize.population",
            "needs at least 2 candidates",
        ));
    }
    if o.generations == 0 {
        return Err(Error::param("optimize.generations", "needs at least 1"));
    }
    if o.roads < 2 {
        return Err(Error::param(
            "optimize.roads",
            "needs at least 2 roads per candidate",
        ));
    }
    if let Some(m) = o.roads_max {
        if m < o.roads {
            return Err(Error::param(
                "optimize.roads_max",
                format!("{m} is below optimize.roads = {}", o.roads),
            ));
        }
    }
    if !(o.roads_growth.is_finite() && o.roads_growth >= 1.0) {
        return Err(Error::param(
            "optimize.roads_growth",
            format!("{} must be ≥ 1 (the road set only grows)", o.roads_growth),
        ));
    }
    if o.out_of_sample_roads < 2 {
        return Err(Error::param(
            "optimize.out_of_sample_roads",
            "needs at least 2 roads",
        ));
    }
    Ok(())
}

/// The `i`-th constraint: a valid name not in `seen` (where it is then added), and one
/// kind, chance or risk, with that kind's keys only.
fn check_constraint<'a>(i: usize, c: &'a ConstraintSpec, seen: &mut Vec<&'a String>) -> Result<()> {
    let key = format!("optimize.constraint.{}", c.name);
    // By position: a bad name cannot find its own block (`optimize_key_line`).
    let name_key = format!("optimize.constraint[{i}].name");
    if !is_constraint_name(&c.name) {
        return Err(Error::param(
            &name_key,
            format!("{:?}: a name needs letters, digits or _ only", c.name),
        ));
    }
    if seen.contains(&&c.name) {
        return Err(Error::param(
            &name_key,
            format!("`{}` is named twice", c.name),
        ));
    }
    seen.push(&c.name);
    let risk = c.measure.is_some() || c.limit.is_some() || c.limit_vs_passive.is_some();
    match (c.is_chance(), risk) {
        (true, true) => Err(Error::param(
            &key,
            "is both a chance constraint (above, p) and a risk constraint (measure, \
             limit): give one",
        )),
        (false, false) => Err(Error::param(
            &key,
            "needs `above` and `p` (P(metric > above) ≤ p) or `measure` with `limit` \
             or `limit_vs_passive`",
        )),
        (true, false) => check_chance_constraint(&key, c),
        (false, true) => check_risk_constraint(&key, c),
    }
}

/// A chance constraint's keys: a finite `above`, a probability `p`, no `q`.
fn check_chance_constraint(key: &str, c: &ConstraintSpec) -> Result<()> {
    let a = c.above.unwrap_or(f64::NAN);
    if !a.is_finite() {
        return Err(Error::param(format!("{key}.above"), "must be finite"));
    }
    match c.p {
        Some(p) => prob(&format!("{key}.p"), p)?,
        None => return Err(Error::param(format!("{key}.p"), "missing")),
    }
    if c.q.is_some() {
        return Err(Error::param(
            format!("{key}.q"),
            "belongs to risk constraints",
        ));
    }
    Ok(())
}

/// A risk constraint's keys: no `p`, one finite `limit` or positive `limit_vs_passive`,
/// `q` (if any) a probability.
fn check_risk_constraint(key: &str, c: &ConstraintSpec) -> Result<()> {
    if c.p.is_some() {
        return Err(Error::param(
            format!("{key}.p"),
            "belongs to chance constraints (with `above`)",
        ));
    }
    match (c.limit, c.limit_vs_passive) {
        (Some(_), Some(_)) => {
            return Err(Error::param(
                key,
                "give `limit` or `limit_vs_passive`, not both",
            ))
        }
        (None, None) => return Err(Error::param(key, "needs `limit` or `limit_vs_passive`")),
        (Some(l), None) if !l.is_finite() => {
            return Err(Error::param(format!("{key}.limit"), "must be finite"))
        }
        (None, Some(f)) if !(f.is_finite() && f > 0.0) => {
            return Err(Error::param(
                format!("{key}.limit_vs_passive"),
                "must be finite and > 0",
            ))
        }
        _ => {}
    }
    if let Some(q) = c.q {
        prob(&format!("{key}.q"), q)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(extra: &str) -> OptimizeConfig {
        toml::from_str(&format!(
            "objective = {{ metric = \"seat.a_w\", measure = \"quantile\", q = 0.95 }}\n\
             [variables]\ngamma = {{ lo = 50.0, hi = 1000.0, scale = \"log\" }}\n{extra}"
        ))
        .unwrap()
    }

    #[test]
    fn defaults_and_growth() {
        let mut o = table("");
        validate_optimize(&o).unwrap();
        assert_eq!(o.population(), 4);
        assert_eq!(o.roads_at(5), 32);
        // 320 fresh roads: the rule-of-three bound 3/320 < 1 % can show a 1 % constraint.
        assert_eq!(o.front.out_of_sample_roads, 320);
        assert!(3.0 / o.front.out_of_sample_roads as f64 <= 0.01);
        assert_eq!(o.front.generations, 2);
        o.roads = 10;
        o.roads_max = Some(40);
        o.roads_growth = 2.0;
        assert_eq!(
            (0..4).map(|g| o.roads_at(g)).collect::<Vec<_>>(),
            [10, 20, 40, 40]
        );
    }

    #[test]
    fn bad_tables_name_their_key() {
        let mut o = table("");
        o.variables.get_mut("gamma").unwrap().lo = 0.0;
        let e = validate_optimize(&o).unwrap_err().to_string();
        assert!(e.contains("optimize.variables.gamma.lo"), "{e}");
        let mut o = table("");
        o.variables.insert(
            "speed".into(),
            Variable {
                lo: 1.0,
                hi: 2.0,
                scale: Scale::Linear,
                start: None,
            },
        );
        let e = validate_optimize(&o).unwrap_err().to_string();
        assert!(e.contains("not a design parameter"), "{e}");
        let o = table("[[constraint]]\nname = \"t\"\nmetric = \"max_travel.peak\"\nabove = 0.1\n");
        let e = validate_optimize(&o).unwrap_err().to_string();
        assert!(e.contains("optimize.constraint.t.p"), "{e}");
        let o = table(
            "[[constraint]]\nname = \"t\"\nmetric = \"x\"\nabove = 0.1\np = 0.01\nlimit = 3.0\n",
        );
        assert!(validate_optimize(&o).is_err());
        let o = table("[front]\ngenerations = 0\n");
        let e = validate_optimize(&o).unwrap_err().to_string();
        assert!(e.contains("optimize.front.generations"), "{e}");
    }
}
