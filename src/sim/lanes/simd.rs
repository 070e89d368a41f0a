//! One f64 vector of a lane group (`pulp`'s `S::f64s`: 8 lanes under AVX-512, 4 under
//! AVX2+FMA, 1 on the scalar fallback) with the arithmetic operators, so that the lane code reads like the
//! scalar reference it must equal bit for bit. IEEE add, sub, mul, div, neg, abs, max and
//! selects, and a fused multiply-add only as a named method (`mul_add`), never behind an
//! operator: the scalar path contracts nothing, and a contraction would change the last
//! bits. Its uses: where the scalar reference fuses too (`model::small_angle`'s kernel and
//! `model::quotient`, both generic and run on these vectors), and where the fused result is
//! the same number (the divergence check's x·0 + s).
//!
//! Everything is `#[inline(always)]`: the lane code runs inside `pulp::Arch::dispatch`,
//! whose target features (AVX-512 or AVX2 + FMA) reach only the code inlined into it; a
//! closure around vector operations is not inlined there, so hot loops use none.

use pulp::Simd;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// Most lanes any instruction set gives (AVX-512: 8 f64).
pub const MAX_LANES: usize = 8;

/// One vector of lanes, carrying the (zero-sized) instruction-set token.
#[derive(Clone, Copy, Debug)]
pub struct V<S: Simd> {
    /// The token: proof that the instructions exist on this machine.
    pub simd: S,
    /// The lanes.
    pub v: S::f64s,
}

/// `T` on a 64-byte (cache-line) boundary. A lane vector `S::f64s` is aligned only to its
/// f64s, so an AVX-512 vector in a plain array, struct or stack slot mostly straddles two
/// cache lines: a split load or store on every access. Arrays of vectors the hot loops
/// read and write are held in this (a function holding one realigns its stack frame, and
/// its spill slots are then aligned too).
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub struct CacheAligned<T>(pub T);

/// Number of f64 lanes of `S`.
#[inline(always)]
pub fn lanes<S: Simd>() -> usize {
    std::mem::size_of::<S::f64s>() / std::mem::size_of::<f64>()
}

impl<S: Simd> V<S> {
    /// Every lane `x`.
    #[inline(always)]
    pub fn splat(simd: S, x: f64) -> Self {
        V {
            simd,
            v: simd.splat_f64s(x),
        }
    }

    /// Lane l = `f(l)` (l < [`lanes`]).
    #[inline(always)]
    pub fn from_fn(simd: S, f: impl Fn(usize) -> f64) -> Self {
        let mut v = simd.splat_f64s(0.0);
        for (l, x) in as_slice_mut::<S>(&mut v).iter_mut().enumerate() {
            *x = f(l);
        }
        V { simd, v }
    }

    /// The lanes `x` (`x.len()` = [`lanes`]).
    #[inline(always)]
    pub fn load(simd: S, x: &[f64]) -> Self {
        // An unaligned read, not pulp's `partial_load` (an out-of-line masked load).
        V {
            simd,
            v: bytemuck::pod_read_unaligned(bytemuck::cast_slice(x)),
        }
    }

    /// Lane l.
    #[inline(always)]
    pub fn lane(self, l: usize) -> f64 {
        as_slice::<S>(&self.v)[l]
    }

    /// |x| (clears the sign bit, as `f64::abs`).
    #[inline(always)]
    pub fn abs(self) -> Self {
        V {
            simd: self.simd,
            v: self.simd.abs_f64s(self.v),
        }
    }

    /// self·b + c with one rounding (`f64::mul_add` lane by lane). Only where the scalar
    /// reference uses `f64::mul_add` too, or where the fused result is proved equal to the
    /// scalar's operations (`model::quotient`).
    #[inline(always)]
    pub fn mul_add(self, b: Self, c: Self) -> Self {
        V {
            simd: self.simd,
            v: self.simd.mul_add_f64s(self.v, b.v, c.v),
        }
    }

    /// Lane-wise maximum. Equal to `f64::max` for non-NaN lanes (the evaluators feed only
    /// finite samples: a lane whose state is not finite has diverged and is dropped).
    #[inline(always)]
    pub fn max(self, o: Self) -> Self {
        V {
            simd: self.simd,
            v: self.simd.max_f64s(self.v, o.v),
        }
    }

    /// `f64::clamp(self, lo, hi)` lane by lane: lo where x < lo, hi where x > hi, else x.
    #[inline(always)]
    pub fn clamp(self, lo: Self, hi: Self) -> Self {
        let s = self.simd;
        let below = s.less_than_f64s(self.v, lo.v);
        let x = s.select_f64s(below, lo.v, self.v);
        let above = s.less_than_f64s(hi.v, x);
        V {
            simd: s,
            v: s.select_f64s(above, hi.v, x),
        }
    }

    /// `a` in the lanes where `mask` is set, `self` elsewhere.
    #[inline(always)]
    pub fn select_where(self, mask: S::m64s, a: Self) -> Self {
        V {
            simd: self.simd,
            v: self.simd.select_f64s(mask, a.v, self.v),
        }
    }
}

/// The mask with lane l set where `f(l)` (built through a compare, since masks have no
/// portable constructor).
#[inline(always)]
pub fn mask_from_fn<S: Simd>(simd: S, f: impl Fn(usize) -> bool) -> S::m64s {
    let ones = V::from_fn(simd, |l| if f(l) { 1.0 } else { 0.0 });
    simd.less_than_f64s(simd.splat_f64s(0.5), ones.v)
}

/// Whether any lane of `m` is set (a set lane has a nonzero byte on every instruction set:
/// all ones per lane, a bit per lane under AVX-512, `true` on the scalar one).
#[inline(always)]
pub fn any_lane<S: Simd>(m: S::m64s) -> bool {
    bytemuck::bytes_of(&m).iter().any(|&b| b != 0)
}

/// The lanes of one vector as a slice.
#[inline(always)]
pub fn as_slice<S: Simd>(v: &S::f64s) -> &[f64] {
    bytemuck::cast_slice(std::slice::from_ref(v))
}

/// The lanes of one vector as a mutable slice.
#[inline(always)]
pub fn as_slice_mut<S: Simd>(v: &mut S::f64s) -> &mut [f64] {
    bytemuck::cast_slice_mut(std::slice::from_mut(v))
}

/// The small-angle sine/cosine kernel on vectors (`model::small_angle::sin_cos_kernel`).
impl<S: Simd> crate::model::small_angle::KernelArith for V<S> {
    #[inline(always)]
    fn konst(self, k: f64) -> Self {
        V::splat(self.simd, k)
    }
    #[inline(always)]
    fn fma(self, b: Self, c: Self) -> Self {
        self.mul_add(b, c)
    }
}

macro_rules! binop {
    ($tr:ident, $f:ident, $op:ident) => {
        impl<S: Simd> $tr for V<S> {
            type Output = V<S>;
            #[inline(always)]
            fn $f(self, o: V<S>) -> V<S> {
                V {
                    simd: self.simd,
                    v: self.simd.$op(self.v, o.v),
                }
            }
        }
    };
}
binop!(Add, add, add_f64s);
binop!(Sub, sub, sub_f64s);
binop!(Mul, mul, mul_f64s);
binop!(Div, div, div_f64s);

impl<S: Simd> Neg for V<S> {
    type Output = V<S>;
    #[inline(always)]
    fn neg(self) -> V<S> {
        V {
            simd: self.simd,
            v: self.simd.neg_f64s(self.v),
        }
    }
}
