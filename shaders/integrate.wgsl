// Time integration: one invocation per instance, classical RK4 in f32, at most
// `globals.chunk_steps` steps per dispatch (the state persists in `states` between
// dispatches). The stage has two loops: the time loop and, per sample, the loop over the
// channels' ISO evaluators; the right-hand side, the state updates, the accumulators and the
// ISO filter cascades are written out straight-line by `src/gpu/codegen.rs`. A dispatch so
// runs chunk_steps·(1 + N_CHANNELS) loop iterations per invocation, which the host keeps
// under llvmpipe's 65 535-iteration cut-off (`backend::LOOP_ITERATIONS_PER_STEP`). The
// occupant chain is integrated relative to its parents (see `codegen::Chains`). Time is never accumulated: sample n sits at half-step
// 2n, whose road position is an exact fixed-point product.
//
// Per step n: k1 = f(t_n, x_n) gives sample n (accelerations, travel, forces), which is
// accumulated when n ≥ start_index (the ISO evaluators see every sample: earlier ones
// settle their filters); then k2, k3, k4 and the update. After the last step the
// final sample (n = steps) is evaluated too, as the CPU loop does.

#include "shared/types.wgsl"
#include "shared/fixed_point.wgsl"
#include "shared/road_lookup.wgsl"
#include "shared/controller.wgsl"
#include "shared/numerics.wgsl"
#include "shared/iso_eval.wgsl"

@group(0) @binding(0) var<uniform> globals: Globals;
@group(0) @binding(1) var<storage, read> instances: array<Instance>;
@group(0) @binding(2) var<storage, read> road_grid: array<f32>;
@group(0) @binding(3) var<storage, read_write> states: array<State>;
// ISO 2631 evaluator states: N_CHANNELS × ISO_STATE_LEN per instance.
@group(0) @binding(4) var<storage, read_write> iso_state: array<f32>;

#generated rhs
#generated accumulate
#generated iso

// Sample n into the ISO evaluators of every channel. The loop over the channels runs
// N_CHANNELS iterations per sample, counted in the host's loop budget.
fn iso_sample(i: u32, r: RhsOut, n: u32, on: bool) {
    var acc = channel_accels(r);
    let base = i * N_CHANNELS * ISO_STATE_LEN;
    for (var ch = 0u; ch < N_CHANNELS; ch = ch + 1u) {
        iso_push(base + ch * ISO_STATE_LEN, acc[ch], n, on);
    }
}

@compute @workgroup_size(64)
fn integrate(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= globals.n_instances) {
        return;
    }
    let inst = instances[i];
    var st = states[i];
    if (st.diverged_at != NO_DIVERGENCE) {
        return;
    }
    let row0 = 2u * i * globals.grid_stride;
    var x = st.x;
    var n = st.steps_done;
    let n_end = min(min(globals.steps, n + globals.chunk_steps), globals.debug_step_cap);
    var part: Partial;
    var peak = st.corner_peak;
    var road = corner_inputs(inst, row0, 2u * n);
    var diverged = false;
    for (var it = 0u; it < globals.chunk_steps; it = it + 1u) {
        if (n >= n_end) {
            break;
        }
        let r1 = model_rhs(x, road.z, road.zd, inst);
        if (!state_finite(x, r1.dx)) {
            diverged = true;
            break;
        }
        let on1 = n >= inst.start_index;
        if (on1) {
            accumulate(&part, &peak, r1);
        }
        iso_sample(i, r1, n, on1);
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
        if (!state_finite(x, r.dx)) {
            diverged = true;
        } else {
            let on = n >= inst.start_index;
            if (on) {
                accumulate(&part, &peak, r);
            }
            iso_sample(i, r, n, on);
            st.samples_done = st.samples_done + 1u;
        }
    }
    if (diverged) {
        st.diverged_at = n;
    }
    st.x = x;
    st.steps_done = n;
    st.corner_peak = peak;
    add_partial(&st, &part);
    states[i] = st;
}
