//! `ridesweep validate CONFIG`: the same instances through the GPU and the f64 CPU path,
//! every per-instance metric compared.
//!
//! Tolerance (default 1e-3 relative): the GPU integrates in f32, whose rounding (2^-24)
//! grows over 10^4 RK4 steps and through the ISO filters to about 1e-5 in rms-type metrics
//! and about 1e-4 in peaks, MSDV and the high bands (measured on the paper config: ≤ 1.1e-4
//! over 256 instances); 1e-3 leaves a margin of about 10. The relative difference is
//! |g − c| / max(|c|, floor) with the floors of `gpu::compare` (channel metrics: 1e-3 × the
//! channel's unweighted rms, because the 50–80 Hz bands of the occupant segments hold only
//! 1e-4–1e-6 of it and sit at the f32 rounding level; other metrics: 1e-9 of their unit).

use std::path::PathBuf;

use anyhow::bail;

use crate::config::load_config;
use crate::gpu::backend::GpuOptions;
use crate::gpu::validation::{compare, run_both, sample_instances};
use crate::sim::Scenario;

/// Compare the GPU with the CPU reference on random instances around a config.
#[derive(clap::Args, Debug)]
pub struct ValidateArgs {
    /// Configuration file (TOML), e.g. configs/paper.toml.
    pub config: PathBuf,
    /// Number of instances (half passive, half sliding-mode).
    #[arg(long, default_value_t = 200)]
    pub instances: usize,
    /// Machine-readable output (`passed`, `instances`, `max_rel_diff`, `adapter`, …).
    #[arg(long)]
    pub json: bool,
    /// Seed of the instance sampling.
    #[arg(long, default_value_t = 1)]
    pub seed: u32,
    /// Largest accepted relative difference.
    #[arg(long, default_value_t = 1e-3)]
    pub tolerance: f64,
}

/// Runs the command; an error (exit code ≠ 0) when a difference exceeds the tolerance.
pub fn run(args: &ValidateArgs) -> anyhow::Result<()> {
    let scn = Scenario::new(load_config(&args.config)?)?;
    let batch = sample_instances(&scn, args.instances.max(1), args.seed)?;
    let both = run_both(&scn, &batch, GpuOptions::default())?;
    let cmp = compare(&both.gpu, &both.cpu)?;
    let (worst, worst_name) = cmp.worst();
    let passed = worst <= args.tolerance && cmp.divergence_mismatches == 0;
    let adapter = both.backend.context().describe();
    if args.json {
        let max: serde_json::Map<String, serde_json::Value> = cmp
            .names
            .iter()
            .zip(&cmp.max_rel_diff)
            .map(|(n, &v)| {
                (
                    n.clone(),
                    if v.is_finite() {
                        v.into()
                    } else {
                        serde_json::Value::Null
                    },
                )
            })
            .collect();
        println!(
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({
                "passed": passed,
                "instances": batch.len(),
                "steps": scn.steps,
                "tolerance": args.tolerance,
                "worst_metric": worst_name,
                "worst_rel_diff": worst,
                "divergence_mismatches": cmp.divergence_mismatches,
                "both_diverged": cmp.both_diverged,
                "max_rel_diff": max,
                "adapter": adapter,
                "gpu_s": both.gpu_s,
                "cpu_s": both.cpu_s,
            }))?
        );
    } else {
        println!("adapter: {adapter}");
        println!(
            "{} instances × {} steps: GPU {:.2} s, CPU {:.2} s",
            batch.len(),
            scn.steps,
            both.gpu_s,
            both.cpu_s
        );
        println!("largest relative difference per metric:");
        for (n, v) in cmp.names.iter().zip(&cmp.max_rel_diff) {
            println!("  {n:32} {v:.3e}");
        }
        println!(
            "worst: {worst:.3e} ({worst_name}); tolerance {:e}; divergence mismatches {}",
            args.tolerance, cmp.divergence_mismatches
        );
        println!("{}", if passed { "PASSED" } else { "FAILED" });
    }
    if !passed {
        bail!(
            "GPU and CPU differ beyond the tolerance: {worst:.3e} ({worst_name}) > {:e}, {} divergence mismatches",
            args.tolerance,
            cmp.divergence_mismatches
        );
    }
    Ok(())
}
