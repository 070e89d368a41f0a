// Small numeric helpers.

// True unless v is ±inf or NaN, judged on the bits: WGSL implementations may assume
// floats are finite and fold `v != v` away, but integer tests on the bits stay.
fn is_finite_f32(v: f32) -> bool {
    return (bitcast<u32>(v) & 0x7f800000u) != 0x7f800000u;
}
