//! The work behind `ridesweep validate` and `ridesweep bench`: sampling instances around a
//! config, running them through both paths, comparing, timing.

use std::time::Instant;

use super::backend::{GpuBackend, GpuOptions};
use super::compare::relative_differences;
use super::context::GpuContext;
use crate::error::{Error, Result};
use crate::road::rng::{hash32, unit_from_bits, Stream};
use crate::sim::{metric_names, Backend, CpuBackend, InstanceOutcome, InstanceParams, Scenario};

/// A uniform in [lo, hi) from the Sampling stream.
fn uniform(seed: u32, counter: u32, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * unit_from_bits(hash32(seed, Stream::Sampling as u32, counter))
}

/// `n` instances around the config's values (seeded by `seed`): random road seeds, C in
/// [0.5, 2]× the config's, speeds in [0.5, 1.5]× the config's; every other instance
/// sliding-mode with each Γ in [0.5, 1.5]× and each α in [0.5, 1.5]× the config's, and
/// τ in [0.1, 0.3] s (τ ≥ 0.1: with τ = 0.01 the closed loop has a slowly unstable
/// wheel-hop mode, Re λ ≈ +0.6 /s at 8.9 Hz, which makes f32/f64 comparisons
/// ill-conditioned over long runs).
pub fn sample_instances(scn: &Scenario, n: usize, seed: u32) -> Result<Vec<InstanceParams>> {
    sample_instances_on_roads(scn, n, 1, seed)
}

/// [`sample_instances`] on common random roads: instances i share road i / `per_road`
/// (so each road carries passive and sliding-mode instances at several C and speeds, as a
/// study's grid cells and scenarios do). `per_road` = 1: a road per instance.
pub fn sample_instances_on_roads(
    scn: &Scenario,
    n: usize,
    per_road: usize,
    seed: u32,
) -> Result<Vec<InstanceParams>> {
    let per_road = per_road.max(1);
    let base = scn.base_instance(0)?;
    let ctrl = scn.base_control();
    Ok((0..n)
        .map(|i| {
            let c = |k: u32| (i as u32).wrapping_mul(64).wrapping_add(k);
            let mut p = base;
            p.road_seed = hash32(seed, Stream::RoadSeed as u32, (i / per_road) as u32);
            p.c = base.c * uniform(seed, c(0), 0.5, 2.0);
            p.speed = base.speed * uniform(seed, c(1), 0.5, 1.5);
            p.control = ctrl;
            p.control.active = i % 2 == 1;
            if p.control.active {
                for k in 0..3 {
                    p.control.gamma[k] = ctrl.gamma[k] * uniform(seed, c(2 + k as u32), 0.5, 1.5);
                    p.control.alpha[k] = ctrl.alpha[k] * uniform(seed, c(5 + k as u32), 0.5, 1.5);
                }
                p.control.tau = uniform(seed, c(8), 0.1, 0.3);
            }
            p
        })
        .collect())
}

/// Outcomes of both paths and their wall-clock times.
pub struct BothPaths {
    /// GPU outcomes.
    pub gpu: Vec<InstanceOutcome>,
    /// CPU outcomes.
    pub cpu: Vec<InstanceOutcome>,
    /// GPU wall time, s (upload, road synthesis, integration, readback; pipelines built).
    pub gpu_s: f64,
    /// CPU wall time, s.
    pub cpu_s: f64,
    /// The GPU backend (for its timing and adapter).
    pub backend: GpuBackend,
}

/// Runs `batch` on a GPU (the preferred adapter) and on the CPU (all cores). The GPU's
/// pipelines are built before the clock starts (a warm-up run of one instance).
pub fn run_both(
    scn: &Scenario,
    batch: &[InstanceParams],
    options: GpuOptions,
) -> Result<BothPaths> {
    let backend = GpuBackend::new(GpuContext::new()?, options);
    for p in batch {
        scn.check_step(&p.control)?;
    }
    backend.run_batch(scn, &batch[..1.min(batch.len())], &|_| {})?;
    // Each path pays for its own roads' IRI (a host cache would give the second path the
    // first one's work for free).
    crate::sim::road_columns::clear_iri_cache();
    let t = Instant::now();
    let gpu = backend.run_batch(scn, batch, &|_| {})?;
    let gpu_s = t.elapsed().as_secs_f64();
    crate::sim::road_columns::clear_iri_cache();
    let t = Instant::now();
    let cpu = CpuBackend::default().run_batch(scn, batch, &|_| {})?;
    let cpu_s = t.elapsed().as_secs_f64();
    Ok(BothPaths {
        gpu,
        cpu,
        gpu_s,
        cpu_s,
        backend,
    })
}

