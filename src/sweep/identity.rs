//! What identifies a run's output folder (`run.json`), so that a folder is only ever
//! continued by the run that started it, and the manifest written when it completes.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::config::SweepConfig;
use super::fsio::{fnv1a64, write_atomic};
use super::shard::Shard;
use crate::config::Config;
use crate::error::{Error, Result};
use crate::sim::BackendInfo;

/// Version of the folder layout; a folder of another version is refused, not misread.
pub const LAYOUT_VERSION: u32 = 1;

/// Name of the identity file in a run's folder.
pub const RUN_FILE: &str = "run.json";

/// The identity of a run: written when it starts, checked by `--resume` and `merge`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunIdentity {
    /// [`LAYOUT_VERSION`].
    pub layout: u32,
    /// Hash of everything that decides the instance table (see [`config_hash`]).
    pub config_hash: String,
    /// This folder's shard.
    pub shard: Shard,
    /// Instances per batch (part file). Not part of the identity: a resumed run keeps the
    /// batch size it started with, whatever the config now says.
    pub batch: usize,
    /// Instances of the whole run (all shards).
    pub total_instances: u64,
    /// The backend that computes the run's batches (set when the first batch is computed;
    /// a resume with another backend is refused rather than mixing their rows).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub backend: Option<BackendInfo>,
    /// The measured profile's contents when the run started ([`profile_digest`]): a
    /// resume after the file changed is refused naming `road.profile` (the config, which
    /// names the file by path, cannot tell).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub profile: Option<String>,
    /// The configuration as parsed (with any `--instances` override applied), as TOML:
    /// unlike JSON, TOML writes ±∞ (e.g. open-ended ISO ranges) and reads it back.
    pub config_toml: String,
}

impl RunIdentity {
    /// The identity of a run of `cfg` (sweep section `sw`) in shard `shard`.
    pub fn new(cfg: &Config, sw: &SweepConfig, shard: Shard, total_instances: u64) -> Result<Self> {
        Ok(RunIdentity {
            layout: LAYOUT_VERSION,
            config_hash: config_hash(cfg, sw),
            shard,
            batch: sw.batch,
            total_instances,
            backend: None,
            profile: cfg.road.profile.as_deref().map(profile_digest),
            config_toml: toml::to_string(cfg)
                .map_err(|e| Error::Other(format!("config cannot be written as TOML: {e}")))?,
        })
    }

    /// The configuration it was made from.
    pub fn config(&self) -> Result<Config> {
        toml::from_str(&self.config_toml)
            .map_err(|e| Error::Other(format!("run.json: its config does not parse: {e}")))
    }
}

/// The parts of a config that decide the instance table, as JSON: the model, road,
/// controller and simulation sections and the sweep's instances, seed, sampling, params,
/// scenarios and (where set) its table's columns and precision ([`table_key`]). The exceedance, sensitivity and report settings are left out on purpose:
/// changing them and running `--resume` re-derives the reports without rerunning. The
/// batch size is left out too: the results do not depend on it (a resumed run keeps the
/// batch size it started with, see [`RunIdentity::batch`]).
///
/// A measured profile (`road.profile`) enters by its contents, not its path: a profile
/// edited between two parts of a run is another run (its roads differ), and the same file
/// named by a relative or an absolute path, from another working folder, is the same run.
pub fn identity_key(cfg: &Config, sw: &SweepConfig) -> serde_json::Value {
    let mut road = serde_json::json!(cfg.road);
    if let (Some(path), Some(obj)) = (&cfg.road.profile, road.as_object_mut()) {
        obj.insert("profile".into(), serde_json::json!(profile_digest(path)));
    }
    let mut key = serde_json::json!({
        "model": cfg.model,
        "road": road,
        "controller": cfg.controller,
        "simulation": cfg.simulation,
        "sweep": {
            "instances": sw.instances,
            "seed": sw.seed,
            "sampling": sw.sampling,
            "params": sw.params,
            "scenario": sw.scenario,
        },
    });
    if let (Some(output), Some(sweep)) = (table_key(sw), key["sweep"].as_object_mut()) {
        sweep.insert("output".into(), output);
    }
    key
}

