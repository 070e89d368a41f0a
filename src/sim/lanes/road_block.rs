//! The road inputs of RK4's midpoints and step ends computed ahead, [`BLOCK_STEPS`] steps
//! at a time and vectorised over time: one vector holds one lane's corner at `lanes`
//! consecutive lookup times (the midpoint and the end of consecutive steps, in that
//! order). Those times read cells within a few of each other (≈ 0.5 cell per step at
//! 20 m/s), so under AVX-512 the four Catmull–Rom samples of all eight come from one
//! window of 16 consecutive track samples, formed by in-register permutes
//! (`road_block_avx512`) with one bounds check per vector instead of one per lane. The
//! results are transposed into lane vectors ([time][z or zd][corner]) in a buffer of
//! `2 · BLOCK_STEPS · 8` vectors that the integration reads.
//!
//! Bit for bit [`LaneRoads::corner_inputs`]: the times are `n as f64 · h + 0.5 · h` and
//! `n as f64 · h + h` as the integration forms them, and every element goes through the
//! same operations (`road_inputs::cell_and_floor`, `four_samples`, `height_and_slope`,
//! `corner_value`, shared with it). The two corners of an axle share their distance, cell
//! and window (the same operations on the same numbers); where a whole vector lies past
//! the lane's ramp-in and inside the window, `corner_value`'s selects are the identity
//! (or 0 where √C = 0) and are left out. Where the window does not cover a vector (the track's ends, a lane before its
//! start, a span of more than [`road_block_avx512::MAX_SPAN`] cells between its first and
//! last time), its samples are read element by element by `four_samples`, as the lane code
//! reads them; a vector with a time inside its lane's ramp-in takes the scalar
//! `RoadScale::window` element by element, as the lane code does.
//!
//! Other instruction sets (AVX2: 4 lanes, the scalar fallback) look the inputs up in line
//! as before ([`Ahead::InLine`]): looking them up ahead without the permutes was measured
//! slower (`results/bench/cpu-lanes-experiments-be35bd4.md`). The tests run the block
//! path on them too ([`RoadsAhead::with_mode`]).

use pulp::Simd;

use super::road_block_avx512 as avx512;
use super::road_inputs::{
    cell_and_floor, corner_value, four_samples, height_and_slope, load_four, Cell, LaneRoads,
};
use super::simd::{any_lane, as_slice, lanes, mask_from_fn, MAX_LANES, V};
use crate::road::grid::{RoadScale, CORNER_TRACK};

/// Steps whose inputs one refill computes (B), RK4 steps; default 8. Its buffer holds
/// 2·B lookups of 8 vectors (z and zd at 4 corners), 64 B each under AVX-512: 8 kB at
/// B = 8, a sixth of the 48 kB L1 beside the ISO stage's working set. A multiple of 4
/// (2·B lookup times fill whole vectors of 8). Measured (`lanes_timing`, 2 threads, 512
/// instances, 9 rounds each, alternating): integration median 0.901 s at B = 4, 0.885 s
/// at 8, 0.882 s at 16 (main 0.931 s); integration + ISO 1.328, 1.300, 1.312 s: 8 is as
/// fast as 16 in half the cache.
pub const BLOCK_STEPS: usize = 8;

/// Lookup times per block: each step's midpoint and end.
const BLOCK_TIMES: usize = 2 * BLOCK_STEPS;

/// How [`RoadsAhead`] obtains the inputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ahead {
    /// [`LaneRoads::corner_inputs`] at each call (what other instruction sets than
    /// AVX-512 use).
    InLine,
    /// Block by block, vectorised over time (AVX-512's default; on other instruction sets
    /// for the tests, with element-by-element samples and transposes).
    Block,
}

/// The midpoint and end-of-step road inputs of a lane group, step by step.
pub struct RoadsAhead<'r, 'a, S: Simd> {
    /// The group's roads.
    roads: &'r LaneRoads<'a, S>,
    /// The RK4 step, s.
    h: f64,
    /// How the inputs are obtained.
    mode: Ahead,
    /// First step whose inputs `inputs` holds.
    first: u64,
    /// Steps held from `first` (0 before the first refill).
    held: u64,
    /// [2·(n − first) + (0 midpoint, 1 end)][0 z, 1 zd][corner]: heights (m) and vertical
    /// velocities (m/s) per lane.
    inputs: [[[V<S>; 4]; 2]; BLOCK_TIMES],
    /// Every lane set, and none (the unscaled mask of one lane's vector).
    all: S::m64s,
    none: S::m64s,
}