/// [`run_both`] for `validate`, where the outcomes matter and the times only inform: the CPU
/// batch runs on a thread of its own while the GPU context is created, its pipelines
/// compile (llvmpipe's LLVM builds a pipeline on one thread: about a third of a short
/// validation's wall time, measured) and the GPU batch runs; no warm-up run. The outcomes
/// equal `run_both`'s (neither path reads the other's results; the IRI cache holds the
/// values either path would compute, `sim::road_columns`); the two times overlap, and
/// `gpu_s` includes the pipeline builds.
pub fn run_both_overlapped(
    scn: &Scenario,
    batch: &[InstanceParams],
    options: GpuOptions,
) -> Result<BothPaths> {
    for p in batch {
        scn.check_step(&p.control)?;
    }
    std::thread::scope(|s| {
        let cpu = s.spawn(|| {
            let t = Instant::now();
            let out = CpuBackend::default().run_batch(scn, batch, &|_| {});
            (out, t.elapsed().as_secs_f64())
        });
        let t = Instant::now();
        let gpu = GpuContext::new().and_then(|ctx| {
            let backend = GpuBackend::new(ctx, options);
            let out = backend.run_batch(scn, batch, &|_| {})?;
            Ok((backend, out))
        });
        let gpu_s = t.elapsed().as_secs_f64();
        let (cpu, cpu_s) = cpu
            .join()
            .map_err(|_| Error::Other("the CPU path's thread panicked".into()))?;
        let (backend, gpu) = gpu?;
        Ok(BothPaths {
            gpu,
            cpu: cpu?,
            gpu_s,
            cpu_s,
            backend,
        })
    })
}

/// The comparison of two sets of outcomes.
#[derive(Clone, Debug)]
pub struct Comparison {
    /// Metric names, [`metric_names`] order.
    pub names: Vec<String>,
    /// Largest relative difference per metric (see `compare`).
    pub max_rel_diff: Vec<f64>,
    /// The instance (index into the batch) that set each largest difference; None where
    /// no instance gave a number (every value NaN on both paths, or every instance 0).
    pub worst_instance: Vec<Option<usize>>,
    /// The instances where exactly one path diverged (indices into the batch).
    pub mismatched: Vec<usize>,
    /// Instances where exactly one path diverged.
    pub divergence_mismatches: usize,
    /// Instances where both diverged.
    pub both_diverged: usize,
}

impl Comparison {
    /// The largest difference over all metrics and its metric.
    pub fn worst(&self) -> (f64, &str) {
        self.max_rel_diff
            .iter()
            .zip(&self.names)
            .filter(|(v, _)| !v.is_nan())
            .fold(
                (0.0, ""),
                |acc, (&v, n)| if v > acc.0 { (v, n) } else { acc },
            )
    }
}

/// Compares GPU outcomes with CPU ones, metric by metric.
pub fn compare(gpu: &[InstanceOutcome], cpu: &[InstanceOutcome]) -> Result<Comparison> {
    if gpu.len() != cpu.len() {
        return Err(Error::Other(format!(
            "{} GPU outcomes for {} CPU ones",
            gpu.len(),
            cpu.len()
        )));
    }
    let names = metric_names();
    let mut max = vec![0.0; names.len()];
    let mut worst = vec![None; names.len()];
    let mut mismatched = Vec::new();
    let mut both = 0;
    for (i, (g, c)) in gpu.iter().zip(cpu).enumerate() {
        match (&g.metrics, &c.metrics) {
            (Ok(gm), Ok(cm)) => {
                // NaN (neither path computed the metric) never replaces a number.
                for (k, &d) in relative_differences(&names, gm, cm).iter().enumerate() {
                    if !d.is_nan() && (worst[k].is_none() || d > max[k]) {
                        max[k] = d;
                        worst[k] = Some(i);
                    }
                }
            }
            (Err(_), Err(_)) => both += 1,
            _ => mismatched.push(i),
        }
    }
    Ok(Comparison {
        names,
        max_rel_diff: max,
        worst_instance: worst,
        divergence_mismatches: mismatched.len(),
        mismatched,
        both_diverged: both,
    })
}
