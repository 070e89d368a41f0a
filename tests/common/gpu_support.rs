//! Shared helpers of the GPU tests: the device (or a loud skip), scenarios, samplings.
#![allow(dead_code)]

use ridesweep::config::{load_config, Config, ControllerKind};
use ridesweep::gpu::GpuContext;
use ridesweep::road::rng::{hash32, unit_from_bits};
use ridesweep::sim::{InstanceParams, Scenario};

/// The device, or None (with a loud line) where this machine has no adapter at all.
pub fn context() -> Option<GpuContext> {
    match GpuContext::new() {
        Ok(ctx) => {
            eprintln!("adapter: {}", ctx.describe());
            Some(ctx)
        }
        Err(e) if ridesweep::gpu::list_adapters().is_empty() => {
            eprintln!("SKIPPED: no GPU adapter ({e})");
            println!("SKIPPED: no GPU adapter");
            None
        }
        Err(e) => panic!("an adapter exists but no device could be opened: {e}"),
    }
}

/// The paper config, with the duration shortened to `duration_s` (CI has 2 cores).
pub fn paper_config(duration_s: f64) -> Config {
    let mut cfg = load_config(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/configs/paper.toml"
    )))
    .unwrap();
    cfg.simulation.duration_s = duration_s;
    // A drive shorter than the default metrics start (0.70 s at 20 m/s) has no evaluation
    // window and is refused; short test drives evaluate their second half instead.
    if duration_s < 1.0 {
        cfg.simulation.metrics_start_s = Some(duration_s / 2.0);
    }
    cfg
}

pub fn scenario(cfg: Config) -> Scenario {
    Scenario::new(cfg).unwrap()
}

/// A uniform in [lo, hi) from the project's generator (stream 99: test draws).
fn uniform(seed: u32, counter: u32, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * unit_from_bits(hash32(seed, 99, counter))
}

/// `n` instances around the config's values: random road seeds, C in [0.5, 2]× the
/// config's, speeds 10–30 m/s; every other one sliding-mode with Γ in [250, 750], α in
/// [0.4, 1.2] and τ in [0.1, 0.3] s (τ ≥ 0.1: the τ = 0.01 closed loop has a slowly
/// unstable wheel-hop mode, which makes f32/f64 comparisons ill-conditioned).
pub fn sample_instances(scn: &Scenario, n: usize, seed: u32) -> Vec<InstanceParams> {
    let base = scn.base_instance(0).unwrap();
    (0..n)
        .map(|i| {
            let c = |k: u32| (i as u32) * 16 + k;
            let mut p = base;
            p.road_seed = hash32(seed, 98, i as u32);
            p.c = base.c * uniform(seed, c(0), 0.5, 2.0);
            p.speed = uniform(seed, c(1), 10.0, 30.0);
            p.control = scn.base_control();
            p.control.active = i % 2 == 1;
            if p.control.active {
                for k in 0..3 {
                    p.control.gamma[k] = uniform(seed, c(2 + k as u32), 250.0, 750.0);
                    p.control.alpha[k] = uniform(seed, c(5 + k as u32), 0.4, 1.2);
                }
                p.control.tau = uniform(seed, c(8), 0.1, 0.3);
            }
            p
        })
        .collect()
}

pub fn with_controller(mut cfg: Config, kind: ControllerKind) -> Config {
    cfg.controller.kind = kind;
    cfg
}
