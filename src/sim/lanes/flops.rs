//! Floating-point operations per instance-step of the lane path, counted from the same data
//! the code walks (`ModelDescription`, the evaluator design), operation by operation of
//! `rhs.rs`, `integrate.rs` and `iso.rs` (add, sub, mul, div each 1, a fused multiply-add 2
//! as in the peak microkernel; negation, compare, select, max not counted; the body angles'
//! sines and cosines as the kernel of `model::small_angle` the lanes evaluate). The bench
//! divides them by the stage times for the achieved flop/s it sets against the measured FMA
//! peak.

use super::straight::has_topology;
use crate::iso2631::evaluator::EvaluatorDesign;
use crate::iso2631::octaves::{level_bands, NUM_DECIMATORS, NUM_LEVELS, WF_LEVEL};
use crate::model::description::{ModelDescription, Point, N_DOF, N_STATE};
use crate::sim::metrics::CHANNELS;
use crate::sim::{InstanceParams, Scenario};

/// `Svf::tick`: 1 + 4 + 2 + 2 + 2 + 5.
const TICK: f64 = 16.0;

fn motion(pt: Point) -> f64 {
    match pt {
        Point::Body { .. } => 4.0 + 6.0,
        _ => 0.0,
    }
}

/// `straight`: the straight-line walk (`lanes::straight`), which forms a body point's
/// p·cos θ and r·cos α once for its motion and its forces (3 adds + 2 multiplies), where the
/// generic walk forms them again for each force (3 adds + 4 multiplies).
fn apply(pt: Point, straight: bool) -> f64 {
    match pt {
        Point::Dof(_) => 1.0,
        Point::Body { .. } if straight => 5.0,
        Point::Body { .. } => 7.0,
        Point::Road { .. } => 0.0,
    }
}

/// sin and cos of one body angle by `model::small_angle::sin_cos_kernel`: x² as a
/// double-double 3, the sine 29 (x³ 5, Q 10, its low part 2, the product 7, Fast2Sum and
/// the last add 5), the cosine 22 (z/2 and 1 − z/2 4, C 12, the tail 5, the last add 1),
/// and the midpoint test 8 (each last rounding's error 2, each probe a fused multiply-add
/// 2; the tier selects and compares not counted, nor the library calls of the few lanes
/// near a midpoint).
pub const SIN_COS_FLOPS: f64 = 3.0 + 29.0 + 22.0 + 8.0;

/// One acceleration gen / inertia by `model::quotient` (a multiply and two fused
/// multiply-adds), as executed.
pub const QUOTIENT_FLOPS: f64 = 5.0;

/// One right-hand side evaluation, passive or with the controller.
pub fn rhs_flops(desc: &ModelDescription, active: bool) -> f64 {
    let st = has_topology(desc);
    let apply = |pt| apply(pt, st);
    let links: f64 = desc
        .links
        .iter()
        .map(|l| motion(l.lower) + motion(l.upper) + 5.0 + apply(l.upper) + apply(l.lower))
        .sum();
    // sliding surfaces 12, body forces 6, distribution 20, totals 20, dû/dt 6.
    let control = if active { 64.0 } else { 0.0 };
    let actuators: f64 = desc.actuators.iter().map(|a| apply(a.body) + 1.0).sum();
    // Pitch and roll; the accelerations.
    links + control + actuators + QUOTIENT_FLOPS * N_DOF as f64 + 2.0 * SIN_COS_FLOPS
}

/// The road lookups of one evaluation: four corners of `RoadGrid::scaled_height_and_slope`
/// (index 3, Catmull–Rom value 17 and slope 14, /dx, window products 3) and ·V.
pub const ROAD_FLOPS: f64 = 4.0 * (3.0 + 17.0 + 14.0 + 1.0 + 3.0 + 1.0 + 1.0);

/// Road lookups per RK4 step: the midpoint's serves k2 and k3, and the end of step n
/// serves the sample of step n + 1 where `n·h + h` and `(n + 1)·h` are the same f64
/// (`integrate.rs` reuses it then), counted over the run's `steps` steps of `h` s.
pub fn road_lookups_per_step(h: f64, steps: u64) -> f64 {
    if steps == 0 {
        return 3.0;
    }
    let reused = (1..steps)
        .filter(|&n| ((n - 1) as f64 * h + h).to_bits() == (n as f64 * h).to_bits())
        .count();
    3.0 - reused as f64 / steps as f64
}

/// One RK4 step: four evaluations, `lookups` road lookups ([`road_lookups_per_step`]), the
/// stage combinations (3 × 2 per entry) and the update (7 per entry).
pub fn integrate_flops(desc: &ModelDescription, active: bool, lookups: f64) -> f64 {
    4.0 * rhs_flops(desc, active) + lookups * ROAD_FLOPS + (6.0 + 7.0) * N_STATE as f64
}

/// Mean [`integrate_flops`] per instance-step over `batch` (passive and controlled
/// instances each at their own count), with the lookups of `scn`'s step and duration: what
/// the bench and `examples/lanes_timing` divide by the integration's time.
pub fn batch_integrate_flops(scn: &Scenario, batch: &[InstanceParams]) -> f64 {
    let lookups = road_lookups_per_step(scn.dt, scn.steps);
    batch
        .iter()
        .map(|p| integrate_flops(&scn.model, p.control.active, lookups))
        .sum::<f64>()
        / batch.len() as f64
}

/// The ISO stage per input sample: every channel's evaluator (its input combination, the
/// anti-alias, and the weighting and pyramid at their rates) and the corner accumulators.
pub fn iso_flops(desc: &ModelDescription, design: &EvaluatorDesign) -> f64 {
    let dw = design.weighting_decimation() as f64;
    let db = design.band_decimation() as f64;
    let mut per_channel = 2.0 + 3.0 * TICK + (4.0 * TICK + 8.0) / dw;
    for k in 0..NUM_LEVELS {
        let rate = 1.0 / (db * (1u64 << k) as f64);
        let bands = level_bands(k).len() as f64 * (3.0 * TICK + 2.0);
        let wf = if k == WF_LEVEL { 4.0 * TICK + 2.0 } else { 0.0 };
        let dec = if k < NUM_DECIMATORS { 3.0 * TICK } else { 0.0 };
        per_channel += rate * (bands + wf + dec);
    }
    let inputs: f64 = CHANNELS
        .iter()
        .map(|c| 2.0 * c.terms(desc).len() as f64)
        .sum();
    CHANNELS.len() as f64 * per_channel + inputs + 12.0 * 3.0
}
