//! Configs from Python: checked by the CLI's loader (`config::parse_config`, the sweep's
//! and the optimiser's checks), a dict written as TOML, and `ridesweep modes`' report.

use std::path::{Path, PathBuf};

use pyo3::prelude::*;
use ridesweep::config::{parse_config, Config};
use ridesweep::error::{Error, Result};
use ridesweep::sweep::SweepConfig;

use crate::{arg_error, guarded, OrPy};

/// Whether `path` is a file that holds exactly `text` (a config read from disk: then the
/// CLI's own file loaders are used, unchanged).
pub(crate) fn is_file_with(path: &Path, text: &str) -> bool {
    std::fs::read_to_string(path).is_ok_and(|t| t == text)
}

/// `sweep::load` for a config given as text named by `path` (a file's contents go through
/// `sweep::load` itself): the config and its `[sweep]`, checked as `ridesweep run` checks
/// them.
pub(crate) fn load_sweep(text: &str, path: &Path) -> Result<(Config, SweepConfig)> {
    if is_file_with(path, text) {
        return ridesweep::sweep::load(path, None);
    }
    let mut cfg = parse_config(text, path)?;
    let mut sw = cfg.sweep.clone().ok_or_else(|| Error::Config {
        file: path.to_path_buf(),
        key: "sweep".into(),
        line: None,
        message: "no [sweep] section: nothing to sweep (see configs/study_*.toml)".into(),
    })?;
    if let Some(c) = &sw.report.compare_with {
        // As `sweep::load`: relative to the config's folder, stored resolved.
        let dir = path.parent().unwrap_or(Path::new(".")).join(c);
        sw.report.compare_with = Some(dir.to_string_lossy().into_owned());
        sw.report.compare_with_dir = Some(dir);
    }
    ridesweep::sweep::config_file::validate_sweep_of_file(path, text, &cfg, &sw)?;
    cfg.sweep = Some(sw.clone());
    Ok((cfg, sw))
}

/// The config file the optimiser reads (`optimize::load` takes a path): `path` itself when
/// it holds `text`, else `text` (its `base` made absolute) written into `dir`.
pub(crate) fn config_file(text: &str, path: &Path, dir: &Path) -> Result<PathBuf> {
    if is_file_with(path, text) {
        return Ok(path.to_path_buf());
    }
    let file = dir.join("config.toml");
    let text = with_absolute_base(text, path)?;
    std::fs::write(&file, text).map_err(|e| Error::io(&file, e))?;
    Ok(file)
}

/// `text` with a relative `base = "…"` made absolute, taken beside `path` as the loader
/// takes it (so that the text still builds on the same file from anywhere).
fn with_absolute_base(text: &str, path: &Path) -> Result<String> {
    let mut table: toml::Table =
        toml::from_str(text).map_err(|e| ridesweep::config::load::toml_error(text, path, e))?;
    if let Some(toml::Value::String(b)) = table.get("base") {
        let dir = path.parent().unwrap_or(Path::new("."));
        let abs = std::path::absolute(dir.join(b)).map_err(|e| Error::io(dir.join(b), e))?;
        table.insert(
            "base".into(),
            toml::Value::String(abs.to_string_lossy().into_owned()),
        );
    }
    toml::to_string(&table).map_err(|e| Error::Other(format!("{}: {e}", path.display())))
}

/// Checks a config as the command `kind` would load it: "model" (`modes`, `simulate`),
/// "sweep" (`run`) or "optimize" (`optimize`). Raises `RidesweepError` naming the file,
/// key and line.
#[pyfunction]
pub fn check_config(py: Python<'_>, text: &str, path: PathBuf, kind: &str) -> PyResult<()> {
    guarded(py, || match kind {
        "model" => parse_config(text, &path).map(|_| ()).or_py(py),
        "sweep" => load_sweep(text, &path).map(|_| ()).or_py(py),
        "optimize" => {
            let dir = tempfile::tempdir().or_py(py)?;
            let file = config_file(text, &path, dir.path()).or_py(py)?;
            ridesweep::optimize::validate::load(&file)
                .map(|_| ())
                .or_py(py)
        }
        other => Err(arg_error(
            py,
            "kind",
            format!("unknown check `{other}` (model, sweep or optimize)"),
        )),
    })
}

