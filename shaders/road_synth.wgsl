// Road synthesis: one grid per distinct road of the batch, at unit roughness (C = 1 m³) and
// without the ramp-in, the f32 twin of `RoadGrid::synthesize_unit`. Instances scale it by
// sqrt(C) and apply their ramp-in at lookup (`shared/road_lookup.wgsl`), so every instance on
// the same seed reads one grid. Two entry points, dispatched in this order:
//   road_phases: one invocation per (road, track, harmonic): φ0 = hash32(seed, stream, k);
//   road_synth:  one invocation per (road, track, block of ROAD_BLOCK grid samples):
//                Σ_k A_k cos(φ0_k + j·inc_k) with the same u32 fixed-point phases as
//                `RoadModel::height_at_index`.

#include "shared/types.wgsl"
#include "shared/rng.wgsl"

@group(0) @binding(0) var<uniform> globals: Globals;
@group(0) @binding(1) var<storage, read> harmonics: array<Harmonic>;
@group(0) @binding(2) var<storage, read> roads: array<Road>;
@group(0) @binding(3) var<storage, read_write> phases: array<u32>;
@group(0) @binding(4) var<storage, read_write> road_grid: array<f32>;

const TWO_PI: f32 = 6.283185307179586;
// 2π / 2^32: radians per fixed-point phase unit.
const RAD_PER_UNIT: f32 = 1.4629180792671596e-9;

// The angle of a fixed-point phase, in [−π, π): the same cosine as the CPU's [0, 2π) angle,
// but where GPU cosines are specified to be accurate.
fn phase_angle(phase: u32) -> f32 {
    return f32(bitcast<i32>(phase)) * RAD_PER_UNIT;
}

// Stream numbers of `road::rng::Stream`.
const STREAM_ROAD_LEFT: u32 = 1u;
const STREAM_ROAD_RIGHT: u32 = 2u;
const STREAM_HARMONIC: u32 = 3u;

// gid.x: harmonic k; gid.y + 65 535·gid.z: row = 2·road + track.
@compute @workgroup_size(64)
fn road_phases(@builtin(global_invocation_id) gid: vec3<u32>) {
    let k = gid.x;
    let row = gid.y + 65535u * gid.z;
    let i = row / 2u;
    let track = row % 2u;
    if (k >= globals.n_harmonics || i >= globals.n_roads) {
        return;
    }
    var stream = STREAM_ROAD_LEFT;
    if (track == 1u && globals.identical_tracks == 0u) {
        stream = STREAM_ROAD_RIGHT;
    }
    phases[row * globals.n_harmonics + k] = hash32(roads[i].seed, stream, k);
}

// Samples per road_synth invocation (twin: `gpu::backend::ROAD_SYNTH_BLOCK`). Each harmonic's
// phasor is anchored on its exact integer phase at the block's first sample and rotated
// through the block: 4 trigonometric calls per harmonic and block instead of one cosine per
// sample (the CPU does the same with re-anchoring every 256 samples, in f64). Loop count per
// invocation: n_harmonics·(ROAD_BLOCK + 1) + ROAD_BLOCK ≤ 2048·17 + 16, under llvmpipe's cut-off.
const ROAD_BLOCK: u32 = 16u;

// gid.x: block of ROAD_BLOCK grid samples; gid.y + 65 535·gid.z: row = 2·road + track.
@compute @workgroup_size(64)
fn road_synth(@builtin(global_invocation_id) gid: vec3<u32>) {
    let j0 = gid.x * ROAD_BLOCK;
    let row = gid.y + 65535u * gid.z;
    let i = row / 2u;
    if (i >= globals.n_roads || j0 >= globals.grid_stride) {
        return;
    }
    let road = roads[i];
    let base = row * globals.n_harmonics;
    var acc: array<f32, ROAD_BLOCK>;
    for (var k = 0u; k < globals.n_harmonics; k = k + 1u) {
        let h = harmonics[k];
        let a = phase_angle(phases[base + k] + j0 * h.inc);
        let d = phase_angle(h.inc);
        let dc = cos(d);
        let ds = sin(d);
        var c = cos(a);
        var s = sin(a);
        for (var b = 0u; b < ROAD_BLOCK; b = b + 1u) {
            acc[b] = acc[b] + h.amp * c;
            let c_next = c * dc - s * ds;
            s = c * ds + s * dc;
            c = c_next;
        }
    }
    var phi_h1 = globals.h1_phase0;
    if (globals.h1_fixed == 0u) {
        phi_h1 = hash32(road.seed, STREAM_HARMONIC, 0u);
    }
    for (var b = 0u; b < ROAD_BLOCK; b = b + 1u) {
        let j = j0 + b;
        if (j >= globals.grid_stride) {
            break;
        }
        let out = row * globals.grid_stride + j;
        if (j == 0u || j >= road.grid_len) {
            // l = 0: flat by convention (the ramp window is 0 there); past grid_len: padding.
            road_grid[out] = 0.0;
            continue;
        }
        let h1 = cos(phase_angle(phi_h1 + j * globals.h1_inc));
        road_grid[out] = acc[b] + globals.h1_amp_unit * h1;
    }
}
