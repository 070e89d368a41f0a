//! `ridesweep bench CONFIG`: the same instances through the GPU and the CPU path (all
//! cores) in one run; instance-steps per second of each and their ratio, GPU-only time from
//! timestamp queries where the adapter has them, and the achieved flop rate (flops of the
//! generated code per step) against the adapter's assumed peak.

use std::path::PathBuf;

use crate::config::load_config;
use crate::gpu::backend::GpuOptions;
use crate::gpu::validation::{assumed_peak_flops, run_both, sample_instances};
use crate::sim::Scenario;

/// Time the GPU against the CPU reference on the same work.
#[derive(clap::Args, Debug)]
pub struct BenchArgs {
    /// Configuration file (TOML), e.g. configs/paper.toml.
    pub config: PathBuf,
    /// Number of instances (half passive, half sliding-mode).
    #[arg(long, default_value_t = 256, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..))]
    pub instances: usize,
    /// Machine-readable output.
    #[arg(long)]
    pub json: bool,
    /// RK4 steps per instance (default: the config's duration / dt).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub steps: Option<u64>,
}

/// Runs the command.
pub fn run(args: &BenchArgs) -> anyhow::Result<()> {
    let mut cfg = load_config(&args.config)?;
    if let Some(steps) = args.steps {
        cfg.simulation.duration_s = steps as f64 * cfg.simulation.dt_s;
    }
    let scn = Scenario::new(cfg)?;
    let batch = sample_instances(&scn, args.instances.max(1), 7)?;
    let options = GpuOptions {
        timestamps: true,
        ..GpuOptions::default()
    };
    let both = run_both(&scn, &batch, options)?;
    let work = (batch.len() as u64 * scn.steps) as f64;
    let gpu_rate = work / both.gpu_s;
    let cpu_rate = work / both.cpu_s;
    let timing = both.backend.last_timing();
    // GPU-only time of the per-step work: integrate and ISO passes.
    let kernel_rate = timing
        .integrate_gpu_s
        .zip(timing.iso_gpu_s)
        .map(|(a, b)| work / (a + b));
    let (fp, fa) = both.backend.step_flops(&scn);
    let active = batch.iter().filter(|p| p.control.active).count() as f64;
    let flops_per_step =
        (fp as f64 * (batch.len() as f64 - active) + fa as f64 * active) / batch.len() as f64;
    let achieved = kernel_rate.unwrap_or(gpu_rate) * flops_per_step;
    let info = &both.backend.context().adapter_info;
    let adapter = both.backend.context().describe();
    let peak = assumed_peak_flops(&info.name);
    let threads = rayon::current_num_threads();
    let json = serde_json::json!({
        "adapter": adapter,
        "cpu": crate::sim::cpu_backend::cpu_model_name(),
        "cpu_threads": threads,
        "instances": batch.len(),
        "steps": scn.steps,
        "gpu_s": both.gpu_s,
        "cpu_s": both.cpu_s,
        "gpu_instance_steps_per_s": gpu_rate,
        "gpu_kernel_instance_steps_per_s": kernel_rate,
        "gpu_integrate_s": timing.integrate_gpu_s,
        "gpu_road_s": timing.road_gpu_s,
        "gpu_iso_s": timing.iso_gpu_s,
        "cpu_instance_steps_per_s": cpu_rate,
        "ratio": gpu_rate / cpu_rate,
        "flops_per_instance_step": flops_per_step,
        "achieved_flops": achieved,
        "assumed_peak_flops": peak.as_ref().map(|p| p.0),
        "peak_assumption": peak.as_ref().map(|p| p.1.clone()),
        "fraction_of_peak": peak.as_ref().map(|p| achieved / p.0),
    });
    if args.json {
        println!("{}", serde_json::to_string_pretty(&json)?);
    } else {
        println!("adapter: {adapter}");
        println!("{} instances × {} steps", batch.len(), scn.steps);
        println!(
            "GPU: {gpu_rate:.3e} instance-steps/s ({:.2} s wall)",
            both.gpu_s
        );
        if let Some(k) = kernel_rate {
            println!("GPU integrate kernels only (timestamps): {k:.3e} instance-steps/s");
        }
        println!(
            "CPU ({threads} threads): {cpu_rate:.3e} instance-steps/s ({:.2} s)",
            both.cpu_s
        );
        println!("ratio GPU/CPU: {:.2}", gpu_rate / cpu_rate);
        println!(
            "flops per instance-step: {flops_per_step:.0}; achieved {:.3e} flop/s",
            achieved
        );
        if let Some((p, why)) = &peak {
            println!(
                "fraction of assumed peak {p:.3e} flop/s ({why}): {:.2} %",
                100.0 * achieved / p
            );
        }
    }
    Ok(())
}
