//! `ridesweep bench CONFIG`: the same instances through the GPU and the CPU path (all
//! cores) in one run; instance-steps per second of each and their ratio, the GPU's stage
//! times from timestamp queries where the adapter has them, device bytes per instance, the
//! adapter's f32 FMA throughput measured with a microkernel and the per-step kernels'
//! fraction of it, and the GPU's throughput at several batch sizes. The same for the f64 CPU
//! path (SIMD lanes, `crate::sim::lanes`): its stage times from a second, clocked run, its flops
//! counted from the model data (`lanes::flops`) against a CPU f64 FMA microkernel on all
//! cores (`lanes::peak`).

use std::path::PathBuf;
use std::time::Instant;

use crate::config::load_config;
use crate::gpu::backend::{GpuBackend, GpuOptions, GpuTiming};
use crate::gpu::peak::{measure_fma_peak, MeasuredPeak};
use crate::gpu::validation::{run_both, sample_instances_on_roads, BothPaths};
use crate::gpu::GpuContext;
use crate::sim::evaluate::evaluator_design;
use crate::sim::lanes::{flops, measure_cpu_peak, CpuPeak, StageTimes};
use crate::sim::{Backend, CpuBackend, InstanceParams, Scenario};

/// Time the GPU against the CPU reference on the same work.
#[derive(clap::Args, Debug)]
pub struct BenchArgs {
    /// Configuration file (TOML), e.g. configs/paper.toml.
    pub config: PathBuf,
    /// Number of instances (half passive, half sliding-mode) run through both paths.
    #[arg(long, default_value_t = 256, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..))]
    pub instances: usize,
    /// Instances per road: consecutive instances share a road seed (common random roads,
    /// each road carrying passive and sliding-mode instances at several C and speeds).
    /// Default 10, the sharing of the road-class study's batches (each road in 5 grid cells
    /// × 2 scenarios); 1 gives every instance a road of its own.
    #[arg(long, default_value_t = 10)]
    pub instances_per_road: usize,
    /// GPU-only runs at these batch sizes (comma-separated instance counts, or `none`), to
    /// show how the per-instance throughput scales with the batch.
    #[arg(long, default_value = "256,1024,4096")]
    pub scan: String,
    /// RK4 steps per dispatch (default: the backend's).
    #[arg(long)]
    pub steps_per_dispatch: Option<u32>,
    /// Machine-readable output.
    #[arg(long)]
    pub json: bool,
    /// RK4 steps per instance (default: the config's duration / dt).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub steps: Option<u64>,
}

fn stage_json(t: &GpuTiming) -> serde_json::Value {
    serde_json::json!({
        "wall_s": t.wall_s,
        "road_gpu_s": t.road_gpu_s,
        "integrate_gpu_s": t.integrate_gpu_s,
        "iso_gpu_s": t.iso_gpu_s,
        "roads": t.roads,
        "dispatches": t.dispatches,
        "device_bytes_per_instance": t.device_bytes_per_instance,
    })
}

/// What the paired and the timed GPU runs measured, with the adapter's f32 peak.
struct GpuMeasured {
    /// The paired run of both paths (wall clock).
    both: BothPaths,
    gpu_rate: f64,
    cpu_rate: f64,
    gpu_timed_s: f64,
    timing: GpuTiming,
    /// Instance-steps per second of the per-step kernels alone, where timestamps exist.
    kernel_rate: Option<f64>,
    /// GPU-only time of roads, integration and ISO.
    gpu_busy_s: Option<f64>,
    flops_per_step: f64,
    achieved: f64,
    adapter: String,
    peak: MeasuredPeak,
}

/// What the clocked CPU run measured, with the CPU's f64 peak.
struct CpuMeasured {
    timed_s: f64,
    road_s: f64,
    integrate_s: f64,
    iso_s: f64,
    integrate_flops: f64,
    iso_flops: f64,
    integrate_achieved: f64,
    achieved: f64,
    peak: CpuPeak,
}

