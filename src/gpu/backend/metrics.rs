//! What the device's accumulators become: one instance's outcome (its metric row, or its
//! divergence), finished on the host with the code the CPU path uses (`iso2631` finishing,
//! `sim::evaluate::finish_metrics_with_iri`), after its counters have passed
//! `counters`; and a synthetic road's IRI from the grid the device synthesised.

use super::buffer_plan::ISO_CHANNEL_WORDS;
use super::counters::{check_channel, check_instance, Counted};
use crate::error::{Error, Result};
use crate::gpu::layout::{GpuInstance, GpuState};
use crate::iso2631::evaluator::STATE_LEN;
use crate::iso2631::{ChannelAccumulators, ChannelMetrics, EvaluatorDesign};
use crate::model::plausibility;
use crate::road::grid::grid_len;
use crate::sim::evaluate::{evaluator_design, finish_metrics_with_iri};
use crate::sim::metrics::{CornerAccumulators, CHANNELS};
use crate::sim::regime::RegimeAccumulators;
use crate::sim::road_columns::driven_samples;
use crate::sim::{Divergence, InstanceOutcome, InstanceParams, Scenario};

/// The IRI (m/km, left and right track) of instance `p` from the device's road grid `grid`
/// (rows of `stride` f32, row 2·road + track, C = 1, unramped): the twin of
/// `sim::road_columns::road_iri_uncached` on the heights the instance drove, scaled by √C.
pub(super) fn iri_from_device_grid(
    scn: &Scenario,
    p: &InstanceParams,
    inst: &GpuInstance,
    grid: &[f32],
    stride: u64,
) -> [f64; 2] {
    let dx = scn.road.dx;
    let own_len = grid_len(scn.road_length(p.speed), dx);
    let n = driven_samples(scn, p.speed, dx, own_len);
    let row = |t: u64| {
        let start = ((2 * inst.road_row as u64 + t) * stride) as usize;
        grid[start..start + n.min(stride as usize)]
            .iter()
            .map(|&h| h as f64)
            .collect::<Vec<f64>>()
    };
    let scale = p.c.max(0.0).sqrt();
    [0, 1].map(|t| crate::road::iri::iri_m_per_km(&row(t), dx) * scale)
}

/// Checks one instance's counters and finishes its metrics: `st` its state, `iso` its ISO
/// records (every channel's), `iri` its road's, `index` its place in the batch.
pub(super) fn outcome(
    scn: &Scenario,
    p: &InstanceParams,
    (st, iso): (&GpuState, &[u32]),
    iri: [f64; 2],
    index: u64,
) -> Result<InstanceOutcome> {
    let (steps, samples) = (st.steps_done as u64, st.samples_done as u64);
    if let Counted::Diverged(step) = check_instance(scn, st, index)? {
        return Ok(InstanceOutcome {
            params: *p,
            steps_taken: steps,
            metrics: Err(Divergence {
                step,
                time_s: step as f64 * scn.dt,
                message: divergence_message(scn, st),
            }),
        });
    }
    let design = evaluator_design(scn, p)?;
    let mut channels: Vec<ChannelMetrics> = Vec::with_capacity(CHANNELS.len());
    for (ch, rec) in iso.chunks_exact(ISO_CHANNEL_WORDS).enumerate() {
        check_channel(rec, samples, &design, (index, ch))?;
        channels.push(channel_metrics(rec, samples, &design));
    }
    let values =
        finish_metrics_with_iri(scn, &channels, &corners(scn, p, st, samples, &design), iri);
    if values.iter().any(|v| !v.is_finite()) {
        return Err(Error::Gpu(format!(
            "instance {index}: non-finite accumulator read back"
        )));
    }
    Ok(InstanceOutcome {
        params: *p,
        steps_taken: steps,
        metrics: Ok(values),
    })
}

/// One channel's metrics from its ISO record `rec` (f32 state bits, then the counters).
fn channel_metrics(rec: &[u32], samples: u64, design: &EvaluatorDesign) -> ChannelMetrics {
    let state: Vec<f32> = rec[..STATE_LEN]
        .iter()
        .map(|&b| f32::from_bits(b))
        .collect();
    ChannelMetrics::from_accumulators(
        &ChannelAccumulators::from_state(&state, samples, design),
        design,
    )
}

/// The corner accumulators (suspension travel, tyre and actuator force) of state `st`,
/// counted over the samples from the metrics start on.
fn corners(
    scn: &Scenario,
    p: &InstanceParams,
    st: &GpuState,
    samples: u64,
    design: &EvaluatorDesign,
) -> CornerAccumulators {
    let mut corners = CornerAccumulators::new(regime(scn, p, st));
    for q in 0..3 {
        for c in 0..4 {
            corners.sum_sq[q][c] = st.corner_sum_sq[4 * q + c] as f64;
            corners.peak[q][c] = st.corner_peak[4 * q + c] as f64;
        }
    }
    corners.count = samples.saturating_sub(design.start_index());
    corners
}

/// The regime accumulators of state `st`, judged against instance `p`'s static loads (in
/// f64, as the CPU path) and the model's stops.
fn regime(scn: &Scenario, p: &InstanceParams, st: &GpuState) -> RegimeAccumulators {
    let mut r = RegimeAccumulators::new(scn.tyre_static_loads(&p.passive), scn.model.contact.stops);
    let count = |k: usize| std::array::from_fn(|c| st.regime_count[4 * k + c] as f64);
    r.airborne = count(0);
    r.liftoffs = count(1);
    r.run = count(2);
    r.longest = count(3);
    r.on_stop = st.regime_stop.map(|n| n as f64);
    r.min_tyre = st.tyre_min.map(|v| v as f64);
    r.travel_min = st.travel_min.map(|v| v as f64);
    r.travel_max = st.travel_max.map(|v| v as f64);
    r
}

/// Why a diverged instance stopped, from its state at that step (the kernel's coordinates:
/// occupant entries relative to what each rests on, as `model::plausibility` bounds them).
fn divergence_message(scn: &Scenario, st: &GpuState) -> String {
    let rel: Vec<f64> = st.x[..crate::model::N_DOF]
        .iter()
        .map(|&v| v as f64)
        .collect();
    if !st.x.iter().all(|v| v.is_finite()) {
        return "non-finite state or derivative (GPU, f32)".into();
    }
    let travel = plausibility::travels(&scn.model, &rel);
    match plausibility::violation_relative(&scn.model, &rel, &travel) {
        Some(m) => format!("{m} (GPU, f32)"),
        None => "non-finite derivative (GPU, f32)".into(),
    }
}
