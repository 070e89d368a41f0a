// The adapter's f32 FMA throughput, measured: each invocation runs `params.iterations`
// iterations of CHAINS independent vec4 FMA chains (a = a·m + c, |m| < 1 so the values stay
// bounded and are never denormal), 8 flops per vec4 FMA, and writes the chains' sum so the
// compiler cannot drop the work. Independent chains hide the FMA latency (4–6 cycles on CPUs
// and GPUs); 8 vec4 chains fill two 256-bit FMA pipes of an llvmpipe core four deep and give
// a GPU's scheduler enough independent instructions per thread. The loop runs
// `iterations` ≤ 60 000 times (llvmpipe's 65 535 cut-off), checked by the host and by the
// count each invocation writes. Two entry points: `fma_peak` with the fma() builtin, and
// `mad_peak` with a·m + c written out, which is what the generated kernels contain (a
// driver may fuse it, or may implement fma() slowly where it must be exact); the bench takes
// the faster as the adapter's peak.

struct PeakParams {
    iterations: u32,
    n_invocations: u32,
    pad0: u32,
    pad1: u32,
}

@group(0) @binding(0) var<uniform> params: PeakParams;
@group(0) @binding(1) var<storage, read_write> sink: array<f32>;
@group(0) @binding(2) var<storage, read_write> counts: array<u32>;

@compute @workgroup_size(64)
fn fma_peak(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x + 65535u * 64u * gid.y;
    if (i >= params.n_invocations) {
        return;
    }
    let seed = f32(i & 1023u) * 1e-6;
    let m = vec4<f32>(0.999, 0.998, 0.997, 0.996);
    let c = vec4<f32>(1e-3, 2e-3, 3e-3, 4e-3) + seed;
    var a0 = vec4<f32>(seed);
    var a1 = a0 + 0.1;
    var a2 = a0 + 0.2;
    var a3 = a0 + 0.3;
    var a4 = a0 + 0.4;
    var a5 = a0 + 0.5;
    var a6 = a0 + 0.6;
    var a7 = a0 + 0.7;
    var k = 0u;
    for (var it = 0u; it < params.iterations; it = it + 1u) {
        a0 = fma(a0, m, c);
        a1 = fma(a1, m, c);
        a2 = fma(a2, m, c);
        a3 = fma(a3, m, c);
        a4 = fma(a4, m, c);
        a5 = fma(a5, m, c);
        a6 = fma(a6, m, c);
        a7 = fma(a7, m, c);
        k = k + 1u;
    }
    let s = (a0 + a1) + (a2 + a3) + (a4 + a5) + (a6 + a7);
    sink[i] = s.x + s.y + s.z + s.w;
    counts[i] = k;
}

@compute @workgroup_size(64)
fn mad_peak(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x + 65535u * 64u * gid.y;
    if (i >= params.n_invocations) {
        return;
    }
    let seed = f32(i & 1023u) * 1e-6;
    let m = vec4<f32>(0.999, 0.998, 0.997, 0.996);
    let c = vec4<f32>(1e-3, 2e-3, 3e-3, 4e-3) + seed;
    var a0 = vec4<f32>(seed);
    var a1 = a0 + 0.1;
    var a2 = a0 + 0.2;
    var a3 = a0 + 0.3;
    var a4 = a0 + 0.4;
    var a5 = a0 + 0.5;
    var a6 = a0 + 0.6;
    var a7 = a0 + 0.7;
    var k = 0u;
    for (var it = 0u; it < params.iterations; it = it + 1u) {
        a0 = a0 * m + c;
        a1 = a1 * m + c;
        a2 = a2 * m + c;
        a3 = a3 * m + c;
        a4 = a4 * m + c;
        a5 = a5 * m + c;
        a6 = a6 * m + c;
        a7 = a7 * m + c;
        k = k + 1u;
    }
    let s = (a0 + a1) + (a2 + a3) + (a4 + a5) + (a6 + a7);
    sink[i] = s.x + s.y + s.z + s.w;
    counts[i] = k;
}
