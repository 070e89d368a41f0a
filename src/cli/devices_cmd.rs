//! `ridesweep devices`: the GPU adapters wgpu can see, in the order `--backend auto` tries them.

use crate::gpu::context::{describe_adapter, list_adapters, NO_ADAPTER_HINT};

/// List the GPU adapters (Vulkan first; llvmpipe is a software one).
#[derive(clap::Args, Debug)]
pub struct DevicesArgs {
    /// Machine-readable output.
    #[arg(long)]
    pub json: bool,
}

/// Runs the command.
pub fn run(args: &DevicesArgs) -> anyhow::Result<()> {
    let adapters = list_adapters();
    let rows: Vec<serde_json::Value> = adapters
        .iter()
        .map(|a| {
            let info = a.get_info();
            let limits = a.limits();
            let f = a.features();
            serde_json::json!({
                "name": info.name,
                "device_type": format!("{:?}", info.device_type),
                "backend": format!("{:?}", info.backend),
                "driver": info.driver,
                "driver_info": info.driver_info,
                "max_storage_buffer_binding_size": limits.max_storage_buffer_binding_size,
                "max_buffer_size": limits.max_buffer_size,
                "max_compute_workgroups_per_dimension": limits.max_compute_workgroups_per_dimension,
                "timestamp_query": f.contains(wgpu::Features::TIMESTAMP_QUERY),
                "shader_f64": f.contains(wgpu::Features::SHADER_F64),
                "summary": describe_adapter(&info),
            })
        })
        .collect();
    if args.json {
        crate::outln!(
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({ "adapters": rows }))?
        )?;
    } else {
        for (i, r) in rows.iter().enumerate() {
            crate::outln!(
                "{i}: {}{}\n   storage binding ≤ {} MiB, buffer ≤ {} MiB, timestamps {}, f64 {}",
                r["summary"].as_str().unwrap_or(""),
                if i == 0 { "  [preferred]" } else { "" },
                r["max_storage_buffer_binding_size"].as_u64().unwrap_or(0) >> 20,
                r["max_buffer_size"].as_u64().unwrap_or(0) >> 20,
                r["timestamp_query"],
                r["shader_f64"],
            )?;
        }
    }
    if rows.is_empty() {
        // Scripts and CI ask `devices` whether a GPU is there: say no by the exit code too.
        return Err(super::exit::CheckFailed(NO_ADAPTER_HINT.to_string()).into());
    }
    Ok(())
}
