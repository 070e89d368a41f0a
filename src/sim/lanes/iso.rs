//! The ISO 2631 channel evaluator (`iso2631::evaluator::Evaluator::push`) for one channel of
//! a group of instances at once, one instance per lane. The per-sample recurrence (anti-alias,
//! weighting, running mean square, octave pyramid, Wf) is the scalar one step by step; its
//! control flow depends only on the sample index and the decimation factors, which the
//! lanes share (one scenario: one rate, one weighting). What differs per lane is when the
//! accumulators start (the metrics start depends on the speed): those updates are selects
//! under a per-lane mask, as the scalar `if on { … }`. Lanes equal `Evaluator<f64>` bit for
//! bit (`tests/lanes_iso.rs`).

use pulp::Simd;

use super::simd::{CacheAligned, V};
use crate::iso2631::bands::BAND_SECTIONS;
use crate::iso2631::biquad::{SVF_COEFFS, SVF_STATES};
use crate::iso2631::evaluator::{
    ChannelAccumulators, ChannelMetrics, EvaluatorDesign, AA_SECTIONS, COEFF_RUN, NUM_SECTIONS,
    SEC_BANDS, SEC_DECIMATORS, SEC_WEIGHTING, SEC_WF, STATE_LEN, ST_BANDS, ST_MAX_MS, ST_MS,
    ST_PEAK, ST_SUM_W2, ST_SUM_W4, ST_SUM_WF2, ST_SUM_X2,
};
use crate::iso2631::octaves::{level_bands, DECIMATOR_SECTIONS, NUM_DECIMATORS, NUM_LEVELS};
use crate::iso2631::weighting::WEIGHTING_SECTIONS;

/// The coefficients of a design, splatted once per group and shared by its channels.
/// On a cache-line boundary, its vector first (`lanes::simd::CacheAligned`).
#[derive(Clone, Debug)]
#[repr(C, align(64))]
pub struct LaneCoefficients<S: Simd> {
    run: V<S>,
    /// Each section's coefficients on a cache-line boundary.
    sections: Vec<CacheAligned<[V<S>; SVF_COEFFS]>>,
    decim_w: u64,
    decim_b: u64,
}

impl<S: Simd> LaneCoefficients<S> {
    /// From a design (its start index is not used: that is per lane).
    #[inline(always)]
    pub fn new(simd: S, design: &EvaluatorDesign) -> Self {
        let t = design.coefficient_table_f64();
        LaneCoefficients {
            sections: (0..NUM_SECTIONS)
                .map(|s| {
                    CacheAligned(std::array::from_fn(|j| {
                        V::splat(simd, t[SVF_COEFFS * s + j])
                    }))
                })
                .collect(),
            run: V::splat(simd, t[COEFF_RUN]),
            decim_w: design.weighting_decimation() as u64,
            decim_b: design.band_decimation() as u64,
        }
    }
}

/// `Svf::tick` per lane.
#[inline(always)]
fn tick<S: Simd>(c: &[V<S>; SVF_COEFFS], s: &mut [V<S>], x: V<S>) -> V<S> {
    let two = V::splat(x.simd, 1.0) + V::splat(x.simd, 1.0);
    let v3 = x - s[1];
    let v1 = s[0] + c[2] * (v3 - c[1] * s[0]);
    let v2 = s[1] + c[0] * v1;
    s[0] = two * v1 - s[0];
    s[1] = two * v2 - s[1];
    c[3] * x + c[4] * v1 + c[5] * v2
}

/// `acc + v` in the lanes of `on`, `acc` elsewhere (a function, not a closure: closures are
/// not inlined into the dispatch's target features).
#[inline(always)]
fn add_on<S: Simd>(on: S::m64s, acc: V<S>, v: V<S>) -> V<S> {
    acc.select_where(on, acc + v)
}

/// Which filter rates sample n reaches: the weighting's (every `decim_w`-th sample) and
/// how many pyramid levels (level k every `decim_b`·2^k-th), the same in every lane and
/// channel.
#[derive(Clone, Copy, Debug)]
pub struct Ticks {
    /// The weighting and its running averages take this sample.
    pub weighting: bool,
    /// Levels 0..levels of the octave pyramid take it.
    pub levels: usize,
}

