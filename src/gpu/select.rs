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

/// The backend for `kind`. `Auto` prints one line to stderr saying which path it took and
/// why: without an adapter how to get one (the CPU path), on a software-only adapter the
/// CPU path where the bench measured it faster (`lanes::auto`); `Gpu` without one is an [`Error::Gpu`].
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
            // A software adapter runs the shaders on the CPU cores: the CPU path where it
            // measured faster there (`lanes::auto`), saying so.
            Ok(ctx) => match crate::sim::lanes::auto::prefer_cpu_path(
                ctx.adapter_info.device_type,
                &ctx.describe(),
            ) {
                Ok(why) => {
                    // The adapter named, as on the shader path: the record is of one adapter.
                    eprintln!(
                        "ridesweep: --backend auto: the f64 CPU path, not the shaders on {}: {why}",
                        ctx.describe()
                    );
                    Ok(Box::new(CpuBackend::default()))
                }
                Err(why) => {
                    eprintln!(
                        "ridesweep: --backend auto: the GPU path on {}: {why}",
                        ctx.describe()
                    );
                    Ok(Box::new(GpuBackend::new(ctx, options)))
                }
            },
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
