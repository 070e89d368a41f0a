// The ISO 2631 evaluation stage, front half: one invocation per (instance, channel). After
// each integrate dispatch it feeds that dispatch's samples of its channel (written by the
// integrate stage to `acc_in`) through the front of the channel's evaluator (generated
// `iso_run`, the twin of steps 1–3 of `src/iso2631/evaluator.rs`): the anti-alias filter, the
// weighting path and its accumulators, whose state it holds in scalar locals for the dispatch.
// The anti-alias output of every band instant goes to level 0 of the channel's band pyramid
// (`pyr`), which `iso_octave.wgsl` takes down octave by octave. Splitting the evaluator so
// keeps every invocation's state small (the generated code says how many values) and gives
// the band path 7× more invocations. Its one loop (in `iso_run`) runs at most
// chunk_steps + 1 iterations.

#include "shared/types.wgsl"

@group(0) @binding(0) var<uniform> globals: Globals;
@group(0) @binding(1) var<storage, read> instances: array<Instance>;
@group(0) @binding(2) var<storage, read> states: array<State>;
@group(0) @binding(3) var<storage, read> acc_in: array<f32>;
@group(0) @binding(4) var<storage, read_write> iso_channels: array<IsoChannel>;
@group(0) @binding(5) var<storage, read_write> pyr: array<f32>;

#generated channels
#generated iso_types
#generated iso

@compute @workgroup_size(64)
fn iso_eval(@builtin(global_invocation_id) gid: vec3<u32>) {
    // Invocations folded into (x, y) workgroups by the host (`workgroups_2d`).
    let idx = gid.x + gid.y * (65535u * 64u);
    let i = idx / N_CHANNELS;
    if (i >= globals.n_instances) {
        return;
    }
    let first = states[i].chunk_first;
    let count = states[i].chunk_count;
    let start = instances[i].start_index;
    let base = idx * (globals.chunk_steps + 1u);
    let k = iso_run(idx, base, first, count, start);
    // The samples really taken: a loop cut short leaves the count behind.
    iso_channels[idx].count = iso_channels[idx].count + k;
}