/// Runs the command.
pub fn run(args: &BenchArgs) -> anyhow::Result<()> {
    // Counts checked before anything is allocated or run.
    super::common::check_instance_count("--instances", args.instances)?;
    let sizes = parse_scan(&args.scan)?;
    let mut cfg = load_config(&args.config)?;
    if let Some(steps) = args.steps {
        cfg.simulation.duration_s = steps as f64 * cfg.simulation.dt_s;
    }
    let scn = Scenario::new(cfg)?;
    let per_road = args.instances_per_road.max(1);
    let batch = sample_instances_on_roads(&scn, args.instances.max(1), per_road, 7)?;
    // The wall-clock comparison runs the GPU path as a sweep does (one submission per chunk,
    // no timestamps: timed passes are submitted and read back one by one, which on llvmpipe
    // doubled the wall time). The stage times come from a second, timed run of the same batch.
    let mut options = GpuOptions::default();
    if let Some(c) = args.steps_per_dispatch {
        options.steps_per_dispatch = c;
    }
    let gpu = measure_gpu(&scn, &batch, &options)?;
    let threads = rayon::current_num_threads();
    let cpu = measure_cpu(&scn, &batch, &gpu, threads)?;
    let scan = run_scan(&scn, &batch[..1], &sizes, per_road, &options)?;

    let mut json = bench_json(&scn, &batch, per_road, &options, &gpu, threads, &scan);
    if let (Some(all), serde_json::Value::Object(cpu)) = (json.as_object_mut(), cpu_json(&cpu)) {
        all.extend(cpu);
    }
    let record_note = record_for_auto(args, &batch, &gpu, threads);
    if args.json {
        if let Some(n) = &record_note {
            eprintln!("ridesweep bench: {n}");
        }
        println!("{}", serde_json::to_string_pretty(&json)?);
        return Ok(());
    }
    print_gpu_text(&scn, &batch, per_road, &gpu);
    print_cpu_text(&gpu, &cpu, threads);
    println!("ratio GPU/CPU (wall): {:.2}", gpu.gpu_rate / gpu.cpu_rate);
    if let Some(n) = &record_note {
        println!("{n}");
    }
    print_flops_and_scan(&gpu, &scan);
    Ok(())
}

/// The `--scan` batch sizes (none for `none` or an empty list), each checked.
fn parse_scan(scan: &str) -> anyhow::Result<Vec<usize>> {
    Ok(match scan.trim() {
        "" | "none" => Vec::new(),
        list => list
            .split(',')
            .map(|v| match v.trim().parse::<usize>() {
                Ok(n) if n > 0 => {
                    super::common::check_instance_count("--scan", n)?;
                    Ok(n)
                }
                _ => Err(anyhow::anyhow!(
                    "--scan: `{v}` is not a positive instance count (give e.g. 256,1024 or none)"
                )),
            })
            .collect::<anyhow::Result<_>>()?,
    })
}

/// Runs the batch through both paths, then through the GPU again with timestamps, and
/// measures the adapter's f32 FMA peak.
fn measure_gpu(
    scn: &Scenario,
    batch: &[InstanceParams],
    options: &GpuOptions,
) -> anyhow::Result<GpuMeasured> {
    let both = run_both(scn, batch, options.clone())?;
    let work = (batch.len() as u64 * scn.steps) as f64;
    let gpu_rate = work / both.gpu_s;
    let cpu_rate = work / both.cpu_s;
    let timed = GpuBackend::new(
        GpuContext::new()?,
        GpuOptions {
            timestamps: true,
            ..options.clone()
        },
    );
    timed.run_batch(scn, &batch[..1], &|_| {})?;
    crate::sim::road_columns::clear_iri_cache();
    let t0 = Instant::now();
    timed.run_batch(scn, batch, &|_| {})?;
    let gpu_timed_s = t0.elapsed().as_secs_f64();
    let timing = timed.last_timing();
    // GPU-only time of the per-step work: integrate and ISO passes.
    let per_step_s = timing
        .integrate_gpu_s
        .zip(timing.iso_gpu_s)
        .map(|(a, b)| a + b);
    let gpu_busy_s = per_step_s.zip(timing.road_gpu_s).map(|(a, b)| a + b);
    let kernel_rate = per_step_s.map(|s| work / s);
    let (fp, fa) = both.backend.step_flops(scn);
    let active = batch.iter().filter(|p| p.control.active).count() as f64;
    let flops_per_step =
        (fp as f64 * (batch.len() as f64 - active) + fa as f64 * active) / batch.len() as f64;
    let achieved = kernel_rate.unwrap_or(gpu_rate) * flops_per_step;
    let adapter = both.backend.context().describe();
    let peak = measure_fma_peak(both.backend.context())?;
    Ok(GpuMeasured {
        both,
        gpu_rate,
        cpu_rate,
        gpu_timed_s,
        timing,
        kernel_rate,
        gpu_busy_s,
        flops_per_step,
        achieved,
        adapter,
        peak,
    })
}

