//! The f64 CPU reference as a [`Backend`], parallel over instances with rayon. It fills the
//! same accumulators as the kernel and shares the finishing code
//! ([`super::accumulators::cpu_outcome`]); `validate` and `bench` compare it with the GPU.

use std::sync::atomic::{AtomicU64, Ordering};

use rayon::prelude::*;

use super::accumulators::cpu_outcome;
use crate::error::Result;
use crate::sim::{Backend, BackendInfo, InstanceOutcome, InstanceParams, Scenario};

/// The CPU reference backend (all cores).
#[derive(Clone, Copy, Debug, Default)]
pub struct ReferenceCpuBackend;

/// The CPU's model name from /proc/cpuinfo, where there is one.
pub fn cpu_model_name() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, v)| v.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into())
}

impl Backend for ReferenceCpuBackend {
    fn info(&self) -> BackendInfo {
        BackendInfo {
            kind: "cpu".into(),
            device: format!(
                "{}, {} threads",
                cpu_model_name(),
                rayon::current_num_threads()
            ),
        }
    }

    fn max_batch(&self, _scn: &Scenario) -> usize {
        usize::MAX
    }

    fn run_batch(
        &self,
        scn: &Scenario,
        batch: &[InstanceParams],
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<Vec<InstanceOutcome>> {
        let done = AtomicU64::new(0);
        batch
            .par_iter()
            .enumerate()
            .map(|(i, p)| {
                let o = cpu_outcome(scn, p, i as u64)?;
                progress(done.fetch_add(scn.steps, Ordering::Relaxed) + scn.steps);
                Ok(o)
            })
            .collect()
    }
}
