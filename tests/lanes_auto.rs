//! `--backend auto` on a software adapter chooses by the bench's record of both paths on
//! this machine (`lanes::auto`): the CPU path only where a record of this CPU, adapter and
//! lane width measured it faster; hardware adapters keep the shaders.
//!
//! Its own binary (not in a test crate): it sets RIDESWEEP_BENCH_RECORD, which is process-wide.

use ridesweep::sim::cpu_backend::cpu_model_name;
use ridesweep::sim::lanes::auto::{prefer_cpu_path, write_record, BenchRecord};
use wgpu::DeviceType;

#[test]
fn auto_follows_the_bench_record() {
    let dir = tempfile::tempdir().unwrap();
    // One test function: the variable is process-wide.
    std::env::set_var("RIDESWEEP_BENCH_RECORD", dir.path().join("record.json"));
    let adapter = "llvmpipe (test)";
    let no_record = prefer_cpu_path(DeviceType::Cpu, adapter).unwrap_err();
    assert!(
        no_record.contains("no `ridesweep bench` record"),
        "{no_record}"
    );
    let mut r = BenchRecord {
        cpu: cpu_model_name(),
        adapter: adapter.into(),
        lanes: ridesweep::sim::lanes::lane_width(),
        threads: 2,
        cpu_instance_steps_per_s: 2.0e6,
        gpu_instance_steps_per_s: 1.0e6,
        bench: "bench configs/paper.toml --instances 1024".into(),
    };
    write_record(&r).unwrap();
    let why = prefer_cpu_path(DeviceType::Cpu, adapter).expect("CPU measured faster");
    assert!(
        why.contains("2.00× faster") && why.contains("--backend gpu"),
        "{why}"
    );
    // A hardware adapter, another adapter, another CPU: the shaders.
    assert!(prefer_cpu_path(DeviceType::DiscreteGpu, adapter).is_err());
    assert!(prefer_cpu_path(DeviceType::Cpu, "SwiftShader").is_err());
    // Issue 31 item 19: a record of llvmpipe on GL read by a command on llvmpipe on Vulkan
    // said only "another CPU, adapter or lane width"; it names both adapters.
    let gl = "llvmpipe (LLVM 15.0.6, 256 bits) (Cpu, Gl, driver llvmpipe)";
    let vk = "llvmpipe (LLVM 15.0.6, 256 bits) (Cpu, Vulkan, driver llvmpipe)";
    r.adapter = gl.into();
    write_record(&r).unwrap();
    let why = prefer_cpu_path(DeviceType::Cpu, vk).unwrap_err();
    assert!(
        why.contains("another adapter") && why.contains(gl) && why.contains(vk),
        "{why}"
    );
    r.adapter = adapter.into();
    write_record(&r).unwrap();
    r.cpu = "another CPU".into();
    write_record(&r).unwrap();
    assert!(prefer_cpu_path(DeviceType::Cpu, adapter).is_err());
    // The shaders measured faster: the shaders.
    r.cpu = cpu_model_name();
    r.cpu_instance_steps_per_s = 0.5e6;
    write_record(&r).unwrap();
    let why = prefer_cpu_path(DeviceType::Cpu, adapter).unwrap_err();
    assert!(why.contains("measured faster than the CPU path"), "{why}");
    // A near tie (CPU 5 % faster, inside the bench's run-to-run spread): the shaders keep
    // the choice, so that reruns do not flip between paths; 10 % faster takes the CPU path.
    r.cpu_instance_steps_per_s = 1.05e6;
    r.gpu_instance_steps_per_s = 1.0e6;
    write_record(&r).unwrap();
    let why = prefer_cpu_path(DeviceType::Cpu, adapter).unwrap_err();
    assert!(why.contains("within 10 %") && why.contains("1.05"), "{why}");
    r.cpu_instance_steps_per_s = 1.1e6;
    write_record(&r).unwrap();
    assert!(prefer_cpu_path(DeviceType::Cpu, adapter).is_ok());
    std::env::remove_var("RIDESWEEP_BENCH_RECORD");
}
