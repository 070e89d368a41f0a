//! The interface every integration backend (CPU reference, GPU) offers to the sweep, and
//! what one instance's run returns.

use serde::{Deserialize, Serialize};

use super::scenario::{InstanceParams, Scenario};
use crate::error::Result;

/// Why an instance produced no metrics: its state became non-finite.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Divergence {
    /// Step at which the state was first found non-finite.
    pub step: u64,
    /// Time of that step, s.
    pub time_s: f64,
    /// What was found.
    pub message: String,
}

/// The outcome of one instance.
#[derive(Clone, Debug, PartialEq)]
pub struct InstanceOutcome {
    /// The parameters it ran with.
    pub params: InstanceParams,
    /// RK4 steps actually taken (checked against the scenario's step count).
    pub steps_taken: u64,
    /// Metric values in [`super::metrics::metric_names`] order, or why there are none.
    pub metrics: std::result::Result<Vec<f64>, Divergence>,
}

/// What a backend says about itself (written into manifests).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BackendInfo {
    /// "cpu" or "gpu".
    pub kind: String,
    /// Adapter name and driver for the GPU; CPU model and thread count for the CPU.
    pub device: String,
}

/// An integration backend: runs a batch of instances of one scenario.
pub trait Backend: Sync {
    /// Name and device.
    fn info(&self) -> BackendInfo;
    /// Largest batch it accepts at once (GPU: from the adapter's buffer limits).
    fn max_batch(&self, scn: &Scenario) -> usize;
    /// Runs `batch`; calls `progress(done_instance_steps)` from time to time. A failure of
    /// the backend itself (lost device, validation error, cut-short kernel) is an `Err`;
    /// a diverged instance is an `Ok` outcome carrying its [`Divergence`].
    fn run_batch(
        &self,
        scn: &Scenario,
        batch: &[InstanceParams],
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<Vec<InstanceOutcome>>;

    /// [`Backend::run_batch`] for a run whose table keeps only the metric columns with
    /// `kept[k]` true (`metric_names()` order): a backend may leave the others NaN when
    /// leaving them out saves work (the rehearsal backend skips the FDP assessment of
    /// channels none of whose FDP columns is kept). Default: every column, as `run_batch`.
    fn run_batch_kept(
        &self,
        scn: &Scenario,
        batch: &[InstanceParams],
        progress: &(dyn Fn(u64) + Sync),
        kept: &[bool],
    ) -> Result<Vec<InstanceOutcome>> {
        let _ = kept;
        self.run_batch(scn, batch, progress)
    }
}
