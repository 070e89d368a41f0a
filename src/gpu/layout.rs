//! `#[repr(C)]` Pod structs shared with WGSL. Each names its twin in
//! `shaders/shared/types.wgsl`; `tests/gpu/layout.rs` checks sizes and field offsets against
//! what naga's layouter computes for the WGSL structs. Only 4-byte scalars and arrays of
//! them, so Rust's C layout and WGSL's storage layout coincide.

use bytemuck::{Pod, Zeroable};

use crate::model::N_STATE;
use crate::sim::metrics::CHANNELS;

/// Number of acceleration channels accumulated per instance.
pub const N_CHANNELS: usize = CHANNELS.len();

/// "No divergence" marker of [`GpuState::diverged_at`].
pub const NO_DIVERGENCE: u32 = u32::MAX;

/// Per-batch constants. WGSL twin: `Globals` (uniform).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuGlobals {
    /// Instances in the batch.
    pub n_instances: u32,
    /// RK4 steps of the run (samples: steps + 1).
    pub steps: u32,
    /// Steps per dispatch.
    pub chunk_steps: u32,
    /// Test knob: stop after this many steps in total (`u32::MAX`: off).
    pub debug_step_cap: u32,
    /// Step, s.
    pub dt: f32,
    /// Half step, s.
    pub half_dt: f32,
    /// dt/6, s.
    pub dt_over_6: f32,
    /// f32 per road-grid row (one row per instance and track).
    pub grid_stride: u32,
    /// Wheelbase in grid samples: integer part.
    pub wheelbase_int: u32,
    /// Wheelbase in grid samples: fraction, 2^-32 samples.
    pub wheelbase_frac: u32,
    /// Harmonics of the random road part.
    pub n_harmonics: u32,
    /// 1: the right track uses the left track's phases.
    pub identical_tracks: u32,
    /// 1: the harmonic undulation has the fixed phase `h1_phase0`.
    pub h1_fixed: u32,
    /// Fixed undulation phase, 2^-32 turn.
    pub h1_phase0: u32,
    /// q·A_d for C = 1 m³, m.
    pub h1_amp_unit: f32,
    /// Road grid spacing, m.
    pub dx: f32,
    /// Undulation phase increment per grid sample, 2^-32 turn.
    pub h1_inc: u32,
    /// Test knob: the ISO stage stops at this sample index (`u32::MAX`: off).
    pub debug_iso_cap: u32,
    /// Distinct roads of the batch (rows of the road grid: two per road).
    pub n_roads: u32,
    /// Test knob: the band pyramid's levels stop at this input sample index (`u32::MAX`:
    /// off); it also keeps the struct a multiple of 16 bytes (uniform layout).
    pub debug_level_cap: u32,
}

/// One distinct road of a batch, synthesised once at unit roughness. WGSL twin: `Road`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuRoad {
    /// Road seed.
    pub seed: u32,
    /// Samples per track: the longest any instance on this road needs.
    pub grid_len: u32,
}

/// One harmonic of the random road part. WGSL twin: `Harmonic`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuHarmonic {
    /// Phase increment per grid sample, 2^-32 turn.
    pub inc: u32,
    /// (1 − q)·amplitude for C = 1 m³, m.
    pub amp: f32,
}

/// Everything a sweep varies, per instance. WGSL twin: `Instance`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuInstance {
    /// Road seed.
    pub seed: u32,
    /// 1: sliding-mode controller on.
    pub ctrl_on: u32,
    /// Samples per track of the instance's road row (its road's `grid_len`).
    pub grid_len: u32,
    /// First sample index of the metrics window.
    pub start_index: u32,
    /// Road advance per half step, samples: integer part.
    pub pos_int: u32,
    /// Road advance per half step: fraction, 2^-32 samples.
    pub pos_frac: u32,
    /// sqrt(C), m^1.5: the unit road's heights are scaled by it at lookup.
    pub sqrt_c: f32,
    /// Ramp-in length, m.
    pub ramp_len: f32,
    /// V/dx, samples/s.
    pub speed_over_dx: f32,
    /// Index of the instance's road in the batch's `roads` (grid rows 2r, 2r + 1).
    pub road_row: u32,
    /// Γ1..Γ3, 1/s.
    pub gamma: [f32; 3],
    /// α1..α3, 1/s.
    pub alpha: [f32; 3],
    /// Position references (m, rad, rad).
    pub x_ref: [f32; 3],
    /// Velocity references (m/s, rad/s, rad/s).
    pub v_ref: [f32; 3],
    /// 1/τ, 1/s.
    pub inv_tau: f32,
    /// Per-corner force limit, N (3e38 for none).
    pub force_limit: f32,
    /// Factor on the suspensions' stiffness (`k_susp_scale`, -; 1: the file's).
    pub k_susp_scale: f32,
    /// Factor on the suspensions' damping (`b_susp_scale`, -).
    pub b_susp_scale: f32,
    /// Factor on the seat's stiffness (`k_seat_scale`, -).
    pub k_seat_scale: f32,
    /// Factor on the seat's damping (`b_seat_scale`, -).
    pub b_seat_scale: f32,
    /// Static wheel load of each corner's tyre on this instance's (scaled) car, N: the
    /// unilateral tyre's preload (`model::contact`; 0 where the tyres are linear).
    pub tyre_preload: [f32; 4],
}

/// Per-instance integration state and accumulators, persisted between dispatches.
/// WGSL twin: `State`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct GpuState {
    /// [q (19), v (19), û (3)].
    pub x: [f32; N_STATE],
    /// RK4 steps taken.
    pub steps_done: u32,
    /// Samples accumulated (inside or outside the metrics window).
    pub samples_done: u32,
    /// Step of the first non-finite sample ([`NO_DIVERGENCE`]: none).
    pub diverged_at: u32,
    /// Index of the first sample of the last dispatch.
    pub chunk_first: u32,
    /// Samples the last dispatch produced (handed to the ISO stage).
    pub chunk_count: u32,
    /// Σ v² of travel, tyre force, actuator force, index quantity·4 + corner.
    pub corner_sum_sq: [f32; 12],
    /// max |v|, same order.
    pub corner_peak: [f32; 12],
    /// Per corner (quantity·4 + corner): samples airborne, lift-offs, the current airborne
    /// run and the longest (`sim::regime::RegimeAccumulators`).
    pub regime_count: [u32; 16],
    /// Samples beyond a bump-stop clearance, per corner.
    pub regime_stop: [u32; 4],
    /// Smallest dynamic tyre force, N (compression +), per corner.
    pub tyre_min: [f32; 4],
    /// Smallest suspension travel, m, per corner.
    pub travel_min: [f32; 4],
    /// Largest suspension travel, m, per corner.
    pub travel_max: [f32; 4],
}

impl GpuState {
    /// The state at rest, before the first step.
    pub fn initial() -> Self {
        GpuState {
            diverged_at: NO_DIVERGENCE,
            tyre_min: [f32::INFINITY; 4],
            travel_min: [f32::INFINITY; 4],
            travel_max: [f32::NEG_INFINITY; 4],
            ..Zeroable::zeroed()
        }
    }
}
