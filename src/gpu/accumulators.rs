//! Per-instance accumulators (what a kernel returns instead of histories) and the host
//! finishing step that turns them into metric values in [`metric_names`] order. The CPU
//! reference fills the same accumulators from its f64 samples ([`accumulate_cpu`]), so both
//! paths share the finishing code.
//!
//! Implemented so far: the unweighted rms of every acceleration channel and the per-corner
//! rms and peak of suspension travel, tyre force and actuator force. The ISO 2631 columns
//! (weighted rms, VDV, MTVV, MSDV, bands, assessments) are NaN until the streaming ISO
//! evaluator is mirrored in the kernel.

use crate::error::{Error, Result};
use crate::sim::metrics::{
    metric_names, CornerAccumulators, BAND_LABELS, CHANNELS, CHANNEL_SCALARS, CORNER_QUANTITIES,
    SEAT_ASSESSMENTS,
};
use crate::sim::{
    integrate_instance, road_grid, Divergence, InstanceOutcome, InstanceParams, Scenario,
};

/// What one instance accumulates over its metrics window.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct InstanceAccumulators {
    /// Σ a² per channel of [`CHANNELS`], (m/s²)² (rad/s² for pitch and roll).
    pub channel_sum_sq: [f64; CHANNELS.len()],
    /// Per-corner sums of squares and peaks; `count` is the number of window samples.
    pub corners: CornerAccumulators,
}

/// Index of the first sample of the metrics window for speed V: the first n with
/// n·dt ≥ start (the tolerance keeps start = k·dt from rounding up to k + 1; the same rule
/// as the ISO evaluator's `start_index`).
pub fn metrics_start_index(scn: &Scenario, speed: f64) -> u64 {
    (scn.metrics_start(speed) / scn.dt - 1e-6).ceil().max(0.0) as u64
}

/// Number of samples in the metrics window (samples n = start..=steps).
pub fn window_samples(scn: &Scenario, speed: f64) -> u64 {
    (scn.steps + 1).saturating_sub(metrics_start_index(scn, speed))
}

/// Column of `{channel}.{scalar}` in [`metric_names`].
fn channel_column(channel: usize, scalar: usize) -> usize {
    channel * (CHANNEL_SCALARS.len() + BAND_LABELS.len()) + scalar
}

/// Column of `{quantity}_{corner}.rms` (`.peak` is the next one).
fn corner_column(quantity: usize, corner: usize) -> usize {
    CHANNELS.len() * (CHANNEL_SCALARS.len() + BAND_LABELS.len())
        + SEAT_ASSESSMENTS.len()
        + 2 * (4 * quantity + corner)
}

/// Metric values in [`metric_names`] order; NaN for columns not computed yet.
pub fn finish_metrics(acc: &InstanceAccumulators) -> Vec<f64> {
    let names = metric_names();
    let mut out = vec![f64::NAN; names.len()];
    let count = acc.corners.count as f64;
    let rms = |s: f64| if count > 0.0 { (s / count).sqrt() } else { 0.0 };
    for (k, &s) in acc.channel_sum_sq.iter().enumerate() {
        let col = channel_column(k, 0);
        debug_assert_eq!(names[col], format!("{}.rms", CHANNELS[k].0));
        out[col] = rms(s);
    }
    for q in 0..CORNER_QUANTITIES.len() {
        for c in 0..4 {
            let col = corner_column(q, c);
            debug_assert_eq!(
                names[col],
                format!("{}_{}.rms", CORNER_QUANTITIES[q], c + 1)
            );
            out[col] = acc.corners.rms(q, c);
            out[col + 1] = acc.corners.peak[q][c];
        }
    }
    out
}

/// Runs one instance on the f64 CPU path and accumulates it the way the kernel does.
/// A diverged instance is `Ok` with its [`Divergence`]; other failures are `Err`.
pub fn accumulate_cpu(
    scn: &Scenario,
    p: &InstanceParams,
    instance: u64,
) -> Result<std::result::Result<InstanceAccumulators, Divergence>> {
    let grid = road_grid(scn, p);
    let start = metrics_start_index(scn, p.speed);
    let mut acc = InstanceAccumulators::default();
    let run = integrate_instance(scn, p, &grid, instance, |s| {
        if s.step >= start {
            for (k, (_, dof)) in CHANNELS.iter().enumerate() {
                let a = s.accel(*dof);
                acc.channel_sum_sq[k] += a * a;
            }
            acc.corners
                .push([&s.extras.travel, &s.extras.tyre_force, &s.extras.actuator]);
        }
    });
    match run {
        Ok(_) => Ok(Ok(acc)),
        Err(Error::Diverged {
            step,
            time_s,
            message,
            ..
        }) => Ok(Err(Divergence {
            step,
            time_s,
            message,
        })),
        Err(e) => Err(e),
    }
}

/// The CPU reference outcome of one instance (f64), finished like the GPU's.
pub fn cpu_outcome(scn: &Scenario, p: &InstanceParams, instance: u64) -> Result<InstanceOutcome> {
    Ok(match accumulate_cpu(scn, p, instance)? {
        Ok(acc) => InstanceOutcome {
            params: *p,
            steps_taken: scn.steps,
            metrics: Ok(finish_metrics(&acc)),
        },
        Err(d) => InstanceOutcome {
            params: *p,
            steps_taken: d.step,
            metrics: Err(d),
        },
    })
}
