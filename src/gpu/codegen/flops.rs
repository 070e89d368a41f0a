//! Flop counts of the generated code for the bench's FMA-peak fraction: what the generated
//! text counts itself ([`super::emit::count_flops`]) and the hand counts of the shared WGSL
//! the generator does not write.

use super::emit::count_flops;
use crate::model::{N_DOF, N_STATE};
use crate::sim::metrics::CHANNELS;

/// Floating-point operations of `control_forces` in `shaders/shared/controller.wgsl`,
/// counted by hand (σ 12, u 9, distribution 28, clamp 8, totals 17, dû 6); only active
/// instances execute it.
pub const CONTROLLER_FLOPS: usize = 80;

/// Floating-point operations of one `corner_inputs` call (road lookup of four corners:
/// two Catmull–Rom height and slope evaluations of about 14 and 12 operations each, per
/// corner, the position in metres and the √C scaling (4), and the velocity scaling),
/// counted by hand; the ramp-in branch (first ramp length of road only) is not counted.
/// RK4 calls it twice per step.
pub const ROAD_LOOKUP_FLOPS: usize = 4 * (14 + 12 + 2 + 4) + 4;

/// Flops of one `model_rhs` evaluation in the generated `rhs` (without the controller; sin
/// and cos count one each).
pub(super) fn rhs_flops(rhs: &str) -> usize {
    let rhs_body =
        &rhs[rhs.find("fn model_rhs").unwrap_or(0)..rhs.find("// a + s·b").unwrap_or(rhs.len())];
    // sin and cos: one flop each.
    count_flops(rhs_body) + 4
}

/// Flops of one passive RK4 step of an instance: 4 right-hand sides (`rhs_flops` each), the
/// state updates of the generated `helpers`, two road lookups, the finiteness test, the
/// corner accumulation, and `iso_flops` per sample of every channel.
pub(super) fn step_flops_passive(rhs_flops: usize, helpers: &str, iso_flops: usize) -> usize {
    let axpy = count_flops(&helpers[..helpers.find("fn state_rk4").unwrap_or(0)]);
    let rk4 = count_flops(
        &helpers[helpers.find("fn state_rk4").unwrap_or(0)
            ..helpers.find("fn state_finite").unwrap_or(helpers.len())],
    );
    let finite = 2 * N_STATE - N_DOF - 1;
    // accumulate: 12 corner quantities × 2 (square-add) + 12 max/abs pairs.
    let acc = 2 * 12 + 2 * 12;
    4 * rhs_flops
        + 3 * axpy
        + rk4
        + 2 * ROAD_LOOKUP_FLOPS
        + finite
        + acc
        + CHANNELS.len() * iso_flops
}
