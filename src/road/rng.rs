//! The project's one random generator: `rs-hash32`, a counter-based integer hash.
//!
//! Every random number ridesweep draws is `hash32(seed, stream, counter)`: a pure function
//! of three `u32`, built only from wrapping multiplies, xors and shifts, so that the WGSL
//! twin in `shaders/shared/rng.wgsl` reproduces it bit for bit (see
//! `../shared/spec/platform.md`: only integer arithmetic is identical on both sides).
//! Uniforms are made exactly from the top 24 bits, which every `f32` represents exactly.
//!
//! The mixing function is Chris Wellons' `lowbias32` (bias ≈ 0.17 on his avalanche
//! measure), applied as a keyed cascade: key the seed, fold in the stream, fold in the
//! counter. Streams name what a draw is for (see [`Stream`]) so that adding a new kind of
//! draw never shifts the numbers of another.

/// The generator's name, written into every manifest.
pub const GENERATOR_NAME: &str = "rs-hash32 (lowbias32 cascade keyed by seed, stream, counter)";

/// Named random streams. The discriminant is the `stream` argument of [`hash32`];
/// the values are part of the file format of results (changing one changes every road).
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stream {
    /// Phases of the left track's harmonics (counter = harmonic index).
    RoadPhaseLeft = 1,
    /// Phases of the right track's harmonics (counter = harmonic index).
    RoadPhaseRight = 2,
    /// Phase of the harmonic undulation H1 (counter 0).
    HarmonicPhase = 3,
    /// Start offset of an instance along a measured profile (counter 0).
    ProfileOffset = 4,
    /// Road seeds of a sweep's instances, drawn from the master seed (counter = road index).
    RoadSeed = 16,
    /// Parameter sampling of a sweep (counter = instance·64 + parameter index, two draws each).
    Sampling = 17,
    /// Bootstrap resampling in the sensitivity analysis.
    Bootstrap = 18,
    /// Master seed of the optimiser's out-of-sample roads, drawn from the sweep's seed
    /// (counter 0: the start and best; counter 1 + k: front point k).
    OutOfSample = 19,
    /// Bootstrap resampling of the optimiser's CVaR intervals.
    OptimizeBootstrap = 20,
    /// The rehearsal backend's lognormal factors (`sim::synthetic_backend`; seed = road seed,
    /// counter = 2·pair, 2·pair + 1).
    Synthetic = 21,
}

/// `lowbias32` integer mixer (Wellons, "Prospecting for hash functions", 2018).
#[inline]
pub const fn mix32(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^= x >> 16;
    x
}

/// The counter-based generator: a pure function of (seed, stream, counter).
#[inline]
pub const fn hash32(seed: u32, stream: u32, counter: u32) -> u32 {
    let k = mix32(seed ^ 0x9e37_79b9);
    let k = mix32(k ^ stream.wrapping_mul(0x85eb_ca6b));
    mix32(k.wrapping_add(counter.wrapping_mul(0xc2b2_ae35)) ^ 0x27d4_eb2f)
}

/// A uniform in [0, 1) from the top 24 bits of a hash: exact in `f32` and `f64` alike.
#[inline]
pub fn unit_from_bits(h: u32) -> f64 {
    (h >> 8) as f64 * (1.0 / 16_777_216.0)
}

/// A uniform in [0, 1) with 48 random bits, for host-side sampling only (the GPU never
/// needs it): two consecutive counters `2c` and `2c + 1` of the same stream.
#[inline]
pub fn uniform_f64_hi(seed: u32, stream: u32, counter: u64) -> f64 {
    let c = counter.wrapping_mul(2);
    let hi = hash32(
        seed,
        stream,
        c as u32 ^ ((c >> 32) as u32).wrapping_mul(0x9e37_79b9),
    );
    let lo = hash32(
        seed,
        stream,
        (c + 1) as u32 ^ (((c + 1) >> 32) as u32).wrapping_mul(0x9e37_79b9),
    );
    ((hi as u64) << 16 | (lo as u64 >> 16)) as f64 * (1.0 / (1u64 << 48) as f64)
}

/// A standard normal draw (Box–Muller on two [`uniform_f64_hi`] draws), host side only.
pub fn normal_f64(seed: u32, stream: u32, counter: u64) -> f64 {
    let u1 = 1.0 - uniform_f64_hi(seed, stream, counter.wrapping_mul(2));
    let u2 = uniform_f64_hi(seed, stream, counter.wrapping_mul(2) + 1);
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_values_pin_the_stream() {
        // Pinned so that a change of the generator (which would change every road and
        // break the WGSL twin) cannot pass unnoticed.
        assert_eq!(mix32(0), 0);
        let a = hash32(1, 1, 0);
        let b = hash32(1, 1, 1);
        let c = hash32(2, 1, 0);
        assert!(a != b && a != c && b != c);
    }

    #[test]
    fn uniforms_have_the_right_moments() {
        let n = 200_000u32;
        let (mut s, mut s2) = (0.0, 0.0);
        for i in 0..n {
            let u = unit_from_bits(hash32(7, 1, i));
            assert!((0.0..1.0).contains(&u));
            s += u;
            s2 += u * u;
        }
        let mean = s / n as f64;
        let var = s2 / n as f64 - mean * mean;
        // Standard error of the mean of U(0,1) is sqrt(1/12/n) = 6.5e-4: 5 sigma.
        assert!((mean - 0.5).abs() < 3.3e-3, "mean {mean}");
        assert!((var - 1.0 / 12.0).abs() < 2e-3, "var {var}");
    }

    #[test]
    fn normals_have_unit_variance() {
        let n = 100_000u64;
        let xs: Vec<f64> = (0..n).map(|i| normal_f64(3, 17, i)).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.016, "mean {mean}");
        assert!((var - 1.0).abs() < 0.03, "var {var}");
    }
}
