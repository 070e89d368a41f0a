//! What the stages of one `run_batch` share, so that they travel as two values instead of
//! seven: the run (device, pipelines, scenario, knobs, progress) and the sub-batch in hand.

use super::options::GpuOptions;
use crate::gpu::context::GpuContext;
use crate::gpu::kernels::Kernels;
use crate::sim::{InstanceParams, Scenario};

/// One `run_batch` on the device: the same for each of its sub-batches.
pub(super) struct BatchRun<'a> {
    /// The device.
    pub ctx: &'a GpuContext,
    /// The scenario's compiled pipelines.
    pub kernels: &'a Kernels,
    /// The scenario every instance runs.
    pub scn: &'a Scenario,
    /// The backend's knobs.
    pub options: &'a GpuOptions,
    /// Called with the instance-steps done so far in the whole batch.
    pub progress: &'a (dyn Fn(u64) + Sync),
}

/// A slice of the batch that fits the device's buffers.
#[derive(Clone, Copy)]
pub(super) struct SubBatch<'a> {
    /// Its instances.
    pub params: &'a [InstanceParams],
    /// Index of its first instance in the batch (error messages name instances by it).
    pub first_index: u64,
}

impl SubBatch<'_> {
    /// Instances in the sub-batch.
    pub fn len(&self) -> u64 {
        self.params.len() as u64
    }

    /// Instance-steps of the batch before this sub-batch (the progress it starts from).
    pub fn steps_before(&self, scn: &Scenario) -> u64 {
        self.first_index * scn.steps
    }
}
