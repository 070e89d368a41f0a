mod gpu_support;
use gpu_support::*;
use ridesweep::gpu::{accumulators::cpu_outcome, GpuBackend, GpuOptions};
use ridesweep::sim::{metric_names, Backend};

#[test]
fn smoke() {
    let Some(ctx) = context() else { return };
    let scn = scenario(paper_config(1.0));
    let batch = sample_instances(&scn, 8, 1);
    let be = GpuBackend::new(ctx, GpuOptions::default());
    let t = std::time::Instant::now();
    let out = be.run_batch(&scn, &batch, &|_| {}).unwrap();
    eprintln!("gpu {:?} {:?}", t.elapsed(), be.last_timing());
    let names = metric_names();
    for (i, (o, p)) in out.iter().zip(&batch).enumerate() {
        let c = cpu_outcome(&scn, p, i as u64).unwrap();
        let (g, c) = (o.metrics.as_ref().unwrap(), c.metrics.as_ref().unwrap());
        for (k, n) in names.iter().enumerate() {
            if g[k].is_nan() {
                continue;
            }
            let r = (g[k] - c[k]).abs() / c[k].abs().max(1e-12);
            if r > 1e-4 || i == 0 {
                eprintln!("{i} {n}: gpu {} cpu {} rel {r:.2e}", g[k], c[k]);
            }
        }
    }
}
