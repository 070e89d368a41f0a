// The ISO 2631 evaluation stage: one invocation per (instance, channel). After each integrate
// dispatch it feeds that dispatch's samples of its channel (written by the integrate stage to
// `acc_in`) through the channel's evaluator (the twin of `src/iso2631/evaluator.rs`), in
// phases that each hold only their own state in scalar locals:
// 1. `iso_run` (generated), the front: the anti-alias filter, the weighting path and its
//    accumulators, and at every band instant octave 0 of the band pyramid (80–50 Hz) and the
//    decimator below it, whose every second output goes to the channel's pyramid record
//    (`pyr`) as a level-1 sample;
// 2. `iso_levels` (generated, twin of `src/iso2631/octaves.rs`): levels 1 … 6 one after the
//    other, each reading its samples from `pyr`, running its octave's bands (and Wf at its
//    level) and storing its decimator's every second output for the next level.
// No phase holds more than a few dozen values (the generated code says how many), so nothing
// spills on a discrete GPU. The front's loops run at most chunk_steps + 1 iterations, each
// level's at most (chunk_steps + 1)/(D_b·2^k) + 2.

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
#generated iso_levels

// Invocations per workgroup, as in integrate.wgsl (the host overrides it on a software
// adapter: `gpu::backend::limits::stage_workgroup`).
override WORKGROUP_SIZE: u32 = 64u;

@compute @workgroup_size(WORKGROUP_SIZE)
fn iso_eval(@builtin(global_invocation_id) gid: vec3<u32>) {
    // Invocations folded into (x, y) workgroups by the host (`workgroups_2d`).
    let idx = gid.x + gid.y * (65535u * WORKGROUP_SIZE);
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
    iso_levels(idx, first, iso_level_end(i), start);
}

