//! Loading an optimisation config: the file's `[sweep]` (the road distribution) and
//! `[optimize]` tables, checked together; every error names the file, the key and its line.

use std::path::{Path, PathBuf};

use crate::config::bounds::show;
use crate::config::optimize::{validate_optimize, OptimizeConfig, DESIGN_NAMES};
use crate::config::{key_line, Config, ControllerKind};
use crate::error::{Error, Result};
use crate::sweep::validate::check_value;
use crate::sweep::SweepConfig;

use super::columns::Column;

/// A loaded, checked optimisation config.
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The whole config.
    pub cfg: Config,
    /// Its `[sweep]` (validated as for `run`).
    pub sw: SweepConfig,
    /// Its `[optimize]`.
    pub opt: OptimizeConfig,
    /// The file.
    pub path: PathBuf,
}

/// Line of a dotted `optimize.…` key in `text`: a `[[optimize.constraint]]` entry's field
/// (`optimize.constraint.NAME.field`) inside the block whose name is NAME; otherwise the key
/// or its nearest parent that the file spells out.
pub fn optimize_key_line(text: &str, key: &str) -> Option<usize> {
    if let Some(rest) = key.strip_prefix("optimize.constraint[") {
        // `optimize.constraint[i].field`: the i-th block's field (or the block).
        let (i, field) = rest.split_once("].")?;
        return constraint_block_line(text, i.parse().ok()?, field)
            .or_else(|| key_line(text, "optimize.constraint"));
    }
    if let Some(rest) = key.strip_prefix("optimize.constraint.") {
        let (name, field) = rest.split_once('.').unwrap_or((rest, "name"));
        let mut block_start = None;
        let mut found = None;
        for (i, line) in text.lines().enumerate() {
            let t = line.trim();
            if t.starts_with('[') {
                if found.is_some() {
                    break;
                }
                block_start = (t == "[[optimize.constraint]]").then_some(i + 1);
                continue;
            }
            if let (Some(start), Some((k, v))) = (block_start, t.split_once('=')) {
                let (k, v) = (k.trim(), v.trim());
                if k == "name" && v.trim_matches('"') == name {
                    found = Some(start);
                }
                if found.is_some() && k == field {
                    return Some(i + 1);
                }
            }
        }
        return found.or_else(|| key_line(text, "optimize.constraint"));
    }
    let mut k = key.to_string();
    loop {
        if let Some(l) = key_line(text, &k) {
            return Some(l);
        }
        match k.rfind('.') {
            Some(i) => k.truncate(i),
            None => return None,
        }
    }
}

/// The smallest initial step size (`sigma0`), in the unit cube of the variables.
pub const MIN_SIGMA0: f64 = 1e-12;

/// The step size and the stability margin within their ranges. sigma0 from 1e-12: the
/// fronts start at sigma0 / 2, and CMA-ES refuses a subnormal step (5e-324 passed "> 0"
/// and failed after the main search); a step of 1e-12 of a range is far below any
/// resolution a design needs. The margin at most the fastest gain a controller may have
/// (`bounds::GAIN_PER_S`, 10⁶ 1/s): a larger one rejects every design of a road car, and
/// 1e300 made every fitness inf.
fn check_steps(o: &OptimizeConfig) -> Result<()> {
    if !(o.sigma0.is_finite() && o.sigma0 >= MIN_SIGMA0 && o.sigma0 <= 1.0) {
        return Err(Error::param(
            "optimize.sigma0",
            format!(
                "{} must lie in [{MIN_SIGMA0:e}, 1] (unit cube of the variables)",
                show(o.sigma0)
            ),
        ));
    }
    let max_margin = crate::config::bounds::GAIN_PER_S.1;
    let m = o.stability_margin;
    if !(m.is_finite() && (0.0..=max_margin).contains(&m)) {
        return Err(Error::param(
            "optimize.stability_margin",
            format!("{} 1/s must lie in [0, {}] 1/s", show(m), show(max_margin)),
        ));
    }
    Ok(())
}

/// Each variable's bounds and start against the domain and range that `[sweep.params]`
/// applies to the same parameter (`sweep::validate::check_value`): a force limit of −10 N
/// or a τ of 0 s is no design, and must not reach the stability filter or a simulation.
fn check_variable_ranges(opt: &OptimizeConfig) -> Result<()> {
    check_steps(opt)?;
    for (name, v) in &opt.variables {
        let key = format!("optimize.variables.{name}");
        check_value(&format!("{key}.lo"), name, v.lo)?;
        check_value(&format!("{key}.hi"), name, v.hi)?;
        if let Some(s) = v.start {
            check_value(&format!("{key}.start"), name, s)?;
        }
    }
    Ok(())
}

