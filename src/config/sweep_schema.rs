//! The `[sweep]` section of a configuration file: how many instances, from which master
//! seed, sampled how, over which parameters, for which scenarios, and which exceedance
//! probabilities and sensitivities to report.
//!
//! The schema lives with the rest of the file's schema, in the config layer (`Config`
//! holds it); the sweep reaches it as `sweep::config`, and says how a parameter's spec
//! reads for people (`Display`, with the sweep's numbers for people) in
//! `sweep::param_text`.
//!
//! ```toml
//! [sweep]
//! instances = 1000            # sample points (roads); each runs once per scenario
//! seed = 1                    # master seed of road seeds and parameter sampling
//! sampling = "latin_hypercube"
//!
//! [sweep.params]
//! speed = { dist = "uniform", lo = 15.0, hi = 25.0 }    # m/s
//! c = { dist = "log_uniform", lo = 5e-7, hi = 2e-6 }    # m³
//! tau = 0.05                                            # s, fixed
//!
//! [[sweep.scenario]]
//! name = "passive"
//! controller = "passive"
//! [[sweep.scenario]]
//! name = "smc"
//! controller = "sliding_mode"
//! ```
//!
//! Every scenario sees the same sample points: the same road seeds and the same sampled
//! parameters (common random roads), so that a difference between scenarios is the
//! controller's and not road noise.
//!
//! The parameters ([`PARAM_NAMES`]); one not named keeps the rest of the file's value:
//!
//! | name | unit | default | what |
//! |---|---|---|---|
//! | `c` (or `class`) | m³ | `road.c` / `road.class` | unevenness index C (ISO 8608 classes by letter) |
//! | `speed` | m/s | `simulation.speed_mps` | forward speed |
//! | `gamma`, `gamma[i]` | 1/s | `controller.gamma` | sliding gains Γ (all three, or one) |
//! | `alpha`, `alpha[i]` | 1/s | `controller.alpha` | α (all three, or one) |
//! | `tau` | s | `controller.tau` | low-pass time constant of û_eq |
//! | `force_limit` | N per corner | `controller.force_limit` (none) | actuator saturation |
//! | `k_susp_scale` | - | 1 | factor on `model.k_susp` of all four corners (> 0) |
//! | `b_susp_scale` | - | 1 | factor on `model.b_susp` of all four corners (≥ 0) |
//! | `k_seat_scale` | - | 1 | factor on `model.k_seat` (> 0) |
//! | `b_seat_scale` | - | 1 | factor on `model.b_seat` (≥ 0) |
//!
//! The four factors default to 1 so that a file's own `[model]` is the car unless a sweep or
//! a design (`[optimize.variables]`) says otherwise; they are factors rather than absolute
//! values so that one range (e.g. 0.5–2) means the same on the paper's and the calibrated
//! car, and because the suspension has four corners with different springs that one factor
//! scales together. At most 1000 (`config::bounds::PASSIVE_SCALE`). Every backend applies
//! them per instance (`model::PassiveScales`), and the RK4 step limit is checked on the
//! scaled car before anything runs.

use std::collections::BTreeMap;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::controller_kind::ControllerKind;

/// Names of the parameters a sweep may vary, in the canonical order in which they take
/// the design's dimensions (so that the order of keys in the file never changes a result).
pub const PARAM_NAMES: [&str; 17] = [
    "c",
    "speed",
    "gamma",
    "gamma[0]",
    "gamma[1]",
    "gamma[2]",
    "alpha",
    "alpha[0]",
    "alpha[1]",
    "alpha[2]",
    "tau",
    "force_limit",
    // Factors on the passive suspension and the seat (`model::PassiveScales`): design
    // variables of the car itself, 1 = the file's `[model]`.
    "k_susp_scale",
    "b_susp_scale",
    "k_seat_scale",
    "b_seat_scale",
    // Reserved so that an ISO 8608 class list may be written under its own name.
    "class",
];

