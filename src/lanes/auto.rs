//! Whether `--backend auto` should take the f64 CPU path although a wgpu adapter exists:
//! when every adapter is a software one (`wgpu::DeviceType::Cpu`: llvmpipe, SwiftShader,
//! WARP), the shaders run on the same cores as the CPU path, and the lane path measured
//! faster there.
//!
//! The criterion is a recorded measurement, not one taken at every start (a measurement
//! would compile the shaders on the software driver first, seconds of every run):
//! `ridesweep bench configs/paper.toml --instances 1024`, both paths on the same two cores
//! in one run, gave the lane path (4 f64 lanes, AVX2 + FMA) [`MEASURED_CPU_OVER_SOFTWARE`]
//! times the instance-steps/s of llvmpipe's shader path (`results/bench/cpu-lanes-under-load.md`).
//! A software driver spreads its invocations over the cores as the CPU path does, so the
//! ratio carries to other core counts; without vector lanes (a CPU without AVX2 + FMA, one
//! lane) the CPU path has no such measurement and the shaders keep the choice.

use super::integrate::lane_width;

/// CPU path / llvmpipe shader path, instance-steps/s, in one bench run (see module docs).
pub const MEASURED_CPU_OVER_SOFTWARE: f64 = 1.0;

/// Lanes the measurement above was taken with; fewer lanes on this machine: no verdict.
pub const MEASURED_LANES: usize = 4;

/// For adapters of `device_types` (every adapter wgpu offers): `Some(reason)` when the CPU
/// path should run instead of the shaders, `None` to keep the adapter.
pub fn prefer_cpu_path(device_types: &[wgpu::DeviceType]) -> Option<String> {
    let software_only =
        !device_types.is_empty() && device_types.iter().all(|t| *t == wgpu::DeviceType::Cpu);
    let lanes = lane_width();
    (software_only && lanes >= MEASURED_LANES && MEASURED_CPU_OVER_SOFTWARE > 1.0).then(|| {
        format!(
            "the only adapter is a software one, and the f64 CPU path in {lanes} SIMD lanes \
             measured {MEASURED_CPU_OVER_SOFTWARE:.2}× its throughput on the same cores \
             (`ridesweep bench`); `--backend gpu` forces the shaders"
        )
    })
}
