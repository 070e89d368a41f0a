// Time integration: one invocation per instance, classical RK4 in f32, at most
// `globals.chunk_steps` steps per dispatch (the state persists in `states` between
// dispatches). The time loop is the only loop of the stage: the right-hand side, the state
// updates and the accumulators are written out straight-line by the folder `src/gpu/codegen/` (`generate.rs`), so a
// dispatch runs chunk_steps loop iterations per invocation, which the host keeps under
// llvmpipe's 65 535-iteration cut-off. Each sample's channel accelerations go to `acc_out`
// for the ISO stage (`iso_eval.wgsl`), dispatched after each integrate dispatch. The
// occupant chain is integrated relative to its parents (see `codegen::Chains`). Time is never accumulated: sample n sits at half-step
// 2n, whose road position is an exact fixed-point product.
//
// Per step n: k1 = f(t_n, x_n) gives sample n (accelerations, travel, forces), which is
// accumulated when n ≥ start_index and handed to the ISO stage (which sees every sample:
// earlier ones settle its filters); then k2, k3, k4 and the update. After the last step the
// final sample (n = steps) is evaluated too, as the CPU loop does.

#include "shared/types.wgsl"
#include "shared/fixed_point.wgsl"
#include "shared/road_lookup.wgsl"
#include "shared/controller.wgsl"
#include "shared/numerics.wgsl"

@group(0) @binding(0) var<uniform> globals: Globals;
@group(0) @binding(1) var<storage, read> instances: array<Instance>;
@group(0) @binding(2) var<storage, read> road_grid: array<f32>;
@group(0) @binding(3) var<storage, read_write> states: array<State>;
// This dispatch's channel accelerations for the ISO stage: per instance and channel
// chunk_steps + 1 slots (the chunk's samples, plus the final one).
@group(0) @binding(4) var<storage, read_write> acc_out: array<f32>;

#generated rhs
#generated accumulate
#generated channels

// Invocations per workgroup: 64 on GPUs; the host overrides it on a software adapter so
// that a small batch spreads over its threads (`gpu::backend::limits::stage_workgroup`).
override WORKGROUP_SIZE: u32 = 64u;

@compute @workgroup_size(WORKGROUP_SIZE)
fn integrate(@builtin(global_invocation_id) gid: vec3<u32>) {
    // Invocations folded into (x, y) workgroups by the host (`workgroups_2d`).
    let i = gid.x + gid.y * (65535u * WORKGROUP_SIZE);
    if (i >= globals.n_instances) {
        return;
    }
    let inst = instances[i];
    var st = states[i];
    if (st.diverged_at != NO_DIVERGENCE) {
        return;
    }
    let row0 = 2u * inst.road_row * globals.grid_stride;
    var x = st.x;
    var n = st.steps_done;
    let n_end = min(min(globals.steps, n + globals.chunk_steps), globals.debug_step_cap);
    var part: Partial;
    var peak = st.corner_peak;
    var road = corner_inputs(inst, row0, 2u * n);
    var diverged = false;
    let cap = globals.chunk_steps + 1u;
    let acc_base = i * N_CHANNELS * cap;
    let first = st.samples_done;
    for (var it = 0u; it < globals.chunk_steps; it = it + 1u) {
        if (n >= n_end) {
            break;
        }
        let r1 = model_rhs(x, road.z, road.zd, inst);
        if (!state_finite(x, r1.dx) || !state_plausible(x, r1.travel)) {
            diverged = true;
            break;
        }
        let on1 = n >= inst.start_index;
        if (on1) {
            accumulate(&part, &peak, r1);
            accumulate_regime(&st, r1, inst);
        }
        store_accels(acc_base + (st.samples_done - first), cap, r1);
        st.samples_done = st.samples_done + 1u;
        let road_mid = corner_inputs(inst, row0, 2u * n + 1u);
        let road_end = corner_inputs(inst, row0, 2u * n + 2u);
        let k2 = model_rhs(state_axpy(x, r1.dx, globals.half_dt), road_mid.z, road_mid.zd, inst).dx;
        let k3 = model_rhs(state_axpy(x, k2, globals.half_dt), road_mid.z, road_mid.zd, inst).dx;
        let k4 = model_rhs(state_axpy(x, k3, globals.dt), road_end.z, road_end.zd, inst).dx;
        x = state_rk4(x, r1.dx, k2, k3, k4, globals.dt_over_6);
        road = road_end;
        n = n + 1u;
    }
    if (!diverged && n == globals.steps && st.samples_done == globals.steps) {
        // The final sample t = steps·dt.
        let r = model_rhs(x, road.z, road.zd, inst);
        if (!state_finite(x, r.dx) || !state_plausible(x, r.travel)) {
            diverged = true;
        } else {
            let on = n >= inst.start_index;
            if (on) {
                accumulate(&part, &peak, r);
                accumulate_regime(&st, r, inst);
            }
            store_accels(acc_base + (st.samples_done - first), cap, r);
            st.samples_done = st.samples_done + 1u;
        }
    }
    if (diverged) {
        st.diverged_at = n;
    }
    st.chunk_first = first;
    st.chunk_count = st.samples_done - first;
    st.x = x;
    st.steps_done = n;
    st.corner_peak = peak;
    add_partial(&st, &part);
    states[i] = st;
}