/// The CPU path's stages: a second run of the same batch with its clocks on (integration
/// and ISO summed over the threads, so divided by them; roads: wall clock), its flops
/// counted from the model, and the CPU's f64 FMA peak.
fn measure_cpu(
    scn: &Scenario,
    batch: &[InstanceParams],
    gpu: &GpuMeasured,
    threads: usize,
) -> anyhow::Result<CpuMeasured> {
    let work = (batch.len() as u64 * scn.steps) as f64;
    let stages = std::sync::Arc::new(StageTimes::default());
    let clocked = CpuBackend {
        stages: Some(stages.clone()),
        ..CpuBackend::default()
    };
    crate::sim::road_columns::clear_iri_cache();
    let t0 = Instant::now();
    clocked.run_batch(scn, batch, &|_| {})?;
    let timed_s = t0.elapsed().as_secs_f64();
    let st = stages.seconds();
    let (road_s, integrate_s, iso_s) = (
        st.road_s,
        st.integrate_s / threads as f64,
        st.iso_s / threads as f64,
    );
    let integrate_flops = flops::batch_integrate_flops(scn, batch);
    let iso_flops = flops::iso_flops(&scn.model, &evaluator_design(scn, &batch[0])?);
    let integrate_achieved = work * integrate_flops / integrate_s;
    let achieved = gpu.cpu_rate * (integrate_flops + iso_flops);
    let peak = measure_cpu_peak();
    Ok(CpuMeasured {
        timed_s,
        road_s,
        integrate_s,
        iso_s,
        integrate_flops,
        iso_flops,
        integrate_achieved,
        achieved,
        peak,
    })
}

/// The scan: GPU only, pipelines already built by the `warm_up` instance; one JSON row per
/// size.
fn run_scan(
    scn: &Scenario,
    warm_up: &[InstanceParams],
    sizes: &[usize],
    per_road: usize,
    options: &GpuOptions,
) -> anyhow::Result<Vec<serde_json::Value>> {
    let mut scan = Vec::new();
    if !sizes.is_empty() {
        let gpu = GpuBackend::new(GpuContext::new()?, options.clone());
        gpu.run_batch(scn, warm_up, &|_| {})?;
        for &n in sizes {
            let b = sample_instances_on_roads(scn, n.max(1), per_road, 11)?;
            let t0 = Instant::now();
            gpu.run_batch(scn, &b, &|_| {})?;
            let wall = t0.elapsed().as_secs_f64();
            let t = gpu.last_timing();
            scan.push(serde_json::json!({
                "instances": b.len(),
                "gpu_s": wall,
                "instance_steps_per_s": (b.len() as u64 * scn.steps) as f64 / wall,
                "stages": stage_json(&t),
            }));
        }
    }
    Ok(scan)
}

