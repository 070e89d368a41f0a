// Test kernel: the generated right-hand side at given states and road inputs, to compare
// with the CPU `model::rhs`. Input per probe: 41 state values, 4 road heights, 4 road
// velocities (49 f32) and its controller setting (an Instance); output: dx (41) then
// travel, tyre force, actuator force (4 each): 53 f32.

#include "shared/types.wgsl"
#include "shared/controller.wgsl"
#include "shared/numerics.wgsl"

@group(0) @binding(0) var<storage, read> inputs: array<f32>;
@group(0) @binding(1) var<storage, read> instances: array<Instance>;
@group(0) @binding(2) var<storage, read_write> outputs: array<f32>;

#generated rhs

@compute @workgroup_size(64)
fn probe_rhs(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= arrayLength(&instances)) {
        return;
    }
    let b = 49u * i;
    var x: array<f32, 41>;
    for (var k = 0u; k < 41u; k = k + 1u) {
        x[k] = inputs[b + k];
    }
    let z = vec4<f32>(inputs[b + 41u], inputs[b + 42u], inputs[b + 43u], inputs[b + 44u]);
    let zd = vec4<f32>(inputs[b + 45u], inputs[b + 46u], inputs[b + 47u], inputs[b + 48u]);
    // The kernel integrates the occupant chain in relative coordinates: convert, evaluate,
    // and report the absolute derivative (velocities are the inputs', accelerations absolute).
    let r = model_rhs(state_from_absolute(x), z, zd, instances[i]);
    let o = 53u * i;
    for (var k = 0u; k < 19u; k = k + 1u) {
        outputs[o + k] = x[19u + k];
        outputs[o + 19u + k] = r.acc[k];
    }
    for (var k = 38u; k < 41u; k = k + 1u) {
        outputs[o + k] = r.dx[k];
    }
    for (var c = 0u; c < 4u; c = c + 1u) {
        outputs[o + 41u + c] = r.travel[c];
        outputs[o + 45u + c] = r.tyre[c];
        outputs[o + 49u + c] = r.act[c];
    }
}
