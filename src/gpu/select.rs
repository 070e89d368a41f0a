//! Choosing the backend: a GPU adapter where one exists, else the CPU.

use super::backend::{GpuBackend, GpuOptions};
use super::context::{GpuContext, NO_ADAPTER_HINT};
use crate::error::{Error, Result};
use crate::sim::{Backend, CpuBackend, SyntheticBackend};

/// Which backend the user asked for.
#[derive(
    Clone,
    Copy,
    Debug,
    Default,
    PartialEq,
    Eq,
    clap::ValueEnum,
    serde::Serialize,
    serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum BackendChoice {
    /// A GPU adapter where one exists (Vulkan preferred; llvmpipe counts), else the CPU.
    #[default]
    Auto,
    /// The GPU; an error when there is no adapter.
    Gpu,
    /// The f64 CPU path.
    Cpu,
    /// A rehearsal, not physics: closed-form metric rows (`sim::synthetic_backend`), to run
    /// the pipeline at 10⁵…10⁸ instances and check its statistics against known answers.
    Synthetic,
}

/// The backend for `kind`. `Auto` without an adapter prints one line to stderr saying how
/// to get one and falls back to the CPU; `Gpu` without one is an [`Error::Gpu`].
pub fn select_backend(kind: BackendChoice) -> Result<Box<dyn Backend>> {
    select_backend_with(kind, GpuOptions::default())
}

/// [`select_backend`] with explicit GPU options.
pub fn select_backend_with(kind: BackendChoice, options: GpuOptions) -> Result<Box<dyn Backend>> {
    match kind {
        BackendChoice::Cpu => Ok(Box::new(CpuBackend::default())),
        BackendChoice::Synthetic => Ok(Box::new(SyntheticBackend)),
        BackendChoice::Gpu => Ok(Box::new(GpuBackend::new(GpuContext::new()?, options))),
        BackendChoice::Auto => match GpuContext::new() {
            Ok(ctx) => Ok(Box::new(GpuBackend::new(ctx, options))),
            Err(Error::Gpu(msg)) => {
                if msg == NO_ADAPTER_HINT {
                    eprintln!("ridesweep: {NO_ADAPTER_HINT}; using the CPU backend");
                } else {
                    eprintln!("ridesweep: GPU unavailable ({msg}); using the CPU backend");
                }
                Ok(Box::new(CpuBackend::default()))
            }
            Err(e) => Err(e),
        },
    }
}