/// The CPU path's part of the JSON output.
fn cpu_json(cpu: &CpuMeasured) -> serde_json::Value {
    serde_json::json!({
        "cpu_lanes": crate::sim::lanes::lane_width(),
        "cpu_timed_run_s": cpu.timed_s,
        "cpu_road_s": cpu.road_s,
        "cpu_integrate_s": cpu.integrate_s,
        "cpu_iso_s": cpu.iso_s,
        "cpu_integrate_flops_per_instance_step": cpu.integrate_flops,
        "cpu_iso_flops_per_instance_step": cpu.iso_flops,
        "cpu_integrate_achieved_flops": cpu.integrate_achieved,
        "cpu_achieved_flops": cpu.achieved,
        "cpu_measured_peak_flops": cpu.peak.flops,
        "cpu_peak_measurement": format!(
            "lanes::peak: {} threads × {} FMA chains × {} f64 lanes × {} iterations in {:.4} s \
             (the best of {} after an untimed one)",
            cpu.peak.threads,
            crate::sim::lanes::peak::PEAK_CHAINS,
            cpu.peak.lanes,
            crate::sim::lanes::peak::PEAK_ITERATIONS,
            cpu.peak.seconds,
            crate::sim::lanes::peak::PEAK_REPETITIONS
        ),
        "cpu_integrate_fraction_of_peak": cpu.integrate_achieved / cpu.peak.flops,
        "cpu_fraction_of_peak": cpu.achieved / cpu.peak.flops,
    })
}

/// The JSON output but for the CPU path's part.
fn bench_json(
    scn: &Scenario,
    batch: &[InstanceParams],
    per_road: usize,
    options: &GpuOptions,
    gpu: &GpuMeasured,
    threads: usize,
    scan: &[serde_json::Value],
) -> serde_json::Value {
    let (timing, peak) = (&gpu.timing, &gpu.peak);
    serde_json::json!({
        "adapter": gpu.adapter,
        "cpu": crate::sim::cpu_backend::cpu_model_name(),
        "cpu_threads": threads,
        "instances": batch.len(),
        "instances_per_road": per_road,
        "steps": scn.steps,
        "steps_per_dispatch": options.steps_per_dispatch,
        "gpu_s": gpu.both.gpu_s,
        "gpu_timed_run_s": gpu.gpu_timed_s,
        "cpu_s": gpu.both.cpu_s,
        "gpu_instance_steps_per_s": gpu.gpu_rate,
        "gpu_kernel_instance_steps_per_s": gpu.kernel_rate,
        "gpu_integrate_s": timing.integrate_gpu_s,
        "gpu_road_s": timing.road_gpu_s,
        "gpu_iso_s": timing.iso_gpu_s,
        "integrate_share_of_gpu_time": timing.integrate_gpu_s.zip(gpu.gpu_busy_s).map(|(a, b)| a / b),
        "roads_synthesised": timing.roads,
        "device_bytes_per_instance": timing.device_bytes_per_instance,
        "iso_state_values_per_invocation": gpu.both.backend.iso_invocation_states(scn),
        "cpu_instance_steps_per_s": gpu.cpu_rate,
        "ratio": gpu.gpu_rate / gpu.cpu_rate,
        "flops_per_instance_step": gpu.flops_per_step,
        "achieved_flops": gpu.achieved,
        "measured_peak_flops": peak.flops,
        "peak_fma_builtin_flops": peak.by_kernel.0,
        "peak_mul_add_flops": peak.by_kernel.1,
        "peak_measurement": format!(
            "fma_peak.wgsl `{}`: {} invocations × {} iterations × {} flops in {:.4} s ({})",
            peak.kernel,
            peak.invocations,
            crate::gpu::peak::PEAK_ITERATIONS,
            crate::gpu::peak::PEAK_FLOPS_PER_ITERATION,
            peak.seconds,
            if peak.timestamps { "timestamps" } else { "wall clock" }
        ),
        "fraction_of_measured_peak": gpu.achieved / peak.flops,
        "scan": scan,
    })
}

/// On a software adapter, records what `--backend auto` chooses by (`lanes::auto`) and
/// says where; `None` on a hardware adapter.
fn record_for_auto(
    args: &BenchArgs,
    batch: &[InstanceParams],
    gpu: &GpuMeasured,
    threads: usize,
) -> Option<String> {
    if gpu.both.backend.context().adapter_info.device_type != wgpu::DeviceType::Cpu {
        return None;
    }
    let record = crate::sim::lanes::auto::BenchRecord {
        cpu: crate::sim::cpu_backend::cpu_model_name(),
        adapter: gpu.adapter.clone(),
        lanes: crate::sim::lanes::lane_width(),
        threads,
        cpu_instance_steps_per_s: gpu.cpu_rate,
        gpu_instance_steps_per_s: gpu.gpu_rate,
        bench: format!(
            "bench {} --instances {}",
            args.config.display(),
            batch.len()
        ),
    };
    Some(match crate::sim::lanes::auto::write_record(&record) {
        Ok(p) => format!("recorded for `--backend auto` in {}", p.display()),
        Err(e) => format!("not recorded for `--backend auto`: {e}"),
    })
}