/// A JSON value as TOML; `key` is its dotted place, for errors.
fn toml_of(v: serde_json::Value, key: &str) -> std::result::Result<toml::Value, String> {
    use serde_json::Value as J;
    let at = |k: &str| {
        if key.is_empty() {
            k.to_string()
        } else {
            format!("{key}.{k}")
        }
    };
    Ok(match v {
        J::Null => return Err(format!("{key}: None has no TOML form (leave the key out)")),
        J::Bool(b) => toml::Value::Boolean(b),
        J::Number(n) => match n.as_i64() {
            Some(i) => toml::Value::Integer(i),
            None => toml::Value::Float(n.as_f64().ok_or(format!("{key}: {n} is not a number"))?),
        },
        J::String(s) => toml::Value::String(s),
        J::Array(a) => toml::Value::Array(
            a.into_iter()
                .enumerate()
                .map(|(i, x)| toml_of(x, &format!("{key}[{i}]")))
                .collect::<std::result::Result<_, _>>()?,
        ),
        J::Object(o) => toml::Value::Table(
            o.into_iter()
                .map(|(k, x)| toml_of(x, &at(&k)).map(|t| (k, t)))
                .collect::<std::result::Result<_, _>>()?,
        ),
    })
}

/// Merges `over` into `under` as the loader merges a file over its base: tables key by
/// key, everything else replaced; a road given as `c` replaces the base's `class` and
/// the other way round.
fn overlay(under: &mut toml::Table, over: toml::Table) {
    if let (Some(toml::Value::Table(o)), Some(toml::Value::Table(u))) =
        (over.get("road"), under.get_mut("road"))
    {
        for (set, other) in [("c", "class"), ("class", "c")] {
            if o.contains_key(set) && !o.contains_key(other) {
                u.remove(other);
            }
        }
    }
    for (k, v) in over {
        match (under.get_mut(&k), v) {
            (Some(toml::Value::Table(u)), toml::Value::Table(o)) => overlay(u, o),
            (_, v) => {
                under.insert(k, v);
            }
        }
    }
}

/// The JSON object `json` (a Python dict, `json.dumps`'d) as TOML text; with `under`
/// (TOML text named by `under_path`), that text with the dict merged over it (its `base`
/// made absolute). Raises `RidesweepError` naming the key of a value TOML cannot hold.
#[pyfunction]
#[pyo3(signature = (json, under=None, under_path=None))]
pub fn json_to_toml(
    py: Python<'_>,
    json: &str,
    under: Option<&str>,
    under_path: Option<PathBuf>,
) -> PyResult<String> {
    guarded(py, || {
        let value: serde_json::Value = serde_json::from_str(json).or_py(py)?;
        let toml::Value::Table(over) =
            toml_of(value, "").map_err(|m| arg_error(py, "config", m))?
        else {
            return Err(arg_error(py, "config", "must be a dict of TOML tables"));
        };
        let mut table = match under {
            None => toml::Table::new(),
            Some(text) => {
                let path = under_path.unwrap_or_else(|| PathBuf::from("<string>"));
                let abs = with_absolute_base(text, &path).or_py(py)?;
                toml::from_str(&abs).or_py(py)?
            }
        };
        overlay(&mut table, over);
        toml::to_string(&table).or_py(py)
    })
}

/// `text` (named by `path`) with a relative `base` made absolute.
#[pyfunction]
pub fn absolute_base(py: Python<'_>, text: &str, path: PathBuf) -> PyResult<String> {
    guarded(py, || with_absolute_base(text, &path).or_py(py))
}

/// `ridesweep modes CONFIG --json --controller C`: the report as JSON text (modes[],
/// eigenvalues[], fastest_eigenvalue_per_s, rk4_dt_limit_s, unstable[], sanity, and
/// whatever the crate's report adds).
#[pyfunction]
#[pyo3(signature = (text, path, controller="config"))]
pub fn modes_json(py: Python<'_>, text: &str, path: PathBuf, controller: &str) -> PyResult<String> {
    guarded(py, || {
        let cfg = parse_config(text, &path).or_py(py)?;
        let in_config = |e| ridesweep::config::load::in_config(&path, e);
        let scn = ridesweep::sim::Scenario::new(cfg)
            .map_err(in_config)
            .or_py(py)?;
        let mut ctrl = scn.base_control();
        match controller {
            "config" => {}
            "passive" => ctrl.active = false,
            "sliding-mode" | "sliding_mode" => ctrl.active = true,
            other => {
                return Err(arg_error(
                    py,
                    "controller",
                    format!("unknown controller `{other}` (config, passive or sliding-mode)"),
                ))
            }
        }
        let report = ridesweep::analysis::modal_report(&scn.model, &ctrl)
            .map_err(in_config)
            .or_py(py)?;
        serde_json::to_string(&report).or_py(py)
    })
}
