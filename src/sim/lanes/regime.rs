//! `sim::regime::RegimeAccumulators` per lane: the scalar accumulators' updates with each
//! comparison a mask, so every lane's counts, minima and maxima are the scalar's bit for bit
//! (`tests/physics/lanes_kernels.rs` compares whole metric rows).

use pulp::Simd;

use super::simd::V;
use crate::model::Stops;
use crate::sim::regime::RegimeAccumulators;

/// The regime accumulators of a group's lanes (one car: the same static loads and stops).
#[derive(Clone, Copy)]
#[repr(C, align(64))]
pub struct LaneRegime<S: Simd> {
    airborne: [V<S>; 4],
    liftoffs: [V<S>; 4],
    run: [V<S>; 4],
    longest: [V<S>; 4],
    min_tyre: [V<S>; 4],
    on_stop: [V<S>; 4],
    travel_min: [V<S>; 4],
    travel_max: [V<S>; 4],
    static_load: [V<S>; 4],
    /// −jounce and rebound clearances, where the model has stops.
    clear: Option<[[V<S>; 2]; 4]>,
    scalar: RegimeAccumulators,
}

impl<S: Simd> LaneRegime<S> {
    /// Empty accumulators for the group's car (`reference`: its static loads and stops).
    #[inline(always)]
    pub fn new(simd: S, reference: RegimeAccumulators) -> Self {
        let splat = |v: [f64; 4]| v.map(|x| V::splat(simd, x));
        let r = reference;
        LaneRegime {
            airborne: splat(r.airborne),
            liftoffs: splat(r.liftoffs),
            run: splat(r.run),
            longest: splat(r.longest),
            min_tyre: splat(r.min_tyre),
            on_stop: splat(r.on_stop),
            travel_min: splat(r.travel_min),
            travel_max: splat(r.travel_max),
            static_load: splat(r.static_load),
            clear: r.stops.map(|s: [Stops; 4]| {
                s.map(|c| [V::splat(simd, -c.jounce), V::splat(simd, c.rebound)])
            }),
            scalar: r,
        }
    }

    /// `RegimeAccumulators::push` in the lanes of `on`.
    #[inline(always)]
    pub fn push(&mut self, on: S::m64s, tyre: &[V<S>; 4], travel: &[V<S>; 4]) {
        let simd = tyre[0].simd;
        let zero = V::splat(simd, 0.0);
        let one = V::splat(simd, 1.0);
        for c in 0..4 {
            let total = self.static_load[c] + tyre[c];
            let up = simd.and_m64s(on, simd.less_than_or_equal_f64s(total.v, zero.v));
            let (run, n) = (self.run[c], &mut self.liftoffs[c]);
            let first = simd.and_m64s(up, simd.equal_f64s(run.v, zero.v));
            *n = n.select_where(first, *n + one);
            self.airborne[c] = self.airborne[c].select_where(up, self.airborne[c] + one);
            let next = zero.select_where(up, run + one);
            self.run[c] = run.select_where(on, next);
            let longest = self.longest[c];
            self.longest[c] = longest.select_where(up, longest.max(self.run[c]));
            let m = self.min_tyre[c];
            let lower = simd.and_m64s(on, simd.less_than_f64s(tyre[c].v, m.v));
            self.min_tyre[c] = m.select_where(lower, tyre[c]);
            if let Some(cl) = &self.clear {
                let [neg_j, r] = cl[c];
                let beyond = simd.or_m64s(
                    simd.less_than_f64s(travel[c].v, neg_j.v),
                    simd.less_than_f64s(r.v, travel[c].v),
                );
                let s = self.on_stop[c];
                self.on_stop[c] = s.select_where(simd.and_m64s(on, beyond), s + one);
            }
            let (lo, hi) = (self.travel_min[c], self.travel_max[c]);
            let below = simd.and_m64s(on, simd.less_than_f64s(travel[c].v, lo.v));
            self.travel_min[c] = lo.select_where(below, travel[c]);
            let above = simd.and_m64s(on, simd.less_than_f64s(hi.v, travel[c].v));
            self.travel_max[c] = hi.select_where(above, travel[c]);
        }
    }

    /// Lane l's accumulators.
    pub fn lane(&self, l: usize) -> RegimeAccumulators {
        let get = |v: &[V<S>; 4]| v.map(|x| x.lane(l));
        RegimeAccumulators {
            airborne: get(&self.airborne),
            liftoffs: get(&self.liftoffs),
            run: get(&self.run),
            longest: get(&self.longest),
            min_tyre: get(&self.min_tyre),
            on_stop: get(&self.on_stop),
            travel_min: get(&self.travel_min),
            travel_max: get(&self.travel_max),
            ..self.scalar
        }
    }
}
