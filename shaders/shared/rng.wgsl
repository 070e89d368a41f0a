// rs-hash32: the WGSL twin of `src/road/rng.rs`, bit for bit (integer arithmetic only:
// wrapping u32 multiply, xor, shifts are identical in Rust and WGSL).

// lowbias32 integer mixer (Wellons 2018).
fn mix32(x_in: u32) -> u32 {
    var x = x_in;
    x = x ^ (x >> 16u);
    x = x * 0x7feb352du;
    x = x ^ (x >> 15u);
    x = x * 0x846ca68bu;
    x = x ^ (x >> 16u);
    return x;
}

// The counter-based generator: a pure function of (seed, stream, counter).
fn hash32(seed: u32, stream: u32, counter: u32) -> u32 {
    let k1 = mix32(seed ^ 0x9e3779b9u);
    let k2 = mix32(k1 ^ (stream * 0x85ebca6bu));
    return mix32((k2 + counter * 0xc2b2ae35u) ^ 0x27d4eb2fu);
}

// A uniform in [0, 1) from the top 24 bits: exact in f32.
fn unit_from_bits(h: u32) -> f32 {
    return f32(h >> 8u) * (1.0 / 16777216.0);
}
