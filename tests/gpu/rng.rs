//! The WGSL rs-hash32 reproduces the Rust generator bit for bit.

use crate::common::gpu_support;

use ridesweep::gpu::probes::gpu_hash32;
use ridesweep::road::rng::hash32;

#[test]
fn wgsl_hash32_matches_rust_bit_for_bit() {
    let Some(ctx) = gpu_support::context() else {
        return;
    };
    let mut triples = Vec::new();
    // Edge values, then a spread of pseudo-random triples.
    for &s in &[0u32, 1, 2, 0x7fff_ffff, 0x8000_0000, u32::MAX] {
        for &st in &[0u32, 1, 2, 3, 16, 17, 18, u32::MAX] {
            for &c in &[0u32, 1, 199, 4095, u32::MAX] {
                triples.push([s, st, c]);
            }
        }
    }
    for i in 0..100_000u32 {
        triples.push([hash32(i, 7, 0), hash32(i, 7, 1) % 32, hash32(i, 7, 2)]);
    }
    let gpu = gpu_hash32(&ctx, &triples).unwrap();
    let mismatches = triples
        .iter()
        .zip(&gpu)
        .filter(|(t, &g)| hash32(t[0], t[1], t[2]) != g)
        .count();
    println!("hash32: {} triples, {mismatches} mismatches", triples.len());
    assert_eq!(mismatches, 0);
}
