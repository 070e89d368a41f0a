//! Whether `--backend auto` takes the f64 CPU path although a wgpu adapter exists: when the
//! adapter is a software one (`wgpu::DeviceType::Cpu`: llvmpipe, SwiftShader, WARP), the
//! shaders run on the same cores as the CPU path, and the choice goes to the path that
//! measured faster there.
//!
//! The measure is `ridesweep bench`'s, on this machine: a bench run on a software adapter
//! records both paths' instance-steps/s of that one run ([`BenchRecord`], a small JSON file
//! in the user's cache folder, or `$RIDESWEEP_BENCH_RECORD`), and `auto` takes the CPU path
//! when a record of this CPU, this adapter and this lane width says the CPU path was
//! faster by at least [`CPU_PATH_MARGIN`].
//! Measuring at every start instead would first compile the shaders on the software driver
//! (seconds of every run); a record of another machine says nothing about this one. With no
//! record the shaders keep the choice, as before; `--backend gpu` and `--backend cpu` force.

use serde::{Deserialize, Serialize};
use std::path::PathBuf;

use super::integrate::lane_width;
use crate::sim::cpu_backend::cpu_model_name;

/// How much faster the CPU path must have measured for `auto` to take it: 1.10 (10 %).
/// Why not 1: on this project's 2-core machine the two paths measured within 2 % of each
/// other (CPU/GPU 0.87–1.02 over one day's bench runs), and back-to-back bench runs of one
/// binary spread by 5–10 %; with a threshold of 1 each new bench record could flip the
/// choice, and the two paths' results differ in the 7th significant digit (f32 shaders,
/// f64 CPU), so reruns of one config would stop reproducing. Near a tie the shaders keep
/// the choice, as with no record.
pub const CPU_PATH_MARGIN: f64 = 1.10;

/// One bench run's throughputs of both paths on a software adapter.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BenchRecord {
    /// The CPU (`/proc/cpuinfo` model name).
    pub cpu: String,
    /// The adapter, as `GpuContext::describe` names it.
    pub adapter: String,
    /// f64 lanes of the CPU path.
    pub lanes: usize,
    /// CPU threads of the run.
    pub threads: usize,
    /// CPU path, instance-steps/s.
    pub cpu_instance_steps_per_s: f64,
    /// Shader path, instance-steps/s.
    pub gpu_instance_steps_per_s: f64,
    /// The bench's command line (config, instances).
    pub bench: String,
}

/// Where the record lives: `$RIDESWEEP_BENCH_RECORD`, else
/// `$XDG_CACHE_HOME/ridesweep/software-adapter-bench.json`, else under `~/.cache`.
pub fn record_path() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("RIDESWEEP_BENCH_RECORD") {
        return Some(PathBuf::from(p));
    }
    let cache = std::env::var_os("XDG_CACHE_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache")))?;
    Some(cache.join("ridesweep").join("software-adapter-bench.json"))
}

/// Writes `r` where `auto` reads it (best effort: a bench that cannot write its record
/// still reports; the error is returned for the bench to mention).
pub fn write_record(r: &BenchRecord) -> std::io::Result<PathBuf> {
    let path = record_path().ok_or_else(|| std::io::Error::other("no cache folder"))?;
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    std::fs::write(&path, serde_json::to_string_pretty(r)?)?;
    Ok(path)
}

/// The record, if there is a readable one.
pub fn read_record() -> Option<BenchRecord> {
    serde_json::from_str(&std::fs::read_to_string(record_path()?).ok()?).ok()
}

/// What differs between record `r` and this machine (CPU, adapter, lane width), naming
/// both sides: an adapter of another wgpu backend (llvmpipe on GL against llvmpipe on
/// Vulkan) reads as the same name otherwise.
fn record_differs(r: &BenchRecord, adapter: &str, lanes: usize) -> Option<String> {
    let cpu = cpu_model_name();
    if r.cpu != cpu {
        Some(format!("CPU (`{}`; this one is `{cpu}`)", r.cpu))
    } else if r.adapter != adapter {
        // wgpu reads WGPU_BACKEND (e.g. `gl`): set for one command and not another, the two
        // take different adapters of the same driver; say so where it is set.
        let env = std::env::var("WGPU_BACKEND")
            .map(|v| format!("; WGPU_BACKEND={v} is set here and narrows the adapters wgpu lists"))
            .unwrap_or_default();
        Some(format!(
            "adapter (`{}`; this command's is `{adapter}`{env})",
            r.adapter
        ))
    } else if r.lanes != lanes {
        Some(format!(
            "lane width ({} f64 lanes; this build's is {lanes})",
            r.lanes
        ))
    } else {
        None
    }
}

/// For the adapter `auto` would take (type and description): `Ok(reason)` to run the CPU
/// path instead, `Err(reason)` to keep the adapter; each reason one sentence for stderr.
pub fn prefer_cpu_path(
    device_type: wgpu::DeviceType,
    adapter: &str,
) -> std::result::Result<String, String> {
    if device_type != wgpu::DeviceType::Cpu {
        return Err("a hardware adapter".into());
    }
    let lanes = lane_width();
    let Some(r) = read_record() else {
        return Err(format!(
            "a software adapter, but no `ridesweep bench` record of both paths on it here \
             (run `ridesweep bench configs/paper.toml --instances 1024` once to let auto \
             choose by measure)"
        ));
    };
    if let Some(what) = record_differs(&r, adapter, lanes) {
        return Err(format!(
            "a software adapter; the bench record is of another {what} (run `ridesweep bench` \
             again)"
        ));
    }
    let ratio = r.cpu_instance_steps_per_s / r.gpu_instance_steps_per_s;
    let measured = format!(
        "CPU path {:.3e} vs shaders {:.3e} instance-steps/s in `ridesweep {}` on this machine",
        r.cpu_instance_steps_per_s, r.gpu_instance_steps_per_s, r.bench
    );
    if ratio >= CPU_PATH_MARGIN {
        Ok(format!(
            "the only adapter is a software one and the f64 CPU path ({lanes} SIMD lanes) \
             measured {ratio:.2}× faster ({measured}); `--backend gpu` forces the shaders"
        ))
    } else {
        Err(format!(
            "a software adapter, measured faster than the CPU path or within {:.0} % of it \
             ({measured}; CPU/shaders {ratio:.2}, the CPU path is taken from {CPU_PATH_MARGIN:.2})",
            (CPU_PATH_MARGIN - 1.0) * 100.0
        ))
    }
}
