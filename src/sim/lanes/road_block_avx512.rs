//! The block path's (`road_block`) two AVX-512 pieces, under pulp's `V4` (8 f64 lanes):
//! the four Catmull–Rom samples of 8 lookup times of one lane from one window of 16
//! consecutive track samples (two loads and four `vpermt2pd`), and the 8×8 transpose from
//! one lane's vector over time to one time's vector over lanes (24 shuffles). On other
//! instruction sets both answer `None` and the caller does it element by element.
//!
//! Everything is `#[inline(always)]`: the intrinsics need the target features of
//! `pulp::Arch::dispatch`'s context, which only inlined code gets (see `simd.rs`).

use pulp::Simd;

use super::simd::{MAX_LANES, V};

/// Most cells between the first and the last of 8 lookup times that one window covers:
/// the window holds samples j₀ − 1 … j₀ + 14, the last time reads up to its cell + 2.
/// 12 cells of 9.8 mm over 3.5 steps of 0.25 ms is 134 m/s; the batches drive at 10–30.
pub const MAX_SPAN: i64 = 12;

/// Whether `S` is AVX-512's `V4` (the block path's permutes exist).
#[inline(always)]
pub fn is_v4<S: Simd>() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::any::TypeId::of::<S>() == std::any::TypeId::of::<pulp::x86::V4>()
    }
    #[cfg(not(target_arch = "x86_64"))]
    false
}

/// Samples j − 1, j, j + 1, j + 2 of `track` for every element of `j` (integer-valued
/// cells), where all lie in one window: every j within [`MAX_SPAN`] above the first
/// element's j₀, j₀ ≥ 1 and j₀ + 15 ≤ the track's length, so every element reads the
/// lane code's unclamped four (`road_inputs::four_samples`'s first case) and lies after
/// the start. `None` elsewhere, and on other instruction sets.
#[inline(always)]
pub fn window_samples<S: Simd>(track: &[f64], j: V<S>) -> Option<[V<S>; 4]> {
    #[cfg(target_arch = "x86_64")]
    if is_v4::<S>() {
        // SAFETY: S is V4, and a value of it (`j.simd`) exists: the features are there.
        let v4 = unsafe { pulp::x86::V4::new_unchecked() };
        let p = x86::window_samples(v4, track, bytemuck::cast(j.v))?;
        let simd = j.simd;
        let mut out = [V {
            simd,
            v: bytemuck::cast(p[0]),
        }; 4];
        for (o, &pk) in out.iter_mut().zip(&p).skip(1) {
            o.v = bytemuck::cast(pk);
        }
        return Some(out);
    }
    let _ = (track, j);
    None
}

