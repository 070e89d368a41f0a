//! [`generate`]: every generated piece for one model and one ISO evaluator design, with
//! the flop counts the bench reports.

use super::accumulate::generate_accumulate;
use super::flops::{rhs_flops, step_flops_passive, CONTROLLER_FLOPS};
use super::iso_eval::generate_iso;
use super::rhs::generate_rhs;
use crate::iso2631::evaluator::EvaluatorDesign;
use crate::model::ModelDescription;
use crate::sim::metrics::CHANNELS;

/// The generated pieces spliced into the stage templates.
#[derive(Clone, Debug)]
pub struct GeneratedWgsl {
    /// Model constants, `RhsOut`, `model_rhs`, `state_axpy`, `state_rk4`, `state_finite`.
    pub rhs: String,
    /// `Partial`, `accumulate`, `add_partial` (the corner accumulators of the integrate stage).
    pub accumulate: String,
    /// `IsoChannel` and the pyramid layout (`iso_eval.wgsl`).
    pub iso_types: String,
    /// `iso_run`: the front of the ISO 2631 evaluator of a channel (steps 1–3 and octave 0 of
    /// the band pyramid).
    pub iso: String,
    /// `iso_levels`: levels 1 … 6 of the band pyramid, one after the other.
    pub iso_levels: String,
    /// Most state values live at once in one ISO invocation (its largest phase: the front or
    /// one level).
    pub iso_max_invocation_states: usize,
    /// `N_CHANNELS`, the number of acceleration channels (`sim::metrics::CHANNELS`), shared by
    /// the integrate and ISO stages.
    pub channels: String,
    /// Flop count of one `model_rhs` evaluation without the controller (sin/cos count 1).
    pub rhs_flops: usize,
    /// Flops of the ISO evaluator per input sample of one channel (averaged over the
    /// decimated paths).
    pub iso_flops_per_channel_sample: usize,
    /// Flop count of one RK4 step of an instance (4 RHS, state updates, road lookups,
    /// accumulation), without the controller.
    pub step_flops_passive: usize,
    /// The same with the sliding-mode controller (4 controller evaluations more).
    pub step_flops_active: usize,
}

/// Generates the WGSL pieces for the model `desc` and the ISO evaluator `design`.
pub fn generate(desc: &ModelDescription, design: &EvaluatorDesign) -> GeneratedWgsl {
    let (rhs, helpers) = generate_rhs(desc);
    let accumulate = generate_accumulate(desc);
    let iso = generate_iso(design);
    let iso_flops = iso.flops_per_sample;
    let rhs_flops = rhs_flops(&rhs);
    let step_flops_passive = step_flops_passive(rhs_flops, &helpers, iso_flops);
    GeneratedWgsl {
        rhs,
        accumulate,
        iso_types: iso.types,
        iso: iso.front,
        iso_levels: iso.levels,
        iso_max_invocation_states: iso.max_invocation_states,
        channels: format!(
            "// Acceleration channels (sim::metrics::CHANNELS).\nconst N_CHANNELS: u32 = {}u;\n",
            CHANNELS.len()
        ),
        rhs_flops,
        iso_flops_per_channel_sample: iso_flops,
        step_flops_passive,
        step_flops_active: step_flops_passive + 4 * CONTROLLER_FLOPS,
    }
}
