//! The adapter's f32 FMA throughput, measured with a microkernel (`shaders/fma_peak.wgsl`):
//! the peak the bench compares the per-step kernels with, instead of an assumed one.

use bytemuck::{Pod, Zeroable};

use super::context::GpuContext;
use super::shader_source::compose;
use crate::error::{Error, Result};

/// vec4 FMA chains per iteration of the microkernel (twin of the kernel's a0..a7).
pub const PEAK_CHAINS: u64 = 8;
/// Flops per iteration of one invocation: chains × 4 lanes × 2 (multiply and add).
pub const PEAK_FLOPS_PER_ITERATION: u64 = PEAK_CHAINS * 4 * 2;
/// Loop iterations per invocation: below llvmpipe's 65 535 cut-off, long enough that the
/// loop overhead (one add and compare) is a few percent of the 8 FMAs.
pub const PEAK_ITERATIONS: u32 = 4096;

/// Uniform of the microkernel. WGSL twin: `PeakParams` in `fma_peak.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
struct PeakParams {
    iterations: u32,
    n_invocations: u32,
    pad0: u32,
    pad1: u32,
}

/// The measured peak.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeasuredPeak {
    /// Best f32 throughput seen, flop/s (FMA counted as 2).
    pub flops: f64,
    /// Invocations of the best run.
    pub invocations: u64,
    /// Seconds of the best run (GPU timestamps where available, else wall clock).
    pub seconds: f64,
    /// Whether the seconds come from timestamp queries.
    pub timestamps: bool,
    /// Entry point of the best run: `fma_peak` (fma builtin) or `mad_peak` (a·m + c).
    pub kernel: &'static str,
    /// Best throughput of each entry point, flop/s: (fma_peak, mad_peak).
    pub by_kernel: (f64, f64),
}

/// Runs the microkernel with doubling invocation counts until one run takes ≥ 0.2 s (or
/// 2^24 invocations), and returns the best throughput. Every invocation's iteration count
/// is checked, so a kernel cut short cannot pass for a fast one.
pub fn measure_fma_peak(ctx: &GpuContext) -> Result<MeasuredPeak> {
    let src = compose("fma_peak.wgsl", &[])?;
    let use_ts = ctx.has_timestamps();
    let mut best: Option<MeasuredPeak> = None;
    let mut by_kernel = (0.0, 0.0);
    for kernel in ["fma_peak", "mad_peak"] {
        let pipeline = ctx.pipeline("fma_peak.wgsl", &src, kernel)?;
        let mut n: u64 = 4096;
        loop {
            let (secs, ts) = run_once(ctx, &pipeline, n, use_ts)?;
            let flops = n as f64 * PEAK_ITERATIONS as f64 * PEAK_FLOPS_PER_ITERATION as f64 / secs;
            let slot = if kernel == "fma_peak" {
                &mut by_kernel.0
            } else {
                &mut by_kernel.1
            };
            *slot = flops.max(*slot);
            if best.map(|b| flops > b.flops).unwrap_or(true) {
                best = Some(MeasuredPeak {
                    flops,
                    invocations: n,
                    seconds: secs,
                    timestamps: ts,
                    kernel,
                    by_kernel: (0.0, 0.0),
                });
            }
            // At least two sizes, until one run takes 0.2 s (launch overhead amortised).
            if (secs >= 0.2 && n > 4096) || n >= 1 << 24 {
                break;
            }
            n *= 2;
        }
    }
    let mut best = best.ok_or_else(|| Error::Gpu("FMA microkernel: no run".into()))?;
    best.by_kernel = by_kernel;
    Ok(best)
}

fn run_once(
    ctx: &GpuContext,
    pipeline: &wgpu::ComputePipeline,
    n: u64,
    use_ts: bool,
) -> Result<(f64, bool)> {
    use wgpu::util::DeviceExt;
    let params = PeakParams {
        iterations: PEAK_ITERATIONS,
        n_invocations: n as u32,
        ..Default::default()
    };
    let pb = ctx
        .device
        .create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("peak params"),
            contents: bytemuck::bytes_of(&params),
            usage: wgpu::BufferUsages::UNIFORM,
        });
    let sink = ctx.empty_storage("peak sink", n * 4);
    let counts = ctx.empty_storage("peak counts", n * 4);
    let bg = ctx.bind(pipeline, &[&pb, &sink, &counts], &[])?;
    let groups = n.div_ceil(64);
    let (gx, gy) = (groups.min(65_535) as u32, groups.div_ceil(65_535) as u32);
    let ts = use_ts.then(|| ctx.timestamp_queries("peak timestamps"));
    let t0 = std::time::Instant::now();
    let gpu_s = ctx.run_pass("fma_peak", pipeline, &bg, (gx, gy, 1), ts.as_ref())?;
    let wall = t0.elapsed().as_secs_f64();
    let got: Vec<u32> = ctx.read_buffer(&counts, n as usize)?;
    if let Some(i) = got.iter().position(|&c| c != PEAK_ITERATIONS) {
        return Err(Error::Gpu(format!(
            "FMA microkernel: invocation {i} ran {} of {PEAK_ITERATIONS} iterations (cut short)",
            got[i]
        )));
    }
    Ok(match gpu_s {
        Some(s) if s > 0.0 => (s, true),
        _ => (wall, false),
    })
}