/// `rows` transposed (element i of row l becomes element l of row i) under AVX-512;
/// `None` on other instruction sets.
#[inline(always)]
pub fn transpose8<S: Simd>(rows: [V<S>; MAX_LANES]) -> Option<[V<S>; MAX_LANES]> {
    #[cfg(target_arch = "x86_64")]
    if is_v4::<S>() {
        // SAFETY: as in `window_samples`.
        let v4 = unsafe { pulp::x86::V4::new_unchecked() };
        let simd = rows[0].simd;
        let r: [std::arch::x86_64::__m512d; 8] = [
            bytemuck::cast(rows[0].v),
            bytemuck::cast(rows[1].v),
            bytemuck::cast(rows[2].v),
            bytemuck::cast(rows[3].v),
            bytemuck::cast(rows[4].v),
            bytemuck::cast(rows[5].v),
            bytemuck::cast(rows[6].v),
            bytemuck::cast(rows[7].v),
        ];
        let c = x86::transpose8(v4, r);
        let mut out = rows;
        // No closures (`map`): they would leave the target-feature context.
        for i in 0..MAX_LANES {
            out[i] = V {
                simd,
                v: bytemuck::cast(c[i]),
            };
        }
        return Some(out);
    }
    let _ = rows;
    None
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::MAX_SPAN;
    use pulp::x86::V4;
    use std::arch::x86_64::{__m512d, __m512i};

    /// `super::window_samples` on AVX-512.
    #[inline(always)]
    pub fn window_samples(simd: V4, track: &[f64], j: __m512d) -> Option<[__m512d; 4]> {
        let f = simd.avx512f;
        // Exact: j is an integer in [0, 2⁵²) (cvtt saturates beyond, and the checks below
        // refuse what it gives).
        let ji: __m512i = simd.avx512dq._mm512_cvttpd_epi64(j);
        let j0 = bytemuck::cast::<__m512i, [i64; 8]>(ji)[0];
        let off = f._mm512_sub_epi64(ji, f._mm512_set1_epi64(j0));
        // Unsigned: a negative offset is above MAX_SPAN too.
        if f._mm512_cmpgt_epu64_mask(off, f._mm512_set1_epi64(MAX_SPAN)) != 0 || j0 < 1 {
            return None;
        }
        let start = (j0 - 1) as usize;
        let window = track.get(start..start.checked_add(16)?)?;
        // SAFETY: `window` holds 16 f64; each load reads 8 of them.
        let (lo, hi) = unsafe {
            (
                f._mm512_loadu_pd(window.as_ptr()),
                f._mm512_loadu_pd(window.as_ptr().add(8)),
            )
        };
        // Element i's sample j_i − 1 + k is window[off_i + k], off_i + k ≤ 15.
        let one = f._mm512_set1_epi64(1);
        let i1 = f._mm512_add_epi64(off, one);
        let i2 = f._mm512_add_epi64(i1, one);
        let i3 = f._mm512_add_epi64(i2, one);
        Some([
            f._mm512_permutex2var_pd(lo, off, hi),
            f._mm512_permutex2var_pd(lo, i1, hi),
            f._mm512_permutex2var_pd(lo, i2, hi),
            f._mm512_permutex2var_pd(lo, i3, hi),
        ])
    }

    /// `super::transpose8` on AVX-512: pairs of rows interleaved, then 128-bit blocks
    /// twice (`vshuff64x2`).
    #[inline(always)]
    pub fn transpose8(simd: V4, r: [__m512d; 8]) -> [__m512d; 8] {
        let f = simd.avx512f;
        // t_{2k} = (r_{2k}[0], r_{2k+1}[0], r_{2k}[2], r_{2k+1}[2], …), t_{2k+1} the odd ones.
        let t0 = f._mm512_unpacklo_pd(r[0], r[1]);
        let t1 = f._mm512_unpackhi_pd(r[0], r[1]);
        let t2 = f._mm512_unpacklo_pd(r[2], r[3]);
        let t3 = f._mm512_unpackhi_pd(r[2], r[3]);
        let t4 = f._mm512_unpacklo_pd(r[4], r[5]);
        let t5 = f._mm512_unpackhi_pd(r[4], r[5]);
        let t6 = f._mm512_unpacklo_pd(r[6], r[7]);
        let t7 = f._mm512_unpackhi_pd(r[6], r[7]);
        // Blocks (0, 2) of a then of b: 0x88; blocks (1, 3): 0xDD.
        let u0 = f._mm512_shuffle_f64x2::<0x88>(t0, t2);
        let u1 = f._mm512_shuffle_f64x2::<0xDD>(t0, t2);
        let u2 = f._mm512_shuffle_f64x2::<0x88>(t4, t6);
        let u3 = f._mm512_shuffle_f64x2::<0xDD>(t4, t6);
        let u4 = f._mm512_shuffle_f64x2::<0x88>(t1, t3);
        let u5 = f._mm512_shuffle_f64x2::<0xDD>(t1, t3);
        let u6 = f._mm512_shuffle_f64x2::<0x88>(t5, t7);
        let u7 = f._mm512_shuffle_f64x2::<0xDD>(t5, t7);
        [
            f._mm512_shuffle_f64x2::<0x88>(u0, u2),
            f._mm512_shuffle_f64x2::<0x88>(u4, u6),
            f._mm512_shuffle_f64x2::<0x88>(u1, u3),
            f._mm512_shuffle_f64x2::<0x88>(u5, u7),
            f._mm512_shuffle_f64x2::<0xDD>(u0, u2),
            f._mm512_shuffle_f64x2::<0xDD>(u4, u6),
            f._mm512_shuffle_f64x2::<0xDD>(u1, u3),
            f._mm512_shuffle_f64x2::<0xDD>(u5, u7),
        ]
    }
}
