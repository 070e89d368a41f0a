//! The shared test harness of every test crate (`tests/<crate>/main.rs` declares it with
//! `#[path = "../common/mod.rs"] mod common;`, its modules reach it as `crate::common`):
//! configs, scenarios, test models with known solutions, and a runner for the binary here;
//! the GPU tests' device and samplings (`gpu_support`), the lane-kernel tests' random
//! controller settings (`lane_cases`), the sweep tests' fake backend
//! (`sweep_fake`) and the occupant criteria of issue 8 (`biodynamics_criteria`) beside it.
#![allow(dead_code)]

pub mod biodynamics_criteria;
pub mod gpu_support;
pub mod lane_cases;
pub mod sweep_fake;
pub mod test_models;

use std::path::{Path, PathBuf};
use std::process::Output;

use ridesweep::config::{load_config, Config};
use ridesweep::sim::Scenario;

/// Repository root.
pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The paper's configuration, parsed.
pub fn paper_config() -> Config {
    load_config(&repo().join("configs/paper.toml")).expect("configs/paper.toml loads")
}

/// The paper's scenario with `edit` applied to its config.
pub fn scenario_with(edit: impl FnOnce(&mut Config)) -> Scenario {
    let mut cfg = paper_config();
    edit(&mut cfg);
    Scenario::new(cfg).expect("valid scenario")
}

/// Runs the `ridesweep` binary with `args` in the repository root.
pub fn ridesweep(args: &[&str]) -> Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_ridesweep"))
        .args(args)
        .current_dir(repo())
        .output()
        .expect("ridesweep binary runs")
}

/// Writes the paper config with `line_edit` applied to its text into `dir`, returns the path.
pub fn edited_paper_toml(dir: &Path, name: &str, line_edit: impl Fn(&str) -> String) -> PathBuf {
    let text = std::fs::read_to_string(repo().join("configs/paper.toml")).unwrap();
    let out: Vec<String> = text.lines().map(line_edit).collect();
    let path = dir.join(name);
    std::fs::write(&path, out.join("\n")).unwrap();
    path
}
