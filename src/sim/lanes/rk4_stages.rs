//! `integrate::Rk4::step`'s stage updates fused into the lane right-hand side's output
//! ([`DerivativeSink`]s of `lanes::rhs::lane_rhs_into`): each derivative entry, while still
//! in a register, forms the next stage's input and the running RK4 sum, so k2, k3 and k4
//! never go to an array and no loop reloads them. The operations and their order are the
//! scalar step's, value by value: `x + h/6·(((k1 + 2·k2) + 2·k3) + k4)` is summed left to
//! right there, so the sum after k2 is `k1 + 2·k2`, after k3 that `+ 2·k3`, and k4 closes it
//! (`tests/physics/lanes_rk4_stages.rs` holds the fused step to the scalar `Rk4::step` bit
//! for bit).
//!
//! A step: [`FirstStage`] (k1 at x: stored, for the ISO sample and as the sum's start; the
//! stage-2 input; the divergence check), [`MiddleStage`] twice (k2 and k3), [`LastStage`]
//! (k4: the new x). Stage inputs alternate between two arrays: a sink writes the next input
//! while the right-hand side still reads the current one.

use pulp::Simd;

use super::rhs::DerivativeSink;
use super::simd::V;
use crate::model::{N_DOF, N_STATE};

/// Independent sums of the divergence check: enough to keep both FMA pipes busy through
/// their 4-cycle latency (one sum was a chain of 82 dependent FMAs, 4.5 % of the
/// integration).
pub const NON_FINITE_SUMS: usize = 8;

/// k1 = f(t_n, x_n): stores it into `sum` (the ISO stage's sample and the RK4 sum's first
/// term), writes `next` = x + (h/2)·k1 (stage 2's input, `Rk4::step`'s `x + 0.5 * h * k1`)
/// and sums x·0 and k1·0 for the divergence check.
pub struct FirstStage<'a, S: Simd> {
    x: &'a [V<S>; N_STATE],
    sum: &'a mut [V<S>; N_STATE],
    next: &'a mut [V<S>; N_STATE],
    /// h/2 (`0.5 * h`, as the scalar forms it), s.
    half_h: V<S>,
    bad: [V<S>; NON_FINITE_SUMS],
}

impl<'a, S: Simd> FirstStage<'a, S> {
    /// For the step from `x` with `half_h` = 0.5·h (s); k1 into `sum`, stage 2's input into
    /// `next`.
    #[inline(always)]
    pub fn new(
        x: &'a [V<S>; N_STATE],
        sum: &'a mut [V<S>; N_STATE],
        next: &'a mut [V<S>; N_STATE],
        half_h: V<S>,
    ) -> Self {
        let zero = V::splat(half_h.simd, 0.0);
        FirstStage {
            x,
            sum,
            next,
            half_h,
            bad: [zero; NON_FINITE_SUMS],
        }
    }

    /// NaN in the lanes where an entry of x or k1 is not finite, ±0 elsewhere (once every
    /// entry has been put). x·0 is exact (±0, or NaN for ±∞ and NaN), so fma(x, 0, s) is
    /// s + x·0 to the bit and a sum of such terms is NaN exactly where one term is, in any
    /// order: [`NON_FINITE_SUMS`] independent sums, added at the end.
    #[inline(always)]
    pub fn non_finite(&self) -> V<S> {
        let mut b = self.bad;
        let mut n = NON_FINITE_SUMS;
        while n > 1 {
            n /= 2;
            for s in 0..n {
                b[s] = b[s] + b[s + n];
            }
        }
        b[0]
    }
}

impl<S: Simd> DerivativeSink<S> for FirstStage<'_, S> {
    #[inline(always)]
    fn put(&mut self, i: usize, d: V<S>) {
        let zero = V::splat(d.simd, 0.0);
        let x = self.x[i];
        self.sum[i] = d;
        self.next[i] = x + self.half_h * d;
        let s = i % NON_FINITE_SUMS;
        self.bad[s] = x.mul_add(zero, self.bad[s]);
        // k1's velocity entries are copies of x's (x[N_DOF + i], summed with the rest of x).
        if i >= N_DOF {
            let s = (i + NON_FINITE_SUMS / 2) % NON_FINITE_SUMS;
            self.bad[s] = d.mul_add(zero, self.bad[s]);
        }
    }
}

/// k2 or k3: adds 2·k to the RK4 sum (`k1 + 2.0 * k2`, then `+ 2.0 * k3`) and writes
/// `next` = x + c·k, the next stage's input (c = h/2 after k2, h after k3, as
/// `Rk4::step` forms them).
pub struct MiddleStage<'a, S: Simd> {
    x: &'a [V<S>; N_STATE],
    sum: &'a mut [V<S>; N_STATE],
    next: &'a mut [V<S>; N_STATE],
    /// The next stage's offset from x: 0.5·h after k2, h after k3, s.
    c: V<S>,
}

impl<'a, S: Simd> MiddleStage<'a, S> {
    /// For the step from `x`, the running sum `sum`, the next stage's input into `next` at
    /// offset `c` (s).
    #[inline(always)]
    pub fn new(
        x: &'a [V<S>; N_STATE],
        sum: &'a mut [V<S>; N_STATE],
        next: &'a mut [V<S>; N_STATE],
        c: V<S>,
    ) -> Self {
        MiddleStage { x, sum, next, c }
    }
}

impl<S: Simd> DerivativeSink<S> for MiddleStage<'_, S> {
    #[inline(always)]
    fn put(&mut self, i: usize, d: V<S>) {
        let two = V::splat(d.simd, 2.0);
        self.sum[i] = self.sum[i] + two * d;
        self.next[i] = self.x[i] + self.c * d;
    }
}

/// k4: x ← x + (h/6)·(sum + k4), `Rk4::step`'s `x[i] += h / 6.0 * (… + k4)`.
pub struct LastStage<'a, S: Simd> {
    x: &'a mut [V<S>; N_STATE],
    sum: &'a [V<S>; N_STATE],
    /// h/6 (`h / 6.0`, as the scalar forms it), s.
    h6: V<S>,
}

impl<'a, S: Simd> LastStage<'a, S> {
    /// For the step from `x` (updated in place), the sum k1 + 2·k2 + 2·k3 in `sum`, `h6` =
    /// h/6 (s).
    #[inline(always)]
    pub fn new(x: &'a mut [V<S>; N_STATE], sum: &'a [V<S>; N_STATE], h6: V<S>) -> Self {
        LastStage { x, sum, h6 }
    }
}

impl<S: Simd> DerivativeSink<S> for LastStage<'_, S> {
    #[inline(always)]
    fn put(&mut self, i: usize, d: V<S>) {
        self.x[i] = self.x[i] + self.h6 * (self.sum[i] + d);
    }
}