/// What of `[sweep.output]` decides the table's contents: the metric columns kept and
/// their precision. A part of f32 columns beside f64 ones, or a finished table re-derived
/// under another column selection, would be a table no config describes. Only the
/// settings that differ from the defaults enter, so that the hash of a run that sets
/// neither is the one it always had (the committed studies keep theirs). The format is
/// left out: parts of the other format are not this run's files and are never read.
fn table_key(sw: &SweepConfig) -> Option<serde_json::Value> {
    use super::config::{ColumnSelection, MetricPrecision};
    let mut out = serde_json::Map::new();
    if sw.output.columns != ColumnSelection::All {
        out.insert("columns".into(), serde_json::json!(sw.output.columns));
    }
    if sw.output.metric_precision != MetricPrecision::F64 {
        out.insert(
            "metric_precision".into(),
            serde_json::json!(sw.output.metric_precision),
        );
    }
    (!out.is_empty()).then_some(serde_json::Value::Object(out))
}

/// The measured profile's identity: its length in bytes and the FNV-1a hash of its bytes
/// (a file that cannot be read has none, and so matches no run that could read it).
pub fn profile_digest(path: &Path) -> String {
    match std::fs::read(path) {
        Ok(bytes) => format!("{} bytes, fnv1a64 {:016x}", bytes.len(), fnv1a64(&bytes)),
        Err(e) => format!("unreadable: {e}"),
    }
}

/// Hash of [`identity_key`]: two runs with equal hashes compute the same instance table.
pub fn config_hash(cfg: &Config, sw: &SweepConfig) -> String {
    format!(
        "{:016x}",
        fnv1a64(identity_key(cfg, sw).to_string().as_bytes())
    )
}

/// The dotted keys whose values differ between two identity keys (or configs as JSON),
/// e.g. `["sweep.seed", "road.q"]`; a list that differs in length is named as a whole.
pub fn differing_keys(old: &serde_json::Value, new: &serde_json::Value) -> Vec<String> {
    fn walk(prefix: &str, a: &serde_json::Value, b: &serde_json::Value, out: &mut Vec<String>) {
        use serde_json::Value::{Array, Object};
        let key = |k: &str| {
            if prefix.is_empty() {
                k.to_string()
            } else {
                format!("{prefix}.{k}")
            }
        };
        match (a, b) {
            (Object(x), Object(y)) => {
                let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
                keys.sort();
                keys.dedup();
                for k in keys {
                    let null = serde_json::Value::Null;
                    walk(
                        &key(k),
                        x.get(k).unwrap_or(&null),
                        y.get(k).unwrap_or(&null),
                        out,
                    );
                }
            }
            (Array(x), Array(y)) if x.len() == y.len() && x.iter().all(|v| v.is_object()) => {
                for (i, (u, v)) in x.iter().zip(y).enumerate() {
                    walk(&format!("{prefix}[{i}]"), u, v, out);
                }
            }
            _ if a != b => out.push(prefix.to_string()),
            _ => {}
        }
    }
    let mut out = Vec::new();
    walk("", old, new, &mut out);
    out
}

/// Reads `dir/run.json`, if there is one.
pub fn read_identity(dir: &Path) -> Result<Option<RunIdentity>> {
    let path = dir.join(RUN_FILE);
    if !path.exists() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    let id: RunIdentity = serde_json::from_str(&text).map_err(|e| Error::Input {
        file: path.clone(),
        line: Some(e.line()),
        message: format!("not a ridesweep run identity: {e}"),
    })?;
    if id.layout != LAYOUT_VERSION {
        return Err(Error::Input {
            file: path,
            line: None,
            message: format!(
                "folder layout {} is not this version's {LAYOUT_VERSION}",
                id.layout
            ),
        });
    }
    Ok(Some(id))
}

/// Writes `dir/run.json` atomically.
pub fn write_identity(dir: &Path, id: &RunIdentity) -> Result<()> {
    let text = serde_json::to_string_pretty(id).map_err(|e| Error::Other(e.to_string()))?;
    write_atomic(&dir.join(RUN_FILE), text.as_bytes())
}

