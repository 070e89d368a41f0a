// Test kernel: hash32 for many (seed, stream, counter) triples, to compare with Rust bit for bit.

#include "shared/rng.wgsl"

@group(0) @binding(0) var<storage, read> triples: array<u32>;   // 3 per query
@group(0) @binding(1) var<storage, read_write> hashes: array<u32>;

@compute @workgroup_size(64)
fn probe_rng(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= arrayLength(&hashes)) {
        return;
    }
    hashes[i] = hash32(triples[3u * i], triples[3u * i + 1u], triples[3u * i + 2u]);
}
