//! Options shared by several commands.

use crate::model::ControlParams;

/// Which controller a command runs with.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ControllerChoice {
    /// As the configuration says.
    Config,
    /// Passive suspension.
    Passive,
    /// Sliding-mode controller with the configuration's gains.
    SlidingMode,
}

impl ControllerChoice {
    /// Overrides `ctrl.active` unless the choice is `Config`.
    pub fn apply(self, ctrl: &mut ControlParams) {
        match self {
            ControllerChoice::Config => {}
            ControllerChoice::Passive => ctrl.active = false,
            ControllerChoice::SlidingMode => ctrl.active = true,
        }
    }
}

/// Most instances `validate` and `bench` run at once: they hold every instance's
/// parameters, metric rows and road grids of both paths in memory (a sweep streams them
/// batch by batch instead). 2²⁰ instances are minutes of GPU time already.
pub const MAX_HELD_INSTANCES: usize = 1 << 20;

/// Refuses an instance count of `flag` that the generator's counters cannot index (the
/// size error `run` gives) or that would not fit in memory.
pub fn check_instance_count(flag: &str, n: usize) -> anyhow::Result<()> {
    check_counter_limit(flag, n as u64)?;
    if n > MAX_HELD_INSTANCES {
        anyhow::bail!(
            "{flag} {n}: more than the {MAX_HELD_INSTANCES} instances this command holds in \
             memory at once (run a sweep with `ridesweep run` for more)"
        );
    }
    Ok(())
}

/// Refuses an instance count of `flag` that the generator's counters cannot index (what
/// `sweep.instances` refuses), naming the flag rather than the config key it overrides.
pub fn check_counter_limit(flag: &str, n: u64) -> anyhow::Result<()> {
    let limit = crate::sweep::validate::MAX_POINTS;
    if n > limit {
        anyhow::bail!(
            "{flag} {n}: more than the generator's counters can index (at most {limit} \
             sample points)"
        );
    }
    Ok(())
}

/// A command's output folder: `out` when given, else `results/<config file stem>` (or
/// `results/<fallback>` for a config path without a stem).
pub fn out_dir_or_default(
    out: Option<&std::path::Path>,
    config: &std::path::Path,
    fallback: &str,
) -> std::path::PathBuf {
    out.map(std::path::Path::to_path_buf).unwrap_or_else(|| {
        let stem = config
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| fallback.into());
        std::path::PathBuf::from("results").join(stem)
    })
}