impl<'r, 'a, S: Simd> RoadsAhead<'r, 'a, S> {
    /// For `roads`, RK4 step `h` s: the block path under AVX-512 with 8 lanes, in line
    /// elsewhere.
    #[inline(always)]
    pub fn new(roads: &'r LaneRoads<'a, S>, h: f64) -> Self {
        let mode = if avx512::is_v4::<S>() && roads.width == lanes::<S>() {
            Ahead::Block
        } else {
            Ahead::InLine
        };
        Self::with_mode(roads, h, mode)
    }

    /// As [`RoadsAhead::new`], `mode` chosen by the caller (the tests hold the block path
    /// to the lane lookups on every instruction set).
    #[inline(always)]
    pub fn with_mode(roads: &'r LaneRoads<'a, S>, h: f64, mode: Ahead) -> Self {
        let simd = roads.speed.simd;
        assert!(
            mode == Ahead::InLine || roads.width == lanes::<S>(),
            "the block path needs every lane in use"
        );
        let zero = V::splat(simd, 0.0);
        RoadsAhead {
            roads,
            h,
            mode,
            first: 0,
            held: 0,
            inputs: [[[zero; 4]; 2]; BLOCK_TIMES],
            all: mask_from_fn(simd, |_| true),
            none: mask_from_fn(simd, |_| false),
        }
    }

    /// How the inputs are obtained.
    pub fn mode(&self) -> Ahead {
        self.mode
    }

    /// Heights (m) and vertical velocities (m/s) at step n's midpoint, t = n·h + 0.5·h.
    #[inline(always)]
    pub fn mid(&mut self, n: u64) -> ([V<S>; 4], [V<S>; 4]) {
        if self.mode == Ahead::InLine {
            let t = n as f64 * self.h;
            return self.roads.corner_inputs(t + 0.5 * self.h);
        }
        let k = 2 * self.slot(n);
        (self.inputs[k][0], self.inputs[k][1])
    }

    /// Heights (m) and vertical velocities (m/s) at step n's end, t = n·h + h.
    #[inline(always)]
    pub fn end(&mut self, n: u64) -> ([V<S>; 4], [V<S>; 4]) {
        if self.mode == Ahead::InLine {
            let t = n as f64 * self.h;
            return self.roads.corner_inputs(t + self.h);
        }
        let k = 2 * self.slot(n) + 1;
        (self.inputs[k][0], self.inputs[k][1])
    }

    /// Step n's place in the buffer, refilled from n where it does not hold n.
    #[inline(always)]
    fn slot(&mut self, n: u64) -> usize {
        let k = n.wrapping_sub(self.first);
        if k < self.held {
            return k as usize;
        }
        self.fill(n);
        0
    }

    /// The inputs of steps n0 … n0 + B − 1.
    #[inline(always)]
    fn fill(&mut self, n0: u64) {
        let simd = self.roads.speed.simd;
        let w = lanes::<S>();
        let h = self.h;
        let zero = V::splat(simd, 0.0);
        for q in 0..BLOCK_TIMES / w {
            // Lookup time k of the block: step n0 + k/2, its midpoint (k even) or end, formed
            // as the integration forms it.
            let tv = V::from_fn(simd, |i| {
                let k = q * w + i;
                let t = (n0 + (k / 2) as u64) as f64 * h;
                if k.is_multiple_of(2) {
                    t + 0.5 * h
                } else {
                    t + h
                }
            });
            for axle in 0..2 {
                // [side · 2 + (0 z, 1 zd)][lane], each over the times.
                let mut rows = [[zero; MAX_LANES]; 4];
                for l in 0..w {
                    let v = self.lane_axle(l, axle, tv);
                    for (k, x) in v.into_iter().enumerate() {
                        rows[k][l] = x;
                    }
                }
                for (k, r) in rows.into_iter().enumerate() {
                    let cols = transpose(r);
                    let corner = 2 * axle + k / 2;
                    for (i, c) in cols.into_iter().enumerate().take(w) {
                        self.inputs[q * w + i][k % 2][corner] = c;
                    }
                }
            }
        }
        self.first = n0;
        self.held = BLOCK_STEPS as u64;
    }