impl Ticks {
    /// For sample n under the rates of `c`.
    #[inline(always)]
    pub fn new<S: Simd>(c: &LaneCoefficients<S>, n: u64) -> Self {
        let (dw, db) = (c.decim_w, c.decim_b);
        let mut levels = 0;
        while levels < NUM_LEVELS {
            let p = db << levels;
            if n % p != p - 1 {
                break;
            }
            levels += 1;
        }
        Ticks {
            weighting: n % dw == dw - 1,
            levels,
        }
    }
}

/// One channel's state, per lane (on cache-line boundaries: see `CacheAligned`).
#[derive(Clone, Debug)]
#[repr(align(64))]
pub struct LaneChannel<S: Simd> {
    state: [V<S>; STATE_LEN],
}

impl<S: Simd> LaneChannel<S> {
    /// All states zero.
    #[inline(always)]
    pub fn new(simd: S) -> Self {
        LaneChannel {
            state: [V::splat(simd, 0.0); STATE_LEN],
        }
    }

    /// Feeds sample `n` (the same index in every lane); `on` marks the lanes whose
    /// accumulators take it.
    #[inline(always)]
    pub fn push(&mut self, c: &LaneCoefficients<S>, n: u64, on: S::m64s, x: V<S>) {
        self.push_ticks(c, Ticks::new(c, n), on, x);
    }

    /// [`Self::push`] with sample n's [`Ticks`] (formed once for all channels of a group:
    /// the integer divisions behind them cost more than a channel's filters).
    #[inline(always)]
    pub fn push_ticks(&mut self, c: &LaneCoefficients<S>, ticks: Ticks, on: S::m64s, x: V<S>) {
        let st = &mut self.state;
        let cs = &c.sections;
        st[ST_SUM_X2] = add_on(on, st[ST_SUM_X2], x * x);
        let mut u = x;
        for s in 0..AA_SECTIONS {
            u = tick(&cs[s].0, &mut st[SVF_STATES * s..SVF_STATES * s + 2], u);
        }
        if ticks.weighting {
            let mut w = u;
            for s in SEC_WEIGHTING..SEC_WEIGHTING + WEIGHTING_SECTIONS {
                w = tick(&cs[s].0, &mut st[SVF_STATES * s..SVF_STATES * s + 2], w);
            }
            let w2 = w * w;
            st[ST_MS] = st[ST_MS] + c.run * (w2 - st[ST_MS]);
            st[ST_SUM_W2] = add_on(on, st[ST_SUM_W2], w2);
            st[ST_SUM_W4] = add_on(on, st[ST_SUM_W4], w2 * w2);
            let ms = st[ST_MS];
            st[ST_MAX_MS] = st[ST_MAX_MS].select_where(on, st[ST_MAX_MS].max(ms));
            st[ST_PEAK] = st[ST_PEAK].select_where(on, st[ST_PEAK].max(w.abs()));
        }
        let mut y = u;
        for k in 0..ticks.levels {
            for i in level_bands(k) {
                let mut b = y;
                for j in 0..BAND_SECTIONS {
                    let s = SEC_BANDS + BAND_SECTIONS * i + j;
                    b = tick(&cs[s].0, &mut st[SVF_STATES * s..SVF_STATES * s + 2], b);
                }
                st[ST_BANDS + i] = add_on(on, st[ST_BANDS + i], b * b);
            }
            if k == crate::iso2631::octaves::WF_LEVEL {
                let mut f = y;
                for s in SEC_WF..SEC_WF + WEIGHTING_SECTIONS {
                    f = tick(&cs[s].0, &mut st[SVF_STATES * s..SVF_STATES * s + 2], f);
                }
                st[ST_SUM_WF2] = add_on(on, st[ST_SUM_WF2], f * f);
            }
            if k < NUM_DECIMATORS {
                for j in 0..DECIMATOR_SECTIONS {
                    let s = SEC_DECIMATORS + DECIMATOR_SECTIONS * k + j;
                    y = tick(&cs[s].0, &mut st[SVF_STATES * s..SVF_STATES * s + 2], y);
                }
            }
        }
    }

    /// Lane l's flat state (the layout of `Evaluator::state`).
    pub fn lane_state(&self, l: usize) -> [f64; STATE_LEN] {
        std::array::from_fn(|i| self.state[i].lane(l))
    }

    /// Lane l's metrics after `n_total` samples of `design` (that lane's design).
    pub fn finish(&self, l: usize, n_total: u64, design: &EvaluatorDesign) -> ChannelMetrics {
        let acc = ChannelAccumulators::from_state(&self.lane_state(l), n_total, design);
        ChannelMetrics::from_accumulators(&acc, design)
    }
}
