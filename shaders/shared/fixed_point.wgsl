// 32.32 fixed-point road positions, in grid samples. Integer arithmetic is bit-identical on
// every device, so the position of a wheel at half-step m is exact up to the 2^-32-sample
// quantisation of the per-half-step advance (1e-5 samples after 10^5 half-steps), whereas an
// f32 product m·(V dt/dx) would be off by up to 1e-3 samples at the end of a 5 s run.

// Full 64-bit product of two u32, as (lo, hi).
fn mul_wide(a: u32, b: u32) -> vec2<u32> {
    let a0 = a & 0xffffu;
    let a1 = a >> 16u;
    let b0 = b & 0xffffu;
    let b1 = b >> 16u;
    let p00 = a0 * b0;
    let p01 = a0 * b1;
    let p10 = a1 * b0;
    let p11 = a1 * b1;
    let mid = (p00 >> 16u) + (p01 & 0xffffu) + (p10 & 0xffffu);
    let lo = (p00 & 0xffffu) | (mid << 16u);
    let hi = p11 + (p01 >> 16u) + (p10 >> 16u) + (mid >> 16u);
    return vec2<u32>(lo, hi);
}

// Position m·(a + b/2^32) as (integer part, fraction in 2^-32).
fn fixed_mul(m: u32, a: u32, b: u32) -> vec2<u32> {
    let w = mul_wide(m, b);
    return vec2<u32>(m * a + w.y, w.x);
}

// p − q for positions (int, frac); `valid` is false when p ≤ q (the point is at or before
// the road's start, where the road is flat).
struct FixedDiff {
    value: vec2<u32>,
    valid: bool,
}

fn fixed_sub(p: vec2<u32>, q: vec2<u32>) -> FixedDiff {
    let borrow = select(0u, 1u, p.y < q.y);
    let greater = (p.x > q.x) || (p.x == q.x && p.y > q.y);
    return FixedDiff(vec2<u32>(p.x - q.x - borrow, p.y - q.y), greater);
}