/// The sweepable names for a message, read from [`PARAM_NAMES`] so that the list cannot
/// drift from it: `c (or class), speed, gamma, gamma[0..2], …, b_seat_scale`.
fn sweepable_list() -> String {
    PARAM_NAMES
        .iter()
        .filter(|n| **n != "class" && !n.ends_with(']'))
        .map(|n| match *n {
            "c" => "c (or class)".to_string(),
            "gamma" | "alpha" => format!("{n}, {n}[0..2]"),
            other => other.to_string(),
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// Unit and meaning of each sweepable parameter (for messages and the report).
pub fn param_unit(name: &str) -> &'static str {
    match name {
        "c" | "class" => "m³ (unevenness index C; `class` picks ISO 8608 classes)",
        "speed" => "m/s",
        "tau" => "s",
        "force_limit" => "N per corner",
        "k_susp_scale" | "b_susp_scale" | "k_seat_scale" | "b_seat_scale" => "-",
        _ => "1/s",
    }
}

/// The `[sweep]` section.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepConfig {
    /// Number of sample points (roads with their sampled parameters); every point runs
    /// once per scenario, so a run has `instances × scenarios` simulations. For
    /// `saltelli` it is the base size n (n·(d+2) points; a power of two is best); for
    /// `grid` it may be left out (one road per grid cell) or be a multiple of the number of
    /// cells (that many roads per cell). No default: the cost of a sweep is the user's
    /// choice. Overridden by `ridesweep run --instances`.
    #[serde(default)]
    pub instances: Option<u64>,
    /// Master seed (u32). Road index i gets road seed `hash32(seed, Stream::RoadSeed, i)`;
    /// designs draw from `Stream::Sampling` with it. Default 1.
    #[serde(default = "default_seed")]
    pub seed: u32,
    /// How the swept parameters are sampled. Default `random`.
    #[serde(default)]
    pub sampling: Sampling,
    /// Instances per batch, the unit of progress that `--resume` keeps (one part file
    /// each). Default 128: a few seconds of CPU work, so an interruption loses little,
    /// while a 2000-instance sweep stays at a few dozen files. Backends with a smaller
    /// `max_batch` get it in smaller pieces.
    #[serde(default = "default_batch")]
    pub batch: usize,
    /// The swept (or fixed) parameters, by name (see [`PARAM_NAMES`]): a number fixes a
    /// value; a table gives a distribution (see [`ParamSpec`]). Parameters not named keep
    /// the value of the rest of the file.
    #[serde(default)]
    pub params: Params,
    /// Scenarios compared on common random roads. Default: one scenario named `base`
    /// with the file's own controller.
    #[serde(default)]
    pub scenario: Vec<ScenarioSpec>,
    /// Exceedance probabilities to report.
    #[serde(default)]
    pub exceedance: ExceedanceConfig,
    /// Sensitivity analysis.
    #[serde(default)]
    pub sensitivity: SensitivityConfig,
    /// What the report shows.
    #[serde(default)]
    pub report: ReportConfig,
    /// How the instance table is stored (`[sweep.output]`). Left out of the serialised
    /// form while it is the default, so that the identity of every run made before the
    /// table existed stays the same.
    #[serde(default, skip_serializing_if = "OutputConfig::is_default")]
    pub output: OutputConfig,
}

fn default_seed() -> u32 {
    1
}
fn default_batch() -> usize {
    128
}

/// How sample points are placed in the unit cube of the swept parameters.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Sampling {
    /// Independent uniform draws (stream `Sampling`, counter point·64 + dimension).
    #[default]
    Random,
    /// Latin hypercube: each of n strata of every parameter holds one point.
    LatinHypercube,
    /// Owen-scrambled Sobol' sequence (low discrepancy; n a power of two is best).
    Sobol,
    /// Saltelli design (A, B, AB_i) for first-order and total Sobol' indices.
    Saltelli,
    /// Full factorial grid: lists and class lists by their entries, uniform and
    /// log-uniform ranges by `levels` values from lo to hi inclusive.
    Grid,
}

impl Sampling {
    /// The name used in the file.
    pub fn name(self) -> &'static str {
        match self {
            Sampling::Random => "random",
            Sampling::LatinHypercube => "latin_hypercube",
            Sampling::Sobol => "sobol",
            Sampling::Saltelli => "saltelli",
            Sampling::Grid => "grid",
        }
    }
}

