//! Shared helpers of the optimiser tests (module `fake` of the `optimize` crate; included by
//! `tests/optimize_resume.rs` with `#[path]`): a fake backend
//! whose seat a_w is an analytic function of the controller with a known optimum plus road
//! noise, that records every instance it is asked to run, and config writers.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use ridesweep::cli::optimize_cmd::OptimizeArgs;
use ridesweep::gpu::BackendChoice;
use ridesweep::optimize::FrontSpec;
use ridesweep::sim::{
    metric_names, Backend, BackendInfo, InstanceOutcome, InstanceParams, Scenario,
};

/// The optimum of the fake objective: Γ = 200 1/s, τ = 0.3 s, b_susp_scale = 1.5.
pub const GAMMA_OPT: f64 = 200.0;
pub const TAU_OPT: f64 = 0.3;
pub const B_SUSP_OPT: f64 = 1.5;

fn unit(seed: u32, salt: u32) -> f64 {
    let h = ridesweep::road::rng::hash32(seed, 99, salt);
    (h >> 8) as f64 / 16_777_216.0 - 0.5
}

/// The fake's seat a_w: 0.5 + (ln Γ/200)² + (ln τ/0.3)² m/s², plus (ln b/1.5)² − (ln 1/1.5)²
/// for the suspension damping factor b (0 at the file's b = 1, so that designs without it
/// are unchanged), plus road noise common to every candidate (±0.05) and noise of the road ×
/// candidate pair (±0.02, not common).
pub fn fake_a_w(p: &InstanceParams) -> f64 {
    if !p.control.active {
        return 1.5 + 0.05 * unit(p.road_seed, 0);
    }
    let g = (p.control.gamma[0] / GAMMA_OPT).ln();
    let t = (p.control.tau / TAU_OPT).ln();
    let (b, b1) = (
        (p.passive.b_susp / B_SUSP_OPT).ln(),
        (1.0 / B_SUSP_OPT).ln(),
    );
    let pair = (p.control.gamma[0].to_bits()
        ^ p.control.tau.to_bits().rotate_left(17)
        ^ (p.passive.b_susp.to_bits() ^ 1f64.to_bits()).rotate_left(29)) as u32;
    0.5 + g * g
        + t * t
        + (b * b - b1 * b1)
        + 0.05 * unit(p.road_seed, 0)
        + 0.02 * unit(p.road_seed, pair)
}

/// The fake backend: records every instance; seat a_w as [`fake_a_w`], the largest corner's
/// travel peak 0.05 m · Γ/200, a controlled car airborne on odd roads (`regime.code` 1, airborne
/// share 0.1 · Γ/200), everything else 0.
#[derive(Default)]
pub struct FakeOpt {
    pub calls: AtomicUsize,
    pub seen: Mutex<Vec<InstanceParams>>,
}

impl Backend for FakeOpt {
    fn info(&self) -> BackendInfo {
        BackendInfo {
            kind: "fake".into(),
            device: "analytic".into(),
        }
    }
    fn max_batch(&self, _scn: &Scenario) -> usize {
        100_000
    }
    fn run_batch(
        &self,
        scn: &Scenario,
        batch: &[InstanceParams],
        _progress: &(dyn Fn(u64) + Sync),
    ) -> ridesweep::Result<Vec<InstanceOutcome>> {
        self.calls.fetch_add(1, Ordering::SeqCst);
        self.seen.lock().unwrap().extend_from_slice(batch);
        let names = metric_names();
        let at = |n: &str| names.iter().position(|m| m == n).unwrap();
        let (aw, tr) = (at("seat.a_w"), at("travel_2.peak"));
        let (code, air) = (at("regime.code"), at("regime.airborne_share_max"));
        Ok(batch
            .iter()
            .map(|p| {
                let mut m = vec![0.0; names.len()];
                m[aw] = fake_a_w(p);
                m[tr] = if p.control.active {
                    0.05 * p.control.gamma[0] / GAMMA_OPT
                } else {
                    0.03
                };
                // A controlled car lifts a wheel on odd roads, for 0.1 · Γ/200 of the window.
                if p.control.active && p.road_seed % 2 == 1 {
                    m[code] = 1.0;
                    m[air] = 0.1 * p.control.gamma[0] / GAMMA_OPT;
                }
                InstanceOutcome {
                    params: *p,
                    steps_taken: scn.steps,
                    metrics: Ok(m),
                }
            })
            .collect())
    }
}

/// Writes an optimisation config on the paper's model into `dir`: `optimize_extra` is
/// appended to the `[optimize]` table (before its sub-tables), `constraints` after them.
pub fn write_config(dir: &Path, name: &str, optimize_extra: &str, constraints: &str) -> PathBuf {
    let base = super::common::repo().join("configs/paper.toml");
    let text = format!(
        "base = {base:?}\n\n[controller]\nkind = \"sliding_mode\"\ntau = 0.3\n\n\
         [simulation]\nduration_s = 2.0\n\n\
         [sweep]\nseed = 5\n\n[sweep.params]\nc = {{ classes = [\"B\", \"C\"] }}\n\
         speed = {{ dist = \"uniform\", lo = 10.0, hi = 30.0 }}\n\n\
         [optimize]\nseed = 3\npopulation = 8\ngenerations = 12\nroads = 6\nroads_max = 12\n\
         roads_growth = 1.3\nout_of_sample_roads = 40\nsigma0 = 0.3\n\
         objective = {{ metric = \"seat.a_w\", measure = \"mean\" }}\n{optimize_extra}\n\
         [optimize.variables]\n\
         gamma = {{ lo = 50.0, hi = 1000.0, scale = \"log\", start = 800.0 }}\n\
         tau = {{ lo = 0.1, hi = 1.0, scale = \"log\", start = 0.12 }}\n\n{constraints}\n"
    );
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// Arguments of `ridesweep optimize CONFIG --out OUT`.
pub fn args(config: &Path, out: &Path, resume: bool, front: Vec<FrontSpec>) -> OptimizeArgs {
    OptimizeArgs {
        config: config.to_path_buf(),
        out: Some(out.to_path_buf()),
        backend: BackendChoice::Cpu,
        resume,
        front,
        quiet: true,
    }
}

/// The `x = …` value of the line of key `key` in best.toml (the first number).
pub fn best_value(best: &str, key: &str) -> f64 {
    let line = best
        .lines()
        .find(|l| l.starts_with(&format!("{key} =")))
        .unwrap_or_else(|| panic!("no {key} in best.toml:\n{best}"));
    let v = line.split('=').nth(1).unwrap();
    let v = v.split('#').next().unwrap().trim().trim_start_matches('[');
    v.split(',').next().unwrap().trim().parse().unwrap()
}
