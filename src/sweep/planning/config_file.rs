//! A config file with a `[sweep]` section, read and checked (`ridesweep run`).

use std::path::Path;

use crate::config::{key_line, parse_config, Config};
use crate::error::{Error, Result};
use crate::sweep::config::SweepConfig;

/// Reads a config file with a `[sweep]` section, validates both, and returns them.
/// `instances` overrides `sweep.instances` (the `--instances` option). Errors name the
/// file, the dotted key and its line.
pub fn load(path: &Path, instances: Option<u64>) -> Result<(Config, SweepConfig)> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let mut cfg = parse_config(&text, path)?;
    let mut sw = cfg.sweep.clone().ok_or_else(|| Error::Config {
        file: path.to_path_buf(),
        key: "sweep".into(),
        line: None,
        message:
            "no [sweep] section: nothing to sweep (see docs/slurm.md and configs/study_*.toml)"
                .into(),
    })?;
    if let Some(n) = instances {
        sw.instances = Some(n);
    }
    if let Some(c) = &sw.report.compare_with {
        // Relative to the config file; stored resolved, so that the report of the finished
        // run folder (written from run.json) finds it too.
        let dir = path.parent().unwrap_or(Path::new(".")).join(c);
        sw.report.compare_with = Some(dir.to_string_lossy().into_owned());
        sw.report.compare_with_dir = Some(dir);
    }
    validate_sweep_of_file(path, &text, &cfg, &sw)?;
    cfg.sweep = Some(sw.clone());
    Ok((cfg, sw))
}

/// The sweep's checks of a config read from `path` (whose text is `text`): a rejected value
/// is reported against the file and the line that sets its key.
pub fn validate_sweep_of_file(
    path: &Path,
    text: &str,
    cfg: &Config,
    sw: &SweepConfig,
) -> Result<()> {
    super::validate::validate_sweep(cfg, sw).map_err(|e| match e {
        Error::InvalidParameter { key, message } => Error::Config {
            file: path.to_path_buf(),
            line: key_line(text, &key),
            key,
            message,
        },
        other => other,
    })
}