/// One parameter's value or distribution.
///
/// In the file: a number (`tau = 0.05`) is fixed; a table names a distribution:
/// `{ dist = "uniform", lo, hi }`, `{ dist = "log_uniform", lo, hi }` (0 < lo),
/// `{ dist = "normal", mean, std }`, `{ list = [..] }` (equally likely values) or, for C
/// only, `{ classes = ["A", "B"] }` (ISO 8608 classes, C = the class's geometric mean for
/// the road's waviness) or a single class `c = "B"`. Uniform and log-uniform take
/// `levels = L` for grid sampling. Units are those of the parameter ([`param_unit`]).
/// How it reads in reports and messages: its `Display`, in `sweep::param_text`.
#[derive(Clone, Debug, PartialEq)]
pub enum ParamSpec {
    /// The same value for every point.
    Fixed(f64),
    /// Uniform on [lo, hi).
    Uniform {
        lo: f64,
        hi: f64,
        levels: Option<usize>,
    },
    /// ln x uniform on [ln lo, ln hi).
    LogUniform {
        lo: f64,
        hi: f64,
        levels: Option<usize>,
    },
    /// Normal(mean, std); sampled values outside the parameter's domain are refused.
    Normal { mean: f64, std: f64 },
    /// One of the values, equally likely.
    List(Vec<f64>),
    /// One of the ISO 8608 classes, equally likely (C only).
    Classes(Vec<String>),
}

/// Distribution names accepted in `dist = "…"`.
pub const DIST_NAMES: &str = "uniform, log_uniform, normal, list, classes";

impl ParamSpec {
    /// Whether the parameter takes a design dimension.
    pub fn is_swept(&self) -> bool {
        match self {
            ParamSpec::Fixed(_) => false,
            ParamSpec::List(v) => v.len() > 1,
            ParamSpec::Classes(v) => v.len() > 1,
            _ => true,
        }
    }

    /// Parses the file's form; errors name `key` (e.g. `sweep.params.speed`).
    pub fn from_toml(key: &str, v: &toml::Value) -> Result<Self, String> {
        use toml::Value as V;
        match v {
            V::Float(_) | V::Integer(_) => Ok(ParamSpec::Fixed(toml_num(key, "value", v)?)),
            V::String(s) => Ok(ParamSpec::Classes(vec![s.clone()])),
            V::Array(a) if a.iter().all(|x| x.is_str()) && !a.is_empty() => {
                Ok(ParamSpec::Classes(toml_classes(key, "classes", v)?))
            }
            V::Array(_) => Ok(ParamSpec::List(toml_nums(key, "list", v)?)),
            V::Table(t) => ParamSpec::from_table(key, t),
            other => Err(format!(
                "{key}: expected a number or a distribution table, got {}",
                other.type_str()
            )),
        }
    }

    /// Parses a distribution table (`{ dist = "uniform", lo = …, hi = … }`, `{ list = […] }`).
    fn from_table(key: &str, t: &toml::Table) -> Result<Self, String> {
        let allowed = [
            "dist", "lo", "hi", "mean", "std", "list", "values", "classes", "levels", "value",
        ];
        if let Some(bad) = t.keys().find(|k| !allowed.contains(&k.as_str())) {
            return Err(format!(
                "{key}: unknown key `{bad}` (expected dist, lo, hi, mean, std, levels, \
                 list, classes)"
            ));
        }
        let dist = table_dist(key, t)?;
        let need = |f: &str| -> Result<f64, String> {
            t.get(f)
                .ok_or_else(|| format!("{key}: `dist = \"{dist}\"` needs `{f}`"))
                .and_then(|v| toml_num(key, f, v))
        };
        let levels = match t.get("levels") {
            None => None,
            Some(toml::Value::Integer(l)) if *l >= 1 => Some(*l as usize),
            Some(o) => return Err(format!("{key}.levels: expected an integer ≥ 1, got {o}")),
        };
        match dist.as_str() {
            "fixed" => Ok(ParamSpec::Fixed(need("value")?)),
            "uniform" => Ok(ParamSpec::Uniform {
                lo: need("lo")?,
                hi: need("hi")?,
                levels,
            }),
            "log_uniform" => Ok(ParamSpec::LogUniform {
                lo: need("lo")?,
                hi: need("hi")?,
                levels,
            }),
            "normal" => Ok(ParamSpec::Normal {
                mean: need("mean")?,
                std: need("std")?,
            }),
            "list" => {
                let v = t
                    .get("list")
                    .or_else(|| t.get("values"))
                    .ok_or_else(|| format!("{key}: `dist = \"list\"` needs `list = [..]`"))?;
                Ok(ParamSpec::List(toml_nums(key, "list", v)?))
            }
            "classes" => {
                let v = t
                    .get("classes")
                    .ok_or_else(|| format!("{key}: `dist = \"classes\"` needs `classes = [..]`"))?;
                Ok(ParamSpec::Classes(toml_classes(key, "classes", v)?))
            }
            other => Err(format!(
                "{key}.dist: unknown distribution `{other}` (expected one of \
                 {DIST_NAMES})"
            )),
        }
    }
}

