// The ISO 2631 evaluation stage: one invocation per (instance, channel). After each
// integrate dispatch it feeds that dispatch's samples of its channel (written by the
// integrate stage to `acc_in`) through the channel's evaluator (`shared/iso_eval.wgsl`,
// generated `iso_push`), whose state it holds in private memory for the dispatch. Splitting
// this off the integrate stage gives 13× more invocations and keeps the 142 filter states
// out of storage-buffer traffic. Its one loop runs at most chunk_steps + 1 iterations.

#include "shared/types.wgsl"
#include "shared/iso_eval.wgsl"

@group(0) @binding(0) var<uniform> globals: Globals;
@group(0) @binding(1) var<storage, read> instances: array<Instance>;
@group(0) @binding(2) var<storage, read> states: array<State>;
@group(0) @binding(3) var<storage, read> acc_in: array<f32>;
@group(0) @binding(4) var<storage, read_write> iso_channels: array<IsoChannel>;

#generated channels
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
    var s = iso_channels[idx].s;
    var k = 0u;
    for (var it = 0u; it <= globals.chunk_steps; it = it + 1u) {
        if (k >= count || first + k >= globals.debug_iso_cap) {
            break;
        }
        let n = first + k;
        iso_push(&s, acc_in[base + k], n, n >= start);
        k = k + 1u;
    }
    iso_channels[idx].s = s;
    // The samples really taken: a loop cut short leaves the count behind.
    iso_channels[idx].count = iso_channels[idx].count + k;
}
