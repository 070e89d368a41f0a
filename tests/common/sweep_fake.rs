//! Shared helpers of the sweep tests (`crate::common::sweep_fake`): a deterministic
//! fake backend whose metrics are simple functions of the parameters, so that the sweep's
//! bookkeeping is tested fast and independently of the physics, and config builders.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use ridesweep::sim::{
    metric_names, Backend, BackendInfo, Divergence, InstanceOutcome, InstanceParams, Scenario,
};

/// The fake's seat a_w: grows with √C and speed, halves under control, and varies by road
/// (a uniform factor in [0.8, 1.2) from the road seed's top bits).
pub fn fake_a_w(p: &InstanceParams) -> f64 {
    let road = 0.8 + 0.4 * (p.road_seed >> 8) as f64 / 16_777_216.0;
    let ctl = if p.control.active {
        0.5 + 0.001 * p.control.tau
    } else {
        1.0
    };
    (p.c / 1e-6).sqrt() * p.speed / 20.0 * 0.4 * road * ctl
}

/// A fake backend. `diverge_every`: instances whose road seed is divisible by it diverge
/// (when controlled). `fail_after`: the backend fails on its batch number `fail_after`.
pub struct Fake {
    pub diverge_every: Option<u32>,
    pub fail_after: Option<usize>,
    pub max_batch: usize,
    pub calls: AtomicUsize,
    pub instances_run: AtomicUsize,
}

impl Default for Fake {
    fn default() -> Self {
        Self::new()
    }
}

impl Fake {
    pub fn new() -> Self {
        Fake {
            diverge_every: None,
            fail_after: None,
            max_batch: 1000,
            calls: AtomicUsize::new(0),
            instances_run: AtomicUsize::new(0),
        }
    }
}

impl Backend for Fake {
    fn info(&self) -> BackendInfo {
        BackendInfo {
            kind: "fake".into(),
            device: "test".into(),
        }
    }
    fn max_batch(&self, _scn: &Scenario) -> usize {
        self.max_batch
    }
    fn run_batch(
        &self,
        scn: &Scenario,
        batch: &[InstanceParams],
        progress: &(dyn Fn(u64) + Sync),
    ) -> ridesweep::Result<Vec<InstanceOutcome>> {
        let call = self.calls.fetch_add(1, Ordering::SeqCst);
        if Some(call) == self.fail_after {
            return Err(ridesweep::Error::Other(
                "fake backend: simulated crash".into(),
            ));
        }
        self.instances_run.fetch_add(batch.len(), Ordering::SeqCst);
        let names = metric_names();
        let out = batch
            .iter()
            .map(|p| {
                if p.control.active && self.diverge_every.is_some_and(|d| p.road_seed % d == 0) {
                    return InstanceOutcome {
                        params: *p,
                        steps_taken: 17,
                        metrics: Err(Divergence {
                            step: 17,
                            time_s: 17.0 * scn.dt,
                            message: "state non-finite, at x[3]".into(),
                        }),
                    };
                }
                let a = fake_a_w(p);
                let m = names
                    .iter()
                    .enumerate()
                    .map(|(k, n)| match n.as_str() {
                        "seat.a_w" => a,
                        "seat.health_zone" => {
                            if a > 0.86 {
                                2.0
                            } else if a > 0.43 {
                                1.0
                            } else {
                                0.0
                            }
                        }
                        n if n.ends_with(".fdp_hours") => 2.0 / (a * a),
                        n if n.starts_with("actuator_force") => {
                            if p.control.active {
                                4000.0 * a
                            } else {
                                0.0
                            }
                        }
                        n if n.starts_with("travel") => 0.2 * a,
                        _ => a * (1.0 + k as f64 * 1e-3),
                    })
                    .collect();
                InstanceOutcome {
                    params: *p,
                    steps_taken: scn.steps,
                    metrics: Ok(m),
                }
            })
            .collect();
        progress(batch.len() as u64 * scn.steps);
        Ok(out)
    }
}

/// The paper's model, road and simulation (configs/paper.toml) with a short duration
/// (the fake does not integrate, but the scenario is still compiled and checked: 1.5 s
/// leaves an evaluation window down to 5 m/s) and the given `[sweep]` text appended.
pub fn config_text(sweep: &str) -> String {
    let base =
        include_str!("../../configs/paper.toml").replace("duration_s = 5.0", "duration_s = 1.5");
    format!("{base}\n{sweep}\n")
}

/// Writes a config file into `dir` and returns its path.
pub fn write_config(dir: &Path, name: &str, sweep: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, config_text(sweep)).unwrap();
    p
}

/// Speed swept uniformly over 10–30 m/s (a `[sweep.params]` line).
pub const SPEED_10_30: &str = "speed = { dist = \"uniform\", lo = 10.0, hi = 30.0 }";
/// Roughness C swept log-uniformly over 5e-7–4e-6 m³/cycle, classes A–C (a `[sweep.params]` line).
pub const C_LOG_UNIFORM: &str = "c = { dist = \"log_uniform\", lo = 5e-7, hi = 4e-6 }";

/// The `[sweep]` text of the columnar and memory-budget tests: `instances` points drawn at
/// random (`seed`), in batches of `batch`, the `params` lines under `[sweep.params]`, each
/// point run passive and sliding-mode, then `rest` (further sections, as TOML text).
pub fn passive_and_smc(
    instances: u64,
    seed: u64,
    batch: u64,
    params: &[&str],
    rest: &str,
) -> String {
    format!(
        "\n[sweep]\ninstances = {instances}\nseed = {seed}\nsampling = \"random\"\nbatch = {batch}\n\n\
         [sweep.params]\n{}\n\n[[sweep.scenario]]\nname = \"passive\"\ncontroller = \"passive\"\n\n\
         [[sweep.scenario]]\nname = \"smc\"\ncontroller = \"sliding_mode\"\n{rest}",
        params.join("\n")
    )
}

/// A two-scenario sweep on common random roads.
pub const TWO_SCENARIOS: &str = r#"
[sweep]
instances = 40
seed = 7
sampling = "latin_hypercube"
batch = 16

[sweep.params]
speed = { dist = "uniform", lo = 10.0, hi = 30.0 }
c = { dist = "log_uniform", lo = 5e-7, hi = 4e-6 }
tau = { dist = "list", list = [0.05, 0.1] }

[[sweep.scenario]]
name = "passive"
controller = "passive"

[[sweep.scenario]]
name = "smc"
controller = "sliding_mode"
"#;

pub fn run_args(config: &Path, out: &Path) -> ridesweep::cli::run_cmd::RunArgs {
    ridesweep::cli::run_cmd::RunArgs {
        config: config.to_path_buf(),
        out: Some(out.to_path_buf()),
        backend: ridesweep::cli::run_cmd::BackendArg::Cpu,
        instances: None,
        shard: ridesweep::sweep::Shard::WHOLE,
        resume: false,
        quiet: true,
        memory: None,
    }
}

pub fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}