/// A table's distribution: its `dist`, or implied by `list`/`values`, `classes` or `value`.
fn table_dist(key: &str, t: &toml::Table) -> Result<String, String> {
    Ok(match t.get("dist") {
        Some(toml::Value::String(s)) => s.clone(),
        Some(o) => {
            return Err(format!(
                "{key}.dist: expected a name ({DIST_NAMES}), got {}",
                o.type_str()
            ))
        }
        None if t.contains_key("list") || t.contains_key("values") => "list".into(),
        None if t.contains_key("classes") => "classes".into(),
        None if t.contains_key("value") => "fixed".into(),
        None => {
            return Err(format!(
                "{key}: a table needs `dist` (one of {DIST_NAMES}), `list` or \
                 `classes`"
            ))
        }
    })
}

/// A number (float or integer) at `key.field`.
fn toml_num(key: &str, field: &str, v: &toml::Value) -> Result<f64, String> {
    match v {
        toml::Value::Float(f) => Ok(*f),
        toml::Value::Integer(i) => Ok(*i as f64),
        other => Err(format!(
            "{key}.{field}: expected a number, got {}",
            other.type_str()
        )),
    }
}

/// A list of numbers at `key.field`.
fn toml_nums(key: &str, field: &str, v: &toml::Value) -> Result<Vec<f64>, String> {
    match v {
        toml::Value::Array(a) => a.iter().map(|x| toml_num(key, field, x)).collect(),
        other => Err(format!(
            "{key}.{field}: expected a list of numbers, got {}",
            other.type_str()
        )),
    }
}

/// A list of ISO 8608 class letters at `key.field`.
fn toml_classes(key: &str, field: &str, v: &toml::Value) -> Result<Vec<String>, String> {
    match v {
        toml::Value::Array(a) => a
            .iter()
            .map(|x| match x {
                toml::Value::String(s) => Ok(s.clone()),
                o => Err(format!(
                    "{key}.{field}: expected class letters, got {}",
                    o.type_str()
                )),
            })
            .collect(),
        other => Err(format!(
            "{key}.{field}: expected a list of class letters, got {}",
            other.type_str()
        )),
    }
}

/// The written form of a [`ParamSpec`] (manifests), which [`ParamSpec::from_toml`] reads
/// back: `None` fields are skipped because TOML has no null.
#[derive(Serialize)]
struct ParamOut<'a> {
    dist: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    value: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    lo: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    hi: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    levels: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    mean: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    std: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    list: Option<&'a [f64]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    classes: Option<&'a [String]>,
}