/// The text output's GPU lines: the adapter, the batch, the rates, the stages, the memory.
fn print_gpu_text(scn: &Scenario, batch: &[InstanceParams], per_road: usize, gpu: &GpuMeasured) {
    let timing = &gpu.timing;
    println!("adapter: {}", gpu.adapter);
    println!(
        "{} instances × {} steps, {per_road} instances per road ({} roads synthesised)",
        batch.len(),
        scn.steps,
        timing.roads
    );
    println!(
        "GPU: {:.3e} instance-steps/s ({:.2} s wall)",
        gpu.gpu_rate, gpu.both.gpu_s
    );
    let s = |v: Option<f64>| v.map_or("n/a".to_string(), |v| format!("{v:.3} s"));
    println!(
        "GPU stages (timestamps, a second run of the same batch: {:.2} s wall): \
         road {}, integrate {}, ISO {}",
        gpu.gpu_timed_s,
        s(timing.road_gpu_s),
        s(timing.integrate_gpu_s),
        s(timing.iso_gpu_s)
    );
    if let Some(k) = gpu.kernel_rate {
        println!("GPU per-step kernels only (integrate + ISO): {k:.3e} instance-steps/s");
    }
    println!(
        "device memory: {:.0} bytes per instance; ISO stage: at most {} f32 state values per \
         invocation",
        timing.device_bytes_per_instance,
        gpu.both.backend.iso_invocation_states(scn)
    );
}

/// The text output's CPU lines: the rate, the stages, the flops, the peak.
fn print_cpu_text(gpu: &GpuMeasured, cpu: &CpuMeasured, threads: usize) {
    println!(
        "CPU ({threads} threads): {:.3e} instance-steps/s ({:.2} s)",
        gpu.cpu_rate, gpu.both.cpu_s
    );
    println!(
        "CPU stages (clocked, a second run: {:.2} s wall, {} f64 lanes): road \
         {:.3} s, integrate {:.3} s, ISO {:.3} s",
        cpu.timed_s,
        crate::sim::lanes::lane_width(),
        cpu.road_s,
        cpu.integrate_s,
        cpu.iso_s
    );
    println!(
        "CPU flops per instance-step: integrate {:.0}, ISO {:.0}; \
         integration at {:.3e} flop/s, whole path {:.3e} flop/s",
        cpu.integrate_flops, cpu.iso_flops, cpu.integrate_achieved, cpu.achieved
    );
    println!(
        "measured CPU f64 FMA peak: {:.3e} flop/s ({} threads); integration at {:.1} % of it, \
         whole path at {:.1} %",
        cpu.peak.flops,
        cpu.peak.threads,
        100.0 * cpu.integrate_achieved / cpu.peak.flops,
        100.0 * cpu.achieved / cpu.peak.flops
    );
}

/// The text output's last lines: the GPU's flops against its peak, and the scan.
fn print_flops_and_scan(gpu: &GpuMeasured, scan: &[serde_json::Value]) {
    let peak = &gpu.peak;
    println!(
        "flops per instance-step: {:.0}; achieved {:.3e} flop/s",
        gpu.flops_per_step, gpu.achieved
    );
    println!(
        "measured f32 peak: {:.3e} flop/s (fma(): {:.3e}, a·m + c: {:.3e}); per-step kernels \
         at {:.1} % of it",
        peak.flops,
        peak.by_kernel.0,
        peak.by_kernel.1,
        100.0 * gpu.achieved / peak.flops
    );
    for row in scan {
        println!(
            "scan: {} instances: {:.3e} instance-steps/s ({:.2} s)",
            row["instances"],
            row["instance_steps_per_s"].as_f64().unwrap_or(f64::NAN),
            row["gpu_s"].as_f64().unwrap_or(f64::NAN)
        );
    }
}
