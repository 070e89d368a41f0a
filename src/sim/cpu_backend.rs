//! The CPU reference backend: f64 RK4 on all cores (rayon), one instance per task.

use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};

use super::backend::{Backend, BackendInfo, Divergence, InstanceOutcome};
use super::evaluate::InstanceEvaluator;
use super::scenario::{InstanceParams, Scenario};
use super::vehicle_ode::{integrate_instance, road_grid};
use crate::error::{Error, Result};

/// The f64 reference path.
#[derive(Clone, Debug, Default)]
pub struct CpuBackend {
    /// Worker threads (0: rayon's default, all cores).
    pub threads: usize,
}

/// Runs one instance on the CPU and evaluates it: the reference every other path is checked against.
pub fn run_instance_cpu(scn: &Scenario, p: &InstanceParams, index: u64) -> InstanceOutcome {
    let grid = road_grid(scn, p);
    let mut eval = match InstanceEvaluator::new(scn, p) {
        Ok(e) => e,
        Err(e) => {
            return InstanceOutcome {
                params: *p,
                steps_taken: 0,
                metrics: Err(Divergence {
                    step: 0,
                    time_s: 0.0,
                    message: format!("evaluator: {e}"),
                }),
            }
        }
    };
    let mut samples = 0u64;
    let result = integrate_instance(scn, p, &grid, index, |s| {
        eval.push(s);
        samples += 1;
    });
    let steps_taken = samples.saturating_sub(1);
    match result {
        Ok(_) => InstanceOutcome {
            params: *p,
            steps_taken,
            metrics: Ok(eval.finish(scn)),
        },
        Err(Error::Diverged {
            step,
            time_s,
            message,
            ..
        }) => InstanceOutcome {
            params: *p,
            steps_taken,
            metrics: Err(Divergence {
                step,
                time_s,
                message,
            }),
        },
        Err(e) => InstanceOutcome {
            params: *p,
            steps_taken,
            metrics: Err(Divergence {
                step: steps_taken,
                time_s: steps_taken as f64 * scn.dt,
                message: e.to_string(),
            }),
        },
    }
}

impl Backend for CpuBackend {
    fn info(&self) -> BackendInfo {
        let threads = if self.threads == 0 {
            rayon::current_num_threads()
        } else {
            self.threads
        };
        BackendInfo {
            kind: "cpu".into(),
            device: format!("{} ({threads} threads, f64)", cpu_model_name()),
        }
    }

    fn max_batch(&self, _scn: &Scenario) -> usize {
        4096
    }

    fn run_batch(
        &self,
        scn: &Scenario,
        batch: &[InstanceParams],
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<Vec<InstanceOutcome>> {
        for p in batch {
            scn.check_road(p.speed)?;
        }
        let done = AtomicU64::new(0);
        let work = || {
            batch
                .par_iter()
                .enumerate()
                .map(|(i, p)| {
                    let out = run_instance_cpu(scn, p, i as u64);
                    let d = done.fetch_add(scn.steps, Ordering::Relaxed) + scn.steps;
                    progress(d);
                    out
                })
                .collect()
        };
        if self.threads == 0 {
            Ok(work())
        } else {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(self.threads)
                .build()
                .map_err(|e| Error::Other(format!("thread pool: {e}")))?;
            Ok(pool.install(work))
        }
    }
}

/// The CPU's model name from /proc/cpuinfo, or "unknown CPU".
pub fn cpu_model_name() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|s| s.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into())
}