impl Serialize for ParamSpec {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut o = ParamOut {
            dist: "fixed",
            value: None,
            lo: None,
            hi: None,
            levels: None,
            mean: None,
            std: None,
            list: None,
            classes: None,
        };
        match self {
            ParamSpec::Fixed(v) => o.value = Some(*v),
            ParamSpec::Uniform { lo, hi, levels } | ParamSpec::LogUniform { lo, hi, levels } => {
                o.dist = if matches!(self, ParamSpec::Uniform { .. }) {
                    "uniform"
                } else {
                    "log_uniform"
                };
                (o.lo, o.hi, o.levels) = (Some(*lo), Some(*hi), *levels);
            }
            ParamSpec::Normal { mean, std } => {
                o.dist = "normal";
                (o.mean, o.std) = (Some(*mean), Some(*std));
            }
            ParamSpec::List(v) => {
                o.dist = "list";
                o.list = Some(v);
            }
            ParamSpec::Classes(v) => {
                o.dist = "classes";
                o.classes = Some(v);
            }
        }
        o.serialize(s)
    }
}

/// The swept parameters by name. Deserialised by hand so that every error names its key.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Params(pub BTreeMap<String, ParamSpec>);

impl Serialize for Params {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.0.serialize(s)
    }
}

impl<'de> Deserialize<'de> for Params {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let raw = BTreeMap::<String, toml::Value>::deserialize(d)?;
        let mut out = BTreeMap::new();
        for (name, v) in raw {
            let key = format!("sweep.params.{name}");
            if !PARAM_NAMES.contains(&name.as_str()) {
                return Err(serde::de::Error::custom(format!(
                    "{key}: unknown parameter `{name}` (sweepable: {})",
                    sweepable_list()
                )));
            }
            let spec = ParamSpec::from_toml(&key, &v).map_err(serde::de::Error::custom)?;
            // `class` is another spelling of a class list for C.
            let name = if name == "class" {
                "c".to_string()
            } else {
                name
            };
            if out.insert(name.clone(), spec).is_some() {
                return Err(serde::de::Error::custom(
                    "sweep.params: `c` and `class` both given; give one",
                ));
            }
        }
        Ok(Params(out))
    }
}

/// One scenario: a controller and its overrides of the file's `[controller]` section.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSpec {
    /// Name (a CSV value and a column of the report; letters, digits, `_`, `-`).
    pub name: String,
    /// `passive` or `sliding_mode`. Default: the file's `controller.kind`.
    #[serde(default)]
    pub controller: Option<ControllerKind>,
    /// Γ1..Γ3, 1/s (overrides `controller.gamma`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gamma: Option<[f64; 3]>,
    /// α1..α3, 1/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha: Option<[f64; 3]>,
    /// τ, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tau: Option<f64>,
    /// Per-corner force limit, N.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub force_limit: Option<f64>,
}

/// Which exceedance probabilities to report, each per scenario with a confidence interval
/// (Wilson by default, Clopper–Pearson on request; the rule of three at 0 or n counts).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExceedanceConfig {
    /// P(seat.a_w > this), m/s². Default 0.315: the upper end of ISO 2631-1 Annex C's
    /// "not uncomfortable".
    pub comfort_a_w: Option<f64>,
    /// Report P(seat.health_zone ≥ 1): the ISO 2631-1 Annex B caution zone reached.
    /// Default true.
    pub health_zone: bool,
    /// Exposure times T, h: P({segment}.fdp_hours < T) for every segment, i.e. the share
    /// of roads on which the fatigue-decreased-proficiency boundary allows less than T.
    /// Default [8.0] (a working day).
    pub fdp_hours: Vec<f64>,
    /// P(max over corners of actuator_force_c.peak ≥ this), N: how often the actuator
    /// reaches the force. "≥" so that with clipping at `force_limit` equal to it, this is
    /// the saturation probability. Default: the controller's `force_limit` if set, else off.
    pub actuator_force: Option<f64>,
    /// P(max over corners of travel_c.peak > this), m: suspension travel beyond the
    /// rattle space. Default 0.1 m (a typical passenger-car bump-stop clearance).
    pub travel: Option<f64>,
    /// Further thresholds: `{ metric = "head.a_w", above = 1.0 }` or `below = …`.
    pub extra: Vec<ExtraExceedance>,
    /// Confidence level of the intervals. Default 0.95.
    pub level: f64,
    /// `wilson` (default: near-nominal coverage) or `clopper_pearson` (conservative).
    pub method: IntervalChoice,
}