/// The commit the binary was built from (recorded by `build.rs` at build time), with
/// `-dirty` when tracked files differed from it, or `unknown` when built outside a git
/// checkout. No git call at run time: the user's current repository plays no part.
pub fn git_commit() -> String {
    env!("RIDESWEEP_GIT_COMMIT").to_string()
}

/// Timings of a run, s.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Timings {
    /// Wall time of the command that wrote the manifest.
    pub wall_s: f64,
    /// Backend time of the batches the command that wrote the manifest computed (an
    /// interrupted earlier command's are not this run's timings; summed over shards after
    /// a merge).
    pub compute_s: f64,
    /// Instances those batches held (absent in manifests of older versions: 0).
    #[serde(default)]
    pub instances_computed: u64,
    /// Instances per second of backend time.
    pub instances_per_s: f64,
    /// Batches computed by this command.
    pub batches_computed: usize,
    /// Batches taken over from an interrupted run.
    pub batches_resumed: usize,
}

/// Instance counts.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Counts {
    /// Instances of the whole sweep (all shards).
    pub total: u64,
    /// Instances in this folder.
    pub here: u64,
    /// Of those, with metrics.
    pub ok: u64,
    /// Of those, diverged (listed in diverged.csv, excluded from every statistic).
    pub diverged: u64,
    /// Sample points (roads × parameter draws) and scenarios.
    pub points: u64,
    /// Scenarios.
    pub scenarios: u64,
}

/// `manifest.json`: written last, so its presence marks a complete folder.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// `ridesweep`.
    pub program: String,
    /// Crate version.
    pub version: String,
    /// Git commit of the build, or `unknown`.
    pub git_commit: String,
    /// The random generator's name (`road::rng::GENERATOR_NAME`).
    pub generator: String,
    /// Master seed.
    pub master_seed: u32,
    /// Sampling name.
    pub sampling: String,
    /// See [`config_hash`].
    pub config_hash: String,
    /// Shards in this folder (one for a run, all of them after a merge).
    pub shards: Vec<Shard>,
    /// Backends that computed the instances (one per shard after a merge).
    pub backends: Vec<BackendInfo>,
    /// Counts.
    pub counts: Counts,
    /// Timings (summed over shards after a merge).
    pub timings: Timings,
    /// Seconds since the Unix epoch when written.
    pub written_unix_s: u64,
    /// How the table stores its metric columns where it is not their computed f64
    /// (`[sweep.output] metric_precision = "f32"`): the precision and its relative
    /// rounding, and which results use which values. Absent for f64 tables.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub metric_storage: Option<MetricStorage>,
    /// The configuration as parsed (JSON writes ±∞ as null; `run.json` keeps the exact
    /// TOML form).
    pub config: Config,
}

/// The manifest's statement of a lossy metric storage ([`Manifest::metric_storage`]).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MetricStorage {
    /// `f32`.
    pub precision: String,
    /// The largest relative rounding of a stored value against the computed one
    /// (dimensionless): 2⁻²⁴ for f32, round to nearest.
    pub relative_rounding: f64,
    /// Which results use the computed and which the stored values.
    pub note: String,
}

impl MetricStorage {
    /// The statement for a run whose config asks for `precision` (None for f64).
    pub fn of(precision: crate::config::sweep_schema::MetricPrecision) -> Option<Self> {
        use crate::config::sweep_schema::{MetricPrecision, F32_RELATIVE_ROUNDING};
        match precision {
            MetricPrecision::F64 => None,
            MetricPrecision::F32 => Some(MetricStorage {
                precision: "f32".into(),
                relative_rounding: F32_RELATIVE_ROUNDING,
                note: Self::note(),
            }),
        }
    }

    /// What the note says (also the report's methods line).
    pub fn note() -> String {
        "metric columns stored as IEEE binary32, rounded to nearest: each within 2^-24 \
         (about 6e-8) of the computed f64, relatively. Computed from the f64 outcomes as the \
         run went: counts, exceedances and the per-part aggregates (exact sums, moments, \
         sketches); read back from the stored f32 values: exact quantiles and the means and \
         standard deviations beside them, paired differences (a difference of two stored values \
         carries both roundings, so its relative error grows where they cancel), \
         sensitivities, the report's per-instance tables and `ridesweep export` (which writes each f32 as the f64 it \
         widens to)"
            .into()
    }
}
