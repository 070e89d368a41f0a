// Structs shared by the stages. Each has a `#[repr(C)]` Pod twin in `src/gpu/layout.rs`
// (names in the comments); `tests/gpu/layout.rs` checks sizes and offsets with naga.
// Only 4-byte scalars and arrays of them: no vec3 padding rules to get wrong.

// Twin: `GpuGlobals`. One per batch; the same for every dispatch of the batch.
struct Globals {
    n_instances: u32,
    steps: u32,           // RK4 steps of the run (samples: steps + 1)
    chunk_steps: u32,     // steps per dispatch (bounded: llvmpipe cuts loops at 65 535)
    debug_step_cap: u32,  // test knob: stop after this many steps in total (0xffffffff: off)
    dt: f32,              // s
    half_dt: f32,         // s
    dt_over_6: f32,       // s
    grid_stride: u32,     // f32 per road-grid row (one row per instance and track)
    wheelbase_int: u32,   // wheelbase / dx, integer part (samples)
    wheelbase_frac: u32,  // wheelbase / dx, fraction (2^-32 samples)
    n_harmonics: u32,
    identical_tracks: u32,// 1: the right track reuses the left track's phases
    h1_fixed: u32,        // 1: the harmonic undulation has the fixed phase h1_phase0
    h1_phase0: u32,       // 2^-32 turn
    h1_amp_unit: f32,     // q·A_d for C = 1 m³, m
    dx: f32,              // road grid spacing, m
    h1_inc: u32,          // phase increment of the undulation per sample, 2^-32 turn
    debug_iso_cap: u32,   // test knob: the ISO stage stops at this sample index (0xffffffff: off)
    n_roads: u32,         // distinct roads of the batch (two grid rows each)
    debug_level_cap: u32, // test knob: the band pyramid's levels stop at this sample index (0xffffffff: off)
}

// Twin: `GpuRoad`. One per distinct road of a batch, synthesised once at C = 1 m³.
struct Road {
    seed: u32,
    grid_len: u32,        // samples per track: the longest any instance on it needs
}

// Twin: `GpuHarmonic`. One per harmonic of the random road part.
struct Harmonic {
    inc: u32,             // phase increment per grid sample, 2^-32 turn
    amp: f32,             // (1 − q)·amplitude for C = 1 m³, m
}

// Twin: `GpuInstance`. One per instance: everything a sweep varies.
struct Instance {
    seed: u32,
    ctrl_on: u32,         // 1: sliding-mode controller on
    grid_len: u32,        // samples per track of its road row
    start_index: u32,     // first sample of the metrics window
    pos_int: u32,         // road advance per half step, samples: integer part
    pos_frac: u32,        // and fraction, 2^-32 samples
    sqrt_c: f32,          // sqrt(C), m^1.5: scales the unit road at lookup
    ramp_len: f32,        // ramp-in length, m
    speed_over_dx: f32,   // V/dx, samples/s
    road_row: u32,        // its road in `roads` (grid rows 2·road_row, 2·road_row + 1)
    gamma: array<f32, 3>, // 1/s
    alpha: array<f32, 3>, // 1/s
    x_ref: array<f32, 3>, // m, rad, rad
    v_ref: array<f32, 3>, // m/s, rad/s, rad/s
    inv_tau: f32,         // 1/s
    force_limit: f32,     // N per corner (3e38: none)
    k_susp_scale: f32,    // factors (-) on the suspensions' k and c and the seat's k and c:
    b_susp_scale: f32,    // the generated RHS multiplies those links' literals by them
    k_seat_scale: f32,
    b_seat_scale: f32,
    tyre_preload: array<f32, 4>, // N, static wheel loads: the unilateral tyres' preloads
}

// Twin: `GpuState`. One per instance, persisted between dispatches.
struct State {
    x: array<f32, 41>,            // [q (19), v (19), û (3)]
    steps_done: u32,              // RK4 steps taken
    samples_done: u32,            // samples accumulated (in or out of the window)
    diverged_at: u32,             // step of the first non-finite sample (0xffffffff: none)
    chunk_first: u32,             // index of the first sample of the last dispatch
    chunk_count: u32,             // samples of the last dispatch (in acc_out)
    corner_sum_sq: array<f32, 12>,// Σ v² of travel, tyre force, actuator force (quantity·4 + corner)
    corner_peak: array<f32, 12>,  // max |v|, same order
    regime_count: array<u32, 16>, // per corner: airborne samples, lift-offs, current run, longest run (quantity·4 + corner)
    regime_stop: array<u32, 4>,   // samples beyond a bump-stop clearance, per corner
    tyre_min: array<f32, 4>,      // smallest dynamic tyre force, N (compression +)
    travel_min: array<f32, 4>,    // smallest suspension travel, m
    travel_max: array<f32, 4>,    // largest suspension travel, m
}

const NO_DIVERGENCE: u32 = 0xffffffffu;