impl Default for ExceedanceConfig {
    fn default() -> Self {
        ExceedanceConfig {
            comfort_a_w: Some(0.315),
            health_zone: true,
            fdp_hours: vec![8.0],
            actuator_force: None,
            travel: Some(0.1),
            extra: Vec::new(),
            level: 0.95,
            method: IntervalChoice::Wilson,
        }
    }
}

/// A user-named threshold on one metric column.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExtraExceedance {
    /// A metric column (see `sim::metric_names`).
    pub metric: String,
    /// Count values strictly above.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub above: Option<f64>,
    /// Count values strictly below.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub below: Option<f64>,
}

/// Interval method for exceedance probabilities.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum IntervalChoice {
    /// Wilson score interval.
    #[default]
    Wilson,
    /// Clopper–Pearson exact interval.
    ClopperPearson,
}

/// Sensitivity of chosen outputs to the swept parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensitivityConfig {
    /// Metric columns to analyse. Default ["seat.a_w"]. Spearman ρ and SRC for any
    /// sampling with a swept parameter; Sobol' indices with `sampling = "saltelli"`.
    pub outputs: Vec<String>,
    /// Bootstrap resamples of the Sobol' confidence intervals (≥ 100). Default 1000.
    pub resamples: usize,
}

impl Default for SensitivityConfig {
    fn default() -> Self {
        SensitivityConfig {
            outputs: vec!["seat.a_w".into()],
            resamples: 1000,
        }
    }
}

/// What the report adds to its standard tables.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReportConfig {
    /// Metric columns tabulated per scenario and plotted as histograms.
    /// Default: seat a_w, VDV, comfort index, health zone, pelvis and head FDP hours.
    pub metrics: Vec<String>,
    /// Add the paper's Fig. 4 (1/3-octave spectra of the 11 segments against the FDP
    /// boundaries) and its exposure-hour statements. Default false.
    pub paper: bool,
    /// Exposure times (h) of the FDP boundary curves drawn in Fig. 4. Default
    /// [1, 2.5, 4, 8, 16, 24].
    pub fdp_curves_h: Vec<f64>,
    /// A finished run to set beside this one, as a folder relative to this config file.
    /// A run of the same sweep (plan, seed, roads) under other settings (e.g.
    /// `"../results/study_road_classes_calibrated_linear_tyres"`, the same roads with linear
    /// tyres): the report's "Against" section tabulates both per scenario and grid cell
    /// (`report/companion.rs`). With `paper = true`, a run of the same study on another
    /// parameter set (e.g. `"../results/study_paper"`, the printed occupant): the report
    /// tabulates the paper's hour statements, that run's allowed hours and this run's, per
    /// segment (`report/paper_hours.rs`). Default none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub compare_with: Option<String>,
    /// `compare_with` resolved against the config file's folder (set by `sweep::load`).
    #[serde(skip)]
    pub compare_with_dir: Option<std::path::PathBuf>,
}

impl Default for ReportConfig {
    fn default() -> Self {
        ReportConfig {
            metrics: [
                "seat.a_w",
                "seat.vdv",
                "seat.comfort_index",
                "seat.health_zone",
                "seat.seat_pct",
                "seat.hours_to_eav",
                "pelvis.fdp_hours",
                "head.fdp_hours",
            ]
            .map(String::from)
            .to_vec(),
            paper: false,
            fdp_curves_h: vec![1.0, 2.5, 4.0, 8.0, 16.0, 24.0],
            compare_with: None,
            compare_with_dir: None,
        }
    }
}

/// The table format of `[sweep.output] format`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TableFormat {
    /// `instances.csv`: text, one line per instance (every tool reads it).
    #[default]
    Csv,
    /// `instances/part-NNNNNN.parquet`: typed columns, compressed; one file per batch,
    /// read by pandas, polars, DuckDB and Arrow as one dataset.
    Parquet,
}

impl TableFormat {
    /// The name used in the file.
    pub fn name(self) -> &'static str {
        match self {
            TableFormat::Csv => "csv",
            TableFormat::Parquet => "parquet",
        }
    }
}