    /// Lane l's heights (m) and vertical velocities (m/s) under the two corners of `axle`
    /// (0 front: corners 0, 1; 1 rear: corners 2, 3) at the times `tv` (s, one per
    /// element): [z, zd of corner 2·axle, z, zd of corner 2·axle + 1], by
    /// `LaneRoads::corner_inputs`'s operations on lane l's values. The two corners share
    /// their distance, cell and window (the lane code computes them once per corner: the
    /// same operations on the same numbers).
    #[inline(always)]
    fn lane_axle(&self, l: usize, axle: usize, tv: V<S>) -> [V<S>; 4] {
        let r = self.roads;
        let simd = tv.simd;
        let zero = V::splat(simd, 0.0);
        let speed = V::splat(simd, r.speed.lane(l));
        let dx = (
            V::splat(simd, r.dx.lane(l)),
            V::splat(simd, r.inv_dx.lane(l)),
        );
        let back = if axle == 1 { r.wheelbase } else { 0.0 };
        let d = speed * tv - V::splat(simd, back);
        let (cell, j) = cell_and_floor(d, dx.0, dx.1);
        let at = Cell { d, cell, j };
        let scale = r.scales[l];
        let unscaled = scale == RoadScale::NONE;
        let in_ramp = !unscaled
            && any_lane::<S>(simd.and_m64s(
                simd.less_than_f64s(zero.v, d.v),
                simd.less_than_f64s(d.v, simd.splat_f64s(r.ramp[l])),
            ));
        let mut out = [zero; 4];
        for side in 0..2 {
            let track = r.tracks[l][CORNER_TRACK[2 * axle + side]];
            let (z, zd) = match avx512::window_samples(track, j) {
                // Every element after the start (j ≥ 1) and outside the ramp-in: the window
                // is √C (1 unscaled) with dw = 0, on where √C ≠ 0; `corner_value`'s
                // selects are then the identity or 0 for the whole vector.
                Some(p) if !in_ramp => {
                    let (hv, slope) = height_and_slope(p, at, dx);
                    if unscaled {
                        (hv, slope * speed)
                    } else if 0.0 < r.sqrt_c.lane(l).abs() {
                        let w = V::splat(simd, r.sqrt_c.lane(l));
                        (w * hv, (w * slope + zero * hv) * speed)
                    } else {
                        (zero, zero * speed)
                    }
                }
                p => {
                    let p = match p {
                        Some(p) => p,
                        None => samples_by_element(track, j, d),
                    };
                    let win = self.window(l, d, in_ramp);
                    let mask = if unscaled { self.all } else { self.none };
                    corner_value(p, at, dx, win, mask, speed)
                }
            };
            out[2 * side] = z;
            out[2 * side + 1] = zd;
        }
        out
    }

    /// Lane l's `RoadScale::window` (w, dw) at the distances `d` (m) as the lane code takes
    /// it: 1 unscaled; outside the ramp-in √C after the start and 0 before (dw = 0);
    /// inside (`in_ramp`: some element is), the scalar window element by element.
    #[inline(always)]
    fn window(&self, l: usize, d: V<S>, in_ramp: bool) -> (V<S>, V<S>) {
        let r = self.roads;
        let simd = d.simd;
        let zero = V::splat(simd, 0.0);
        let scale = r.scales[l];
        if scale == RoadScale::NONE {
            (V::splat(simd, 1.0), zero)
        } else if in_ramp {
            let w = lanes::<S>();
            let ds = as_slice::<S>(&d.v);
            let (mut wv, mut dwv) = ([0.0; MAX_LANES], [0.0; MAX_LANES]);
            for i in 0..w {
                (wv[i], dwv[i]) = scale.window(ds[i]);
            }
            (V::load(simd, &wv[..w]), V::load(simd, &dwv[..w]))
        } else {
            let after = simd.less_than_f64s(zero.v, d.v);
            (
                zero.select_where(after, V::splat(simd, r.sqrt_c.lane(l))),
                zero,
            )
        }
    }
}

/// The four samples of `track` at the cells `j` element by element, as the lane code reads
/// each lane (`four_samples`; 0 where off: d ≤ 0).
#[inline(always)]
fn samples_by_element<S: Simd>(track: &[f64], j: V<S>, d: V<S>) -> [V<S>; 4] {
    let simd = j.simd;
    let w = lanes::<S>();
    let (js, ds) = (as_slice::<S>(&j.v), as_slice::<S>(&d.v));
    let mut pts = [[0.0f64; MAX_LANES]; 4];
    for i in 0..w {
        if ds[i] <= 0.0 {
            continue;
        }
        let s = four_samples(track, js[i] as i64);
        for (k, x) in s.into_iter().enumerate() {
            pts[k][i] = x;
        }
    }
    load_four(simd, &pts, w)
}

/// Rows (one lane's vector over time each) to columns (one time's vector over lanes).
#[inline(always)]
fn transpose<S: Simd>(rows: [V<S>; MAX_LANES]) -> [V<S>; MAX_LANES] {
    if let Some(t) = avx512::transpose8(rows) {
        return t;
    }
    let simd = rows[0].simd;
    let w = lanes::<S>();
    let mut out = rows;
    for (i, o) in out.iter_mut().enumerate().take(w) {
        *o = V::from_fn(simd, |l| rows[l].lane(i));
    }
    out
}