/// Line of `field` in the `index`-th `[[optimize.constraint]]` block (0-based), else of
/// the block's header.
fn constraint_block_line(text: &str, index: usize, field: &str) -> Option<usize> {
    let mut blocks = 0;
    let mut header = None;
    for (i, line) in text.lines().enumerate() {
        let t = line.trim();
        if t.starts_with('[') {
            if header.is_some() {
                break;
            }
            if t == "[[optimize.constraint]]" {
                if blocks == index {
                    header = Some(i + 1);
                }
                blocks += 1;
            }
            continue;
        }
        let is_field = t.split_once('=').is_some_and(|(k, _)| k.trim() == field);
        if header.is_some() && is_field {
            return Some(i + 1);
        }
    }
    header
}

fn checks(cfg: &Config, sw: &SweepConfig, opt: &OptimizeConfig) -> Result<()> {
    // A design of the passive car alone (only `*_scale` variables) needs no controller.
    let controller_vars = opt
        .variables
        .keys()
        .any(|v| !crate::model::PassiveScales::NAMES.contains(&v.as_str()));
    if controller_vars && cfg.controller.kind != ControllerKind::SlidingMode {
        return Err(Error::param(
            "controller.kind",
            "the design variables are sliding-mode settings: set controller.kind = \
             \"sliding_mode\" (the passive car is evaluated as the reference anyway)",
        ));
    }
    let family = |n: &str| n.split('[').next().unwrap_or(n).to_string();
    for (name, spec) in &sw.params.0 {
        let designed = opt.variables.keys().any(|v| family(v) == family(name));
        if designed {
            return Err(Error::param(
                format!("sweep.params.{name}"),
                format!(
                    "`{name}` is a design variable in [optimize.variables]: remove it from \
                     [sweep.params] (which gives the road distribution)"
                ),
            ));
        }
        if DESIGN_NAMES.contains(&name.as_str()) && spec.is_swept() {
            return Err(Error::param(
                format!("sweep.params.{name}"),
                "the optimiser's uncertainty is the road (c or class, speed): a controller \
                 setting may be fixed here, not drawn",
            ));
        }
    }
    if !sw.scenario.is_empty() {
        return Err(Error::param(
            "sweep.scenario",
            "the optimiser makes its own candidates (and the passive reference): remove the \
             [[sweep.scenario]] entries",
        ));
    }
    Column::resolve("optimize.objective.metric", &opt.objective.metric)?;
    for c in &opt.constraints {
        Column::resolve(&format!("optimize.constraint.{}.metric", c.name), &c.metric)?;
    }
    Ok(())
}

/// A key's error as the file's: its path and the key's line.
fn in_file(path: &Path, text: &str, e: Error) -> Error {
    match e {
        Error::InvalidParameter { key, message } => {
            let line = if key.starts_with("optimize") {
                optimize_key_line(text, &key)
            } else {
                key_line(text, &key)
            };
            Error::Config {
                file: path.to_path_buf(),
                key,
                line,
                message,
            }
        }
        other => other,
    }
}

/// Loads and checks `path`.
pub fn load(path: &Path) -> Result<Loaded> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let mut cfg = crate::config::parse_config(&text, path)?;
    // The table's own checks (its counts among them) come before the sweep's, which sees
    // roads_max as `sweep.instances` and would name that key for a count of this table.
    if let Some(o) = &cfg.optimize {
        validate_optimize(o)
            .and_then(|()| check_variable_ranges(o))
            .map_err(|e| in_file(path, &text, e))?;
    }
    let mut sw = cfg.sweep.clone().ok_or_else(|| Error::Config {
        file: path.to_path_buf(),
        key: "sweep".into(),
        line: None,
        message: "no [sweep] section: the optimiser needs its road distribution                   ([sweep.params] c or class, speed; seed)"
            .into(),
    })?;
    // The optimiser sets the road counts itself; `instances` is only needed by the checks.
    let roads = cfg.optimize.as_ref().map_or(1, |o| o.roads_max());
    sw.instances = Some(sw.instances.unwrap_or(roads));
    crate::sweep::config_file::validate_sweep_of_file(path, &text, &cfg, &sw)?;
    cfg.sweep = Some(sw.clone());
    let opt = cfg.optimize.clone().ok_or_else(|| Error::Config {
        file: path.to_path_buf(),
        key: "optimize".into(),
        line: None,
        message: "no [optimize] table: nothing to optimise (see configs/study_gain_design.toml)"
            .into(),
    })?;
    checks(&cfg, &sw, &opt).map_err(|e| in_file(path, &text, e))?;
    Ok(Loaded {
        cfg,
        sw,
        opt,
        path: path.to_path_buf(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constraint_fields_are_found_in_their_block() {
        let text = "[optimize]\nseed = 1\n[[optimize.constraint]]\nname = \"a\"\np = 0.1\n\
                    [[optimize.constraint]]\nname = \"b\"\nmetric = \"x\"\np = 2.0\n";
        assert_eq!(optimize_key_line(text, "optimize.constraint.b.p"), Some(9));
        assert_eq!(optimize_key_line(text, "optimize.constraint.a.p"), Some(5));
        assert_eq!(optimize_key_line(text, "optimize.seed"), Some(2));
    }
}