/// Which metric columns the table keeps (`[sweep.output] columns`).
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub enum ColumnSelection {
    /// Every metric column (`"all"`).
    #[default]
    All,
    /// Column names or `*` globs (`["seat.*", "max_travel.peak"]`), each of which must
    /// match at least one metric column.
    Some(Vec<String>),
}

impl Serialize for ColumnSelection {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            ColumnSelection::All => s.serialize_str("all"),
            ColumnSelection::Some(v) => v.serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for ColumnSelection {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw {
            Word(String),
            List(Vec<String>),
        }
        match Raw::deserialize(d).map_err(|_| {
            serde::de::Error::custom(
                "`columns` is \"all\" or a list of metric names and globs, e.g. [\"seat.*\"]",
            )
        })? {
            Raw::Word(w) if w == "all" => Ok(ColumnSelection::All),
            Raw::Word(w) => Err(serde::de::Error::custom(format!(
                "`columns = \"{w}\"`: the only word allowed is \"all\"; a selection is a \
                 list, e.g. [\"{w}\"]"
            ))),
            Raw::List(v) => Ok(ColumnSelection::Some(v)),
        }
    }
}

/// `[sweep.output]`: how the instance table is stored.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct OutputConfig {
    /// `csv` or `parquet` (no unit). Default `csv`: small runs are read by anything, and
    /// the committed studies' tables stay as they were. Parquet pays from about 10⁵
    /// instances (≈ 9 kB of CSV each) and for pandas/polars/DuckDB, which read a column
    /// without parsing the rest.
    pub format: TableFormat,
    /// The metric columns kept: `"all"` (default: nothing is lost unless asked) or a list
    /// of names and `*` globs. The identity and parameter columns (index … diverged_message)
    /// are always kept; a name or glob that matches nothing is an error, and so is a
    /// selection that drops a column the exceedances, sensitivities or report read. Why:
    /// 443 metric columns × 10⁸ instances is ≈ 190 GB even as f32 Parquet; a study of that
    /// size keeps the metrics it analyses. summary.csv covers the kept columns.
    pub columns: ColumnSelection,
    /// How a Parquet table stores its metric columns: `"f64"` (default) or `"f32"` (no
    /// unit). Default f64: the table holds the very numbers the run computed, and a CSV
    /// export gives the CSV run's bytes. `"f32"` stores every metric column as IEEE
    /// binary32, rounded to nearest: each stored value lies within 2⁻²⁴ ≈ 6·10⁻⁸ of the
    /// computed one, relatively (magnitudes beyond 3.4·10³⁸ become ±∞, below 1.4·10⁻⁴⁵ zero),
    /// and the table is about half the size (≈ 16 % of the CSV's bytes with every column,
    /// against 32 %). The identity, parameter and integer columns stay as they are. What a
    /// run computes from its outcomes in memory (counts, exceedances, sums and sketches of
    /// the aggregates) uses the f64 values; what is read back from the table (exact
    /// quantiles, the per-instance tables of the report, `export`) uses the stored ones;
    /// the manifest and the report say so. Parquet only: a CSV table writes every digit of
    /// the f64, so `"f32"` with `format = "csv"` is refused.
    pub metric_precision: MetricPrecision,
}

/// The storage of a Parquet table's metric columns (`[sweep.output] metric_precision`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MetricPrecision {
    /// IEEE binary64: the computed values, exactly.
    #[default]
    F64,
    /// IEEE binary32, rounded to nearest (relative rounding ≤ 2⁻²⁴).
    F32,
}

impl MetricPrecision {
    /// The name used in the file.
    pub fn name(self) -> &'static str {
        match self {
            MetricPrecision::F64 => "f64",
            MetricPrecision::F32 => "f32",
        }
    }
}

/// The relative rounding of a value stored as f32 (round to nearest): 2⁻²⁴.
pub const F32_RELATIVE_ROUNDING: f64 = 1.0 / 16_777_216.0;

impl OutputConfig {
    /// Whether nothing is set (the serialised config then leaves the table out).
    pub fn is_default(&self) -> bool {
        *self == OutputConfig::default()
    }
}
